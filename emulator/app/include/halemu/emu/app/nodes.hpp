// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "halemu/bridge/frame.hpp"
#include "halemu/bridge/protocol.hpp"
#include "halemu/emu/accelerometer.hpp"
#include "halemu/emu/patient.hpp"
#include "halemu/emu/power_unit.hpp"
#include "halemu/emu/shoe.hpp"

/// The emulated CAN nodes: thin adapters between the plant's device models (plain structs)
/// and the protocol codec. Pure encode/decode, no I/O and no clock (the caller passes time
/// in). A node sends only what the real node would send (docs/protocol.md, "Nodes").
namespace halemu::emu {

/// A power unit's CAN side: one PU_*_STATUS frame per SYNC for every new sample.
class PowerUnitNodeAdapter {
 public:
  /// The adapter of power unit `index` (0..5 = side * 3 + joint).
  explicit PowerUnitNodeAdapter(int index = 0) : index_(index) {}
  /// Back to power-on: no frame sent yet, alive counter 0.
  void Reset();
  /// On a SYNC: the status frame of the newest sample `m` if it is a new one (its seq
  /// advanced since the last frame; seq 0 = no sample yet). Returns false when the node has
  /// nothing new to say (a dropped or missing sample: the node stays silent). The alive
  /// counter advances by one per frame sent.
  bool OnSync(const PowerUnitMeasurement& m, bridge::Payload* out);
  int index() const { return index_; }

 private:
  int index_;
  uint32_t last_seq_ = 0;
  uint8_t alive_ = 0;
};

/// A shoe node's CAN side: SHOE_*_FRF on every even SYNC counter, for a new sample.
class ShoeNodeAdapter {
 public:
  /// The adapter of shoe `side` (0 left, 1 right).
  explicit ShoeNodeAdapter(int side = 0) : side_(side) {}
  void Reset();
  /// On SYNC `counter`: on even counters, the frame of the newest sample if it is new.
  /// FRF values beyond 1000 N and air-bag readings beyond 200 kg saturate at the bus range.
  bool OnSync(uint8_t counter, const ShoeMeasurement& m, bridge::Payload* out);

 private:
  int side_;
  uint32_t last_seq_ = 0;
  uint8_t alive_ = 0;
};

/// The accelerometer node's CAN side: ACCEL on every even SYNC counter, for a new sample.
class AccelNodeAdapter {
 public:
  void Reset();
  /// On SYNC `counter`: on even counters, the frame of the newest sample if it is new.
  bool OnSync(uint8_t counter, const AccelMeasurement& m, bridge::Payload* out);

 private:
  uint32_t last_seq_ = 0;
  uint8_t alive_ = 0;
};

/// The therapist's e-stop panel: ESTOP_STATUS every 10 ms and at once on a change of a
/// button, never two frames less than 5 ms apart (docs/protocol.md, ESTOP_STATUS).
class EstopPanel {
 public:
  static constexpr uint64_t kCycleUs = 10000;       ///< timer period, us
  static constexpr uint64_t kMinIntervalUs = 5000;  ///< least time between two frames, us
  void Reset();
  /// The buttons from t_us on (the scenario or the test presses them).
  void SetButtons(bool estop_pressed, bool restart_request);
  /// The frame due at t_us, if any (call at least once per control period).
  bool Poll(uint64_t t_us, bridge::Payload* out);

 private:
  bool pressed_ = false, restart_ = false;
  bool changed_ = false;
  bool sent_any_ = false;
  uint64_t last_sent_us_ = 0;
  uint64_t next_due_us_ = 0;
  uint8_t alive_ = 0;
};

/// One device node's heartbeat: HEARTBEAT_<node> every 100 ms, state OPERATIONAL, from
/// phase_us on (nodes booted at different times, so their heartbeats are spread out).
class HeartbeatTimer {
 public:
  static constexpr uint64_t kCycleUs = 100000;  ///< heartbeat period, us
  HeartbeatTimer() = default;
  /// Heartbeat of `node`, first due at phase_us (< kCycleUs).
  HeartbeatTimer(bridge::Node node, uint64_t phase_us) : node_(node), phase_us_(phase_us) {}
  void Reset();
  /// The frame due at t_us, if any (call once per control period).
  bool Poll(uint64_t t_us, bridge::Payload* out);
  bridge::Node node() const { return node_; }

