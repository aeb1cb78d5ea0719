// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/bridge/frame.hpp"
#include "halemu/bridge/protocol.hpp"
#include "halemu/fw/types.hpp"

/// The receive half of the platform layer: every frame the controller hears goes through
/// InputCollector::OnFrame, which decodes it with the codec (identifier, DLC, E2E CRC with the
/// message's data ID, signal ranges, alive counter per stream) and keeps, per node, the last
/// valid sample and its arrival time. Fill() turns that into the core's Inputs
/// {fresh, age_us, comm_error}. Pure: the caller passes every time stamp in (CANopenNode
/// style); nothing here reads a clock or touches a socket.
namespace halemu::fw {

/// What a received frame was, for the period loop and the log.
enum class FrameSource : uint8_t {
  kPowerUnit = 0,      ///< PU_*_STATUS (instance = unit index 0..5)
  kShoe = 1,           ///< SHOE_*_FRF (instance = side)
  kAccel = 2,          ///< ACCEL
  kEstop = 3,          ///< ESTOP_STATUS
  kSync = 4,           ///< SYNC (handled by the period loop: FrameResult::sync_counter)
  kNodeEmergency = 5,  ///< EMCY_<node> of a device node (instance = node ID)
  kHeartbeat = 6,      ///< HEARTBEAT_<node> of a device node (instance = node ID)
  kForeign = 7,        ///< a message only the controller sends (another controller on the bus?)
  kUnknown = 8,        ///< no protocol message: unknown identifier, extended, remote
  kErrorFrame = 9,     ///< a CAN error frame reported by the transport
};

/// Outcome of OnFrame.
struct FrameResult {
  FrameSource source = FrameSource::kUnknown;  ///< what the frame claimed to be
  int instance = 0;                            ///< unit index / side / node ID (see source)
  bridge::DecodeStatus status = bridge::DecodeStatus::kOk;  ///< codec verdict
  uint8_t sync_counter = 0;        ///< SYNC only: the decoded counter (valid when status == kOk)
  bool node_fault_active = false;  ///< kNodeEmergency with kOk: the node's FAULT_ACTIVE
  uint8_t node_fault_code = 0;     ///< kNodeEmergency with kOk: the node's FAULT_CODE
  bool accepted = false;           ///< a valid sample was stored (measurement frames, e-stop)
};

/// Timing of the inputs (platform parameters, not fw::Params).
struct CollectorOptions {
  /// E-stop panel silent (no valid ESTOP_STATUS) this long -> Inputs::estop = true, us.
  /// 0: no panel fitted, silence is ignored (bench only; documented in
  /// docs/firmware-process.md).
  uint32_t estop_timeout_us = 50000;
};

/// Receive-side bookkeeping of one node.
struct NodeRecord {
  bool has_sample = false;           ///< a valid sample was ever received
  uint64_t sample_t_us = 0;          ///< arrival time of the last valid sample, us
  bool fresh = false;                ///< a valid sample arrived since the last EndPeriod
  bool comm_error = false;           ///< a frame was rejected since the last EndPeriod
  bool arrived = false;              ///< any frame (valid or not) since the last EndPeriod
  bool scheduled = false;            ///< the open period's SYNC schedules a frame of this node
  bool expected = false;             ///< scheduled, and not missing in its last scheduled period
  bool missed_last = false;          ///< no frame at all in its last scheduled period
  bridge::CounterTracker counter{};  ///< alive counter of this node's measurement stream
  bridge::DecodeStatus last_reject = bridge::DecodeStatus::kOk;  ///< last rejection
  uint32_t rejected_total = 0;                                   ///< rejected frames since start
  uint32_t accepted_total = 0;                                   ///< accepted frames since start
  uint8_t fault_code = 0;  ///< shoe / accelerometer: FAULT_CODE of the last frame
};

/// Per-node receive state and the last valid samples.
class InputCollector {
 public:
  /// A collector with no samples; time starts at the first BeginPeriod.
  explicit InputCollector(CollectorOptions options = {});

  /// Opens period `t_us` started by SYNC `sync_counter`. Scheduled: the six power units
  /// always, the shoes and the accelerometer on an even counter. Expected (waited for): the
  /// scheduled nodes except those that sent nothing in their previous scheduled period (a
  /// silent node costs the collection deadline once, not every period; it is expected
  /// again from the period after its next frame, even one that came between periods).
  void BeginPeriod(uint64_t t_us, uint8_t sync_counter);

  /// Decodes one received frame that arrived at `arrival_t_us` (platform time base).
  /// Never fails: a rejected frame sets its node's comm_error for this period and keeps the
  /// previous sample. SYNC frames are decoded (E2E, DLC) but their counter is the period
  /// loop's business (FrameResult::sync_counter).
  FrameResult OnFrame(const bridge::Frame& frame, uint64_t arrival_t_us);

  /// True when every frame expected in the open period has arrived (valid or rejected).
  bool AllExpectedArrived() const;

  /// Bit set of the expected nodes still missing (bit = bridge::Node value), for the log.
  uint16_t MissingExpected() const;

  /// Fills `inputs` for a Step at `t_us` (>= the open period's start): samples, fresh,
  /// comm_error, age_us (time since the last valid sample; never received: time since the
  /// first period), estop and restart_request.
  void Fill(uint64_t t_us, Inputs* inputs) const;

  /// Closes the period: clears fresh, comm_error and the arrival marks.
  void EndPeriod();

  /// Receive state of power unit `index` (0..5).
  const NodeRecord& PowerUnit(int index) const { return power_unit_[index]; }
  /// Receive state of shoe `side`.
  const NodeRecord& Shoe(int side) const { return shoe_[side]; }
  /// Receive state of the accelerometer.
  const NodeRecord& Accel() const { return accel_; }
  /// Receive state of the e-stop panel.
  const NodeRecord& Estop() const { return estop_; }
  /// True if the open period expects shoe and accelerometer frames (even SYNC counter).
  bool SlowNodesExpected() const { return slow_expected_; }
  /// Frames with an identifier that is no protocol message (or extended / remote frames).
  uint64_t UnknownFrames() const { return unknown_frames_; }
  /// Frames only a controller sends, heard from someone else.
  uint64_t ForeignFrames() const { return foreign_frames_; }

 private:
  void Reject(NodeRecord* rec, bridge::DecodeStatus status);
  void Accept(NodeRecord* rec, uint64_t arrival_t_us);

  CollectorOptions options_;
  std::array<NodeRecord, kNumJoints> power_unit_{};
  std::array<bridge::PowerUnitStatus, kNumJoints> pu_sample_{};
  std::array<NodeRecord, kNumSides> shoe_{};
  std::array<bridge::ShoeFrf, kNumSides> shoe_sample_{};
  NodeRecord accel_{};
  bridge::Accelerometer accel_sample_{};
  NodeRecord estop_{};
  bridge::EstopStatus estop_sample_{};
  std::array<bridge::CounterTracker, bridge::kNodeCount> emergency_counter_{};
  std::array<bridge::CounterTracker, bridge::kNodeCount> heartbeat_counter_{};
  bool started_ = false;
  uint64_t first_t_us_ = 0;
  bool slow_expected_ = false;
  uint64_t unknown_frames_ = 0;
  uint64_t foreign_frames_ = 0;
};

}  // namespace halemu::fw
