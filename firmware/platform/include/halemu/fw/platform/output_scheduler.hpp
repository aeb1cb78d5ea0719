// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>

#include "halemu/bridge/protocol.hpp"
#include "halemu/fw/types.hpp"

/// The transmit half of the platform layer: turns one period's fw::Outputs into the frames
/// the controller sends (docs/protocol.md): EMCY_CONTROLLER when the fault bits changed (at
/// most every 20 ms, the DBC's inhibit time; a change inside the inhibit time is sent when it
/// ends), TORQUE_CMD_L and TORQUE_CMD_R every period, and the timer messages at the cycle
/// time and offset of the codec's table (the DBC's GenMsgCycleTime / GenMsgStartDelayTime):
/// the telemetry every 20 ms (TELEMETRY_STATE, _JOINTS_L, _JOINTS_R at +0, TELEMETRY_JOINT_REFS
/// at +10 ms) and the controller heartbeat every 100 ms (+0). The timers start at the first
/// period t0: a message of cycle T and offset O goes out in the first period with
/// t - t0 >= O + n T (n = 0, 1, ..), once however many periods were skipped. Alive counters
/// per message, E2E by the codec. Pure: time comes in as an argument.
namespace halemu::fw {

/// Most frames BuildPeriod / BuildStop produce.
inline constexpr size_t kMaxFramesPerPeriod = 8;

/// The controller's timer messages, in sending order within one period.
inline constexpr uint32_t kTimerMessageIds[] = {
    bridge::kTelemetryStateId, bridge::kTelemetryJointsLeftId, bridge::kTelemetryJointsRightId,
    bridge::kTelemetryJointRefsId, bridge::HeartbeatId(bridge::Node::kController)};
/// Number of kTimerMessageIds.
inline constexpr size_t kTimerMessageCount = sizeof(kTimerMessageIds) / sizeof(kTimerMessageIds[0]);
// a period after a stall may carry every timer message beside the emergency and the commands
static_assert(1 + 2 + kTimerMessageCount <= kMaxFramesPerPeriod, "BuildPeriod's frames fit");
/// EMCY_CONTROLLER inhibit time, us.
inline constexpr uint64_t kEmergencyInhibitUs = 20000;

/// Stateful frame builder (alive counters, timers, last sent fault bits).
class OutputScheduler {
 public:
  /// The frames of one period at `t_us` for `out`, in sending order, into out_payloads[0..n);
  /// returns n (<= kMaxFramesPerPeriod). A non-finite torque is sent as 0 N m, disabled.
  size_t BuildPeriod(uint64_t t_us, const Outputs& out, bridge::Payload* payloads);

  /// The frames of a clean stop at `t_us`: both torque commands with every unit disabled
  /// and 0 N m, the fault bits' emergency if they changed (inhibit ignored), and a heartbeat
  /// STOPPED. Returns n.
  size_t BuildStop(uint64_t t_us, uint32_t fault_bits, bridge::Payload* payloads);

  /// The boot-up frame sent once the port is open, before the first period: a
  /// HEARTBEAT_CONTROLLER with state BOOT (CANopen's boot-up message), so the other nodes (and
  /// the emulator) know the controller is on the bus. Returns n (1).
  size_t BuildBoot(bridge::Payload* payloads);

  /// Fault bits last sent in EMCY_CONTROLLER (0 before the first).
  uint32_t SentFaultBits() const { return sent_fault_bits_; }
  /// Torque command frames built so far.
  uint64_t CommandFrames() const { return command_frames_; }

 private:
  void AddTorque(int side, const Outputs* out, bridge::Payload* payloads, size_t* n);
  void AddEmergency(uint64_t t_us, uint32_t fault_bits, bridge::Payload* payloads, size_t* n);
  void AddHeartbeat(bridge::NodeState state, bridge::Payload* payloads, size_t* n);
  void AddTelemetry(uint32_t id, const Telemetry& tm, bridge::Payload* payloads, size_t* n);
  bool Due(size_t timer, uint64_t t_us);

  uint8_t torque_counter_[kNumSides] = {};
  uint8_t emergency_counter_ = 0;
  uint8_t heartbeat_counter_ = 0;
  bool started_ = false;
  uint64_t next_due_us_[kTimerMessageCount] = {};  ///< per kTimerMessageIds entry
  const bridge::MessageDef* timer_def_[kTimerMessageCount] = {};  ///< their table rows
  bool emergency_sent_ = false;
  uint64_t last_emergency_us_ = 0;
  uint32_t sent_fault_bits_ = 0;
  uint64_t command_frames_ = 0;
};

}  // namespace halemu::fw