 private:
  bridge::Node node_ = bridge::Node::kPuHipL;
  uint64_t phase_us_ = 0;
  uint64_t next_due_us_ = 0;
  uint8_t alive_ = 0;
};

/// Counters of the torque commands one leg's power units received.
struct CommandStats {
  uint64_t accepted = 0;         ///< applied
  uint64_t dropped_dlc = 0;      ///< wrong length
  uint64_t dropped_e2e = 0;      ///< CRC mismatch (corrupted or masqueraded)
  uint64_t dropped_range = 0;    ///< a signal outside its DBC range
  uint64_t dropped_counter = 0;  ///< alive counter repeated or jumped
  /// Every frame dropped.
  uint64_t Dropped() const { return dropped_dlc + dropped_e2e + dropped_range + dropped_counter; }
};

/// The power units' receiving side of TORQUE_CMD_L / TORQUE_CMD_R: identifier, DLC, E2E CRC,
/// ranges and alive counter are checked as a real drive does; a frame failing any check is
/// dropped (counted) and the units keep their previous command (and time out if no valid
/// one follows). The three units of a leg receive the same frames, so one counter tracker
/// per leg stands for theirs.
class TorqueCommandReceiver {
 public:
  void Reset();
  /// True if `frame` is a torque command frame (0x050, 0x051), whatever its content.
  static bool IsTorqueCommand(const bridge::Frame& frame);
  /// Decodes one torque command frame. On kOk, *side is the leg and commands[j] the
  /// command of joint j (hip, knee, ankle) of that leg; otherwise the frame is dropped.
  bridge::DecodeStatus Receive(const bridge::Frame& frame, int* side,
                               std::array<PowerUnitCommand, 3>* commands);
  /// Counters of leg `side`.
  const CommandStats& Stats(int side) const { return stats_[side]; }

 private:
  std::array<bridge::CounterTracker, 2> trackers_{};
  std::array<CommandStats, 2> stats_{};
};

/// What the patient's monitor shows, decoded from the controller's telemetry; NaN until
/// the frame carrying a value arrived.
struct TelemetryView {
  bool has_state = false;   ///< a TELEMETRY_STATE frame arrived
  int phase = -1;           ///< firmware phase (0 sitting .. 4 seating), -1 unknown
  int reaction = -1;        ///< supervisor reaction, -1 unknown
  uint32_t fault_bits = 0;  ///< latched firmware fault bits
  double x_cop_m = std::numeric_limits<double>::quiet_NaN();  ///< COP from the ankle axis
  double cop_pct = std::numeric_limits<double>::quiet_NaN();  ///< COP, % heel..toe
  /// Firmware joint angles, rad, index side * 3 + joint.
  std::array<double, 6> theta_rad{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double trunk_angle_rad = std::numeric_limits<double>::quiet_NaN();  ///< firmware trunk
  double cop_ref_x_m = std::numeric_limits<double>::quiet_NaN();      ///< COP reference
  /// Firmware joint references (TELEMETRY_JOINT_REFS), rad, index side * 3 + joint; NaN
  /// before the first frame, and for an ankle that has none (it follows the COP).
  std::array<double, 6> theta_ref_rad{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
};

/// The patient's monitor display (node MONITOR): receives the telemetry, sends nothing.
class PatientMonitorNode {
 public:
  void Reset();
  /// True if `frame` is a telemetry frame (0x600..0x603), whatever its content.
  static bool IsTelemetry(const bridge::Frame& frame);
  /// Decodes a telemetry frame into the view; returns its decode status (a frame that does
  /// not decode is ignored and counted).
  bridge::DecodeStatus Receive(const bridge::Frame& frame);
  const TelemetryView& View() const { return view_; }
  /// The display for Plant::SetMonitor (blank until a TELEMETRY_STATE frame arrived).
  MonitorDisplay Display() const;
  /// Telemetry frames that failed to decode.
  uint64_t Rejected() const { return rejected_; }

 private:
  TelemetryView view_;
  uint64_t rejected_ = 0;
};

}  // namespace halemu::emu
