// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>

/// The halemu CAN protocol: identifiers, message structs with physical values, pack/unpack,
/// and the one table of signal scalings. The contract is bridge/protocol/halemu.dbc; this
/// codec is checked against it by tests/bridge/dbc_check.py (every message and signal).
/// Freestanding C++17: no heap, no exceptions, no RTTI, no I/O; compiled into the firmware.
/// Byte layout: every signal is little-endian (Intel). Frames are 11-bit standard data frames
/// of at most 8 bytes, so every message fits classic CAN as well as CAN FD.
/// End-to-end protection (safety-relevant messages): byte 0 = CRC-8 SAE J1850 over the
/// message's 16-bit data ID (low byte first) followed by bytes 1..dlc-1; the alive counter is
/// the signal at bit 8 (4 bits, SYNC: 8 bits), incremented by one per transmission.
namespace halemu::bridge {

/// Nodes on the bus; the numeric value is the node ID used in per-node identifiers
/// (emergency 0x020 + node, heartbeat 0x700 + node).
enum class Node : uint8_t {
  kController = 0,  ///< the firmware controller (also the SYNC producer on the suit)
  kPuHipL = 1,      ///< power unit index 0 (side * 3 + joint)
  kPuKneeL = 2,     ///< power unit index 1
  kPuAnkleL = 3,    ///< power unit index 2
  kPuHipR = 4,      ///< power unit index 3
  kPuKneeR = 5,     ///< power unit index 4
  kPuAnkleR = 6,    ///< power unit index 5
  kShoeL = 7,       ///< left shoe FRF node
  kShoeR = 8,       ///< right shoe FRF node
  kAccel = 9,       ///< waist-box accelerometer node
  kEstop = 10,      ///< therapist's panel: emergency stop and restart buttons
  kMonitor = 11,    ///< patient's monitor display (receives telemetry only, sends nothing)
};
/// Number of Node values.
inline constexpr int kNodeCount = 12;
/// Number of power units; index = side * 3 + joint (docs/conventions.md).
inline constexpr int kPowerUnitCount = 6;
/// Number of shoes (left 0, right 1).
inline constexpr int kShoeCount = 2;
/// Joints per leg (hip 0, knee 1, ankle 2).
inline constexpr int kJointsPerLeg = 3;
/// FRF pads per shoe (toe 0, ball 1, heel 2).
inline constexpr int kPadsPerShoe = 3;

/// DBC name of a node ("CONTROLLER", "PU_HIP_L", ..., "MONITOR"); "?" if out of range.
const char* NodeName(Node node);

/// Node of power unit `index` (0..5).
constexpr Node PowerUnitNode(int index) { return static_cast<Node>(1 + index); }
/// Node of shoe `side` (0 left, 1 right).
constexpr Node ShoeNode(int side) { return static_cast<Node>(7 + side); }
/// Receiver bit of a node in MessageDef::receivers.
constexpr uint16_t NodeBit(Node n) { return static_cast<uint16_t>(1U << static_cast<unsigned>(n)); }

/// CAN identifiers (11-bit, standard frames). Lower identifier = higher priority.
inline constexpr uint32_t kEstopId = 0x010;                 ///< therapist's e-stop status
inline constexpr uint32_t kControllerEmergencyId = 0x020;   ///< controller fault bits
inline constexpr uint32_t kNodeEmergencyBaseId = 0x020;     ///< + node (1..10): node fault
inline constexpr uint32_t kSyncId = 0x040;                  ///< SYNC with counter
inline constexpr uint32_t kTorqueCommandBaseId = 0x050;     ///< + side: torque command per leg
inline constexpr uint32_t kPowerUnitStatusBaseId = 0x100;   ///< + unit index: measurements
inline constexpr uint32_t kShoeFrfBaseId = 0x110;           ///< + side: FRF pads and air bag
inline constexpr uint32_t kAccelerometerId = 0x120;         ///< waist accelerometer
inline constexpr uint32_t kTelemetryStateId = 0x600;        ///< phase, faults, COP (monitor)
inline constexpr uint32_t kTelemetryJointsLeftId = 0x601;   ///< left joint angles + trunk
inline constexpr uint32_t kTelemetryJointsRightId = 0x602;  ///< right joint angles + COP ref
inline constexpr uint32_t kTelemetryJointRefsId = 0x603;    ///< the joint references, both legs
inline constexpr uint32_t kHeartbeatBaseId = 0x700;         ///< + node (0..10): heartbeat

/// Identifier of node `n`'s emergency message (n = 1..10; the controller uses
/// kControllerEmergencyId, a different layout).
constexpr uint32_t NodeEmergencyId(Node n) {
  return kNodeEmergencyBaseId + static_cast<uint32_t>(n);
}
/// Identifier of the torque command for leg `side` (0 left, 1 right).
constexpr uint32_t TorqueCommandId(int side) {
  return kTorqueCommandBaseId + static_cast<uint32_t>(side);
}
/// Identifier of power unit `index`'s measurement frame (index 0..5 = side * 3 + joint).
constexpr uint32_t PowerUnitStatusId(int index) {
  return kPowerUnitStatusBaseId + static_cast<uint32_t>(index);
}
/// Identifier of shoe `side`'s FRF frame.
constexpr uint32_t ShoeFrfId(int side) { return kShoeFrfBaseId + static_cast<uint32_t>(side); }
/// Identifier of node `n`'s heartbeat (n = 0..10).
constexpr uint32_t HeartbeatId(Node n) { return kHeartbeatBaseId + static_cast<uint32_t>(n); }

/// Which layout a message uses (several messages share one, e.g. the six power units).
enum class MessageKind : uint8_t {
  kEstop,
  kControllerEmergency,
  kNodeEmergency,
  kSync,
  kTorqueCommand,
  kPowerUnitStatus,
  kShoeFrf,
  kAccelerometer,
  kTelemetryState,
  kTelemetryJointsLeft,
  kTelemetryJointsRight,
  kTelemetryJointRefs,
  kHeartbeat,
};

/// One signal of the scaling table: physical = raw * factor + offset; raw is `length` bits
/// starting at `start_bit` (DBC numbering, little-endian), two's complement if is_signed.
struct SignalDef {
  const char* name;   ///< DBC signal name
  uint8_t start_bit;  ///< DBC start bit (Intel byte order: least significant bit)
  uint8_t length;     ///< bits, 1..32
  bool is_signed;     ///< two's complement raw value
  float factor;       ///< physical units per raw count
  float offset;       ///< physical value of raw 0
  float minimum;      ///< lowest valid physical value (DBC min)
  float maximum;      ///< highest valid physical value (DBC max)
  const char* unit;   ///< DBC unit string ("" if none)
};

/// One message of the table.
struct MessageDef {
  const char* name;          ///< DBC message name
  uint32_t id;               ///< 11-bit identifier
  uint8_t dlc;               ///< payload length, bytes (exactly; other lengths are rejected)
  MessageKind kind;          ///< layout
  uint8_t instance;          ///< unit index / side / node, depending on kind (else 0)
  Node sender;               ///< transmitting node (SYNC: the SYNC producer's role)
  uint16_t receivers;        ///< NodeBit() set of the nodes that consume it
  uint8_t cycle_sync_ticks;  ///< sent every N-th SYNC (0 = not SYNC-driven)
  uint32_t cycle_time_us;    ///< timer period, us (0 = not timer-driven)
  uint32_t cycle_offset_us;  ///< timer phase, us (DBC GenMsgStartDelayTime, 0..cycle_time_us):
                             ///< sent when (t - t0) mod cycle_time_us == cycle_offset_us, t0
                             ///< the sender's timer start (the controller's first period); 0
                             ///< for messages not timer-driven
  uint32_t min_interval_us;  ///< event messages: least time between two frames, us (0 = none)
  bool e2e;                  ///< CRC in byte 0 and alive counter at bit 8
  uint16_t e2e_data_id;      ///< data ID mixed into the CRC (0 if !e2e)
  const SignalDef* signals;  ///< its signals, CRC and counter first when e2e
  uint8_t signal_count;      ///< number of signals
};

/// Every message of the protocol, sorted by identifier.
extern const MessageDef kMessages[];
/// Number of entries in kMessages.
extern const size_t kMessageCount;

/// The message with identifier `id`, or nullptr if the protocol has none (ids > 0x7FF, i.e.
/// extended identifiers, are never protocol messages).
const MessageDef* FindMessage(uint32_t id);

/// Payload of one protocol frame (as handed to / taken from a transport).
struct Payload {
  uint32_t id = 0;       ///< 11-bit identifier
  uint8_t dlc = 0;       ///< payload length, bytes (0 after a failed pack: do not send)
  uint8_t data[8] = {};  ///< payload bytes
};

/// Result of a pack call.
enum class [[nodiscard]] PackStatus : uint8_t{
    kOk = 0,         ///< all values were inside their DBC range
    kClamped = 1,    ///< at least one value was outside its range and was saturated to it
    kNonFinite = 2,  ///< a value was NaN or infinite: nothing packed, Payload::dlc = 0
    kBadIndex = 3,   ///< unit/side/node argument out of range: nothing packed, dlc = 0
};

/// Result of an unpack call. The output struct is written only for kOk (and kOutOfRange,
/// where it holds the decoded but implausible values); never trust it otherwise.
enum class [[nodiscard]] DecodeStatus : uint8_t{
    kOk = 0,
    kUnknownId = 1,  ///< no such message, or not of the layout this unpack function reads
    kWrongDlc = 2,   ///< dlc differs from the message's DLC (or data == nullptr); nothing read
    kE2eFailed = 3,  ///< CRC mismatch: corrupted, or sent under a wrong identifier
    kCounterRepeated = 4,  ///< same alive counter as the last accepted frame: duplicate / stale
    kCounterJump = 5,      ///< counter advanced by more than the tracker allows (loss, reorder)
    kOutOfRange = 6,       ///< a signal decodes outside its DBC [min, max]
};

/// Human-readable name of a DecodeStatus ("ok", "wrong DLC", ...).
const char* ToString(DecodeStatus status);
/// Human-readable name of a PackStatus.
const char* ToString(PackStatus status);

/// Alive-counter state of one received message stream (one per message the receiver
/// consumes). A frame is accepted when its counter advanced by 1..max_step (modulo 16, SYNC
/// modulo 256) from the last accepted one; the first frame is always accepted. After a jump
/// the tracker adopts the new counter, so the stream resynchronises on the next frame; a
/// repeated counter leaves the tracker unchanged.
struct CounterTracker {
  uint8_t max_step = 3;  ///< largest accepted advance (max_step - 1 lost frames tolerated), >= 1
  uint8_t last = 0;      ///< last accepted counter
  bool valid = false;    ///< a frame was accepted before
};

/// Applies the alive-counter rule of CounterTracker: returns kOk, kCounterRepeated or
/// kCounterJump and updates *tracker. `modulus` is 16 or 256.
DecodeStatus CheckCounter(CounterTracker* tracker, uint8_t counter, uint16_t modulus);

/// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, final xor 0xFF, not reflected) of n bytes, starting
/// from `state` = running register before the final xor (pass 0xFF to start). Check value:
/// "123456789" -> 0x4B.
uint8_t Crc8SaeJ1850(const uint8_t* data, size_t n, uint8_t state = 0xFF);

/// The E2E CRC of a payload of message `def`: CRC-8 SAE J1850 over the data ID (low byte,
/// high byte) and bytes 1..dlc-1.
uint8_t E2eCrc(const MessageDef& def, const uint8_t* data);

/// Raw value (zero-extended) of signal `sig` in `data` (which holds at least the message's
/// dlc bytes).
uint32_t ExtractRaw(const uint8_t* data, const SignalDef& sig);
/// Writes raw value `raw` (its low sig.length bits) of signal `sig` into `data`.
void InsertRaw(uint8_t* data, const SignalDef& sig, uint32_t raw);
/// Physical value of raw value `raw` of `sig` (sign-extended when sig.is_signed).
float RawToPhysical(const SignalDef& sig, uint32_t raw);

/// Validates a received frame against the table: identifier, DLC, E2E CRC and every
/// signal's range. On success *def (if not null) is the message. Does not check counters.
DecodeStatus CheckFrame(uint32_t id, const uint8_t* data, uint8_t dlc, const MessageDef** def);

// ---- message structs (physical values, SI, flexion positive) ----

/// SYNC: starts a control period. Sent by the SYNC producer (the emulator in lockstep, or
/// the controller's own timer). The counter doubles as the E2E alive counter.
struct Sync {
  uint8_t counter = 0;  ///< SYNC counter, 0..255, +1 per period
};

/// Torque command for the three power units of one leg (controller -> power units).
struct TorqueCommand {
  float torque_Nm[kJointsPerLeg] = {};  ///< per joint (hip, knee, ankle), N m, flexion +,
                                        ///< -100..100 (0.01 N m)
  bool enable[kJointsPerLeg] = {};      ///< power unit output stage enabled
  uint8_t alive_counter = 0;            ///< 0..15
};

/// Measurements and status of one power unit (power unit -> controller).
struct PowerUnitStatus {
  uint16_t pot_counts = 2048;       ///< potentiometer, 12-bit ADC counts 0..4095
  float current_A = 0.0F;           ///< motor current, A, -327.68..327.67 (0.01 A)
  float torque_estimate_Nm = 0.0F;  ///< applied torque estimate, N m, flexion +,
                                    ///< -163.84..163.83 (0.01 N m)
  bool enabled = false;             ///< output stage enabled
  uint8_t fault_code = 0;           ///< the unit's fault code, 0 = none
  uint8_t alive_counter = 0;        ///< 0..15
};

/// FRF pads and air bag of one shoe (shoe -> controller).
struct ShoeFrf {
  float frf_N[kPadsPerShoe] = {};  ///< normal force per pad (toe, ball, heel), N,
                                   ///< 0..1000 (0.5 N; the sensor saturates at 1000)
  float airbag_kg = 0.0F;          ///< weight above the sole, kg, 0..200 (0.1 kg)
  uint8_t fault_code = 0;          ///< the node's fault code, 0 = none
  uint8_t alive_counter = 0;       ///< 0..15
};

/// Waist-box accelerometer (accelerometer node -> controller).
struct Accelerometer {
  float specific_force_mps2[3] = {0.0F, 0.0F, 9.81F};  ///< box frame (x fwd, y left, z up),
                                                       ///< m/s^2, +-39.2266 (4 g), 0.00125
  uint8_t fault_code = 0;                              ///< the node's fault code, 0..15, 0 = none
  uint8_t alive_counter = 0;                           ///< 0..15
};

/// Therapist's panel (e-stop node -> controller, monitor).
struct EstopStatus {
  bool pressed = false;          ///< emergency stop button pressed (the firmware latches it)
  bool restart_request = false;  ///< manual restart button pressed
  uint8_t alive_counter = 0;     ///< 0..15
};

/// A device node's emergency (fault) message, sent on a change of its fault state.
struct NodeEmergency {
  bool fault_active = false;  ///< the node is in a fault state
  uint8_t fault_code = 0;     ///< the node's fault code, 0 = none
  uint8_t alive_counter = 0;  ///< 0..15
};

/// The controller's emergency message, sent on a change of its fault bits.
struct ControllerEmergency {
  uint32_t fault_bits = 0;    ///< the firmware's latched fault bits (halemu::fw::FaultBit)
  uint8_t alive_counter = 0;  ///< 0..15
};

/// Node state reported in heartbeats.
enum class NodeState : uint8_t {
  kBoot = 0,            ///< starting up
  kPreOperational = 1,  ///< up, outputs disabled, waiting (e.g. for the self-test)
  kOperational = 2,     ///< running normally
  kStopped = 3,         ///< stopped by command or protective stop
  kFault = 4,           ///< latched fault
};

/// Heartbeat of any node (0..10), ~10 Hz.
struct Heartbeat {
  NodeState state = NodeState::kBoot;  ///< the node's state
  uint8_t alive_counter = 0;           ///< 0..15
};

/// TelemetryState::reaction 4 (DBC VAL_ REACTION 4 "LOWER"): a protective stop lowering him
/// onto the seat, a sit the firmware commands.
inline constexpr uint8_t kReactionLower = 4;
/// TelemetryState::reaction 5 (DBC VAL_ REACTION 5 "RETURN_TO_SEAT"): a rise that did not
/// bring him over his feet, taken back onto the seat along the stop's lowering plan (a
/// commanded sit, as kReactionLower)
inline constexpr uint8_t kReactionReturnToSeat = 5;

/// Controller telemetry for the monitor: phase, supervisor reaction, faults, COP.
struct TelemetryState {
  uint8_t phase = 0;        ///< halemu::fw::Phase, 0..15
  uint8_t reaction = 0;     ///< halemu::fw::Reaction, 0..15 (kReaction*)
  uint32_t fault_bits = 0;  ///< latched fault bits
  float cop_x_m = 0.0F;     ///< system COP from the ankle axis, m, -1.024..1.0235 (0.5 mm)
  float cop_pct = 0.0F;     ///< COP, % of the support polygon, -204.8..204.7 (0.1 %)
};

/// Controller telemetry: left joint angles and the trunk angle.
struct TelemetryJointsLeft {
  float joint_angle_rad[kJointsPerLeg] = {};  ///< hip, knee, ankle, rad, +-32.768 (1 mrad)
  float trunk_angle_rad = 0.0F;               ///< trunk pitch from vertical, rad (forward +)
};

/// Controller telemetry: right joint angles and the COP reference.
struct TelemetryJointsRight {
  float joint_angle_rad[kJointsPerLeg] = {};  ///< hip, knee, ankle, rad, +-32.768 (1 mrad)
  float cop_ref_x_m = 0.0F;                   ///< COP reference, m, +-3.2768 (0.1 mm)
};

/// Controller telemetry: the joint references the control law tracks, both legs (index
/// side * 3 + joint, docs/conventions.md). Hip and knee always have one; the ankle only while
/// it runs a position loop (the descent's planned shank angle, or the angle hold when the COP
/// is unusable); otherwise it follows the COP reference and `ankle_valid` is false.
struct TelemetryJointRefs {
  /// References, rad, flexion positive: hip and knee -1.0..3.094 (2 mrad), ankle
  /// -0.512..0.510 (2 mrad); saturated at the bounds. An ankle without a reference
  /// (ankle_valid false) is sent as 0 and unpacked as NaN.
  float ref_rad[2 * kJointsPerLeg] = {};
  bool ankle_valid[2] = {};  ///< per side: the ankle has an angle reference
};

// ---- pack: struct -> payload (zeroes unused bits, fills CRC) ----

/// Packs SYNC.
PackStatus PackSync(const Sync& msg, Payload* out);
/// Packs the torque command of leg `side` (0, 1).
PackStatus PackTorqueCommand(int side, const TorqueCommand& msg, Payload* out);
/// Packs the measurement frame of power unit `index` (0..5).
PackStatus PackPowerUnitStatus(int index, const PowerUnitStatus& msg, Payload* out);
/// Packs the FRF frame of shoe `side` (0, 1).
PackStatus PackShoeFrf(int side, const ShoeFrf& msg, Payload* out);
/// Packs the accelerometer frame.
PackStatus PackAccelerometer(const Accelerometer& msg, Payload* out);
/// Packs the therapist's e-stop frame.
PackStatus PackEstop(const EstopStatus& msg, Payload* out);
/// Packs the emergency message of device node `node` (kPuHipL..kEstop).
PackStatus PackNodeEmergency(Node node, const NodeEmergency& msg, Payload* out);
/// Packs the controller's emergency message.
PackStatus PackControllerEmergency(const ControllerEmergency& msg, Payload* out);
/// Packs the heartbeat of `node` (kController..kEstop).
PackStatus PackHeartbeat(Node node, const Heartbeat& msg, Payload* out);
/// Packs the telemetry state frame.
PackStatus PackTelemetryState(const TelemetryState& msg, Payload* out);
/// Packs the left telemetry joint frame.
PackStatus PackTelemetryJointsLeft(const TelemetryJointsLeft& msg, Payload* out);
/// Packs the right telemetry joint frame.
PackStatus PackTelemetryJointsRight(const TelemetryJointsRight& msg, Payload* out);
/// Packs the joint reference frame (an invalid ankle's value is ignored, even if NaN).
PackStatus PackTelemetryJointRefs(const TelemetryJointRefs& msg, Payload* out);

// ---- unpack: (id, data, dlc) -> struct. Never reads more than the message's DLC; checks
// identifier, DLC, E2E CRC, ranges and (when tracker != nullptr) the alive counter. The
// instance output (side / unit index / node) may be nullptr. ----

/// Unpacks SYNC (counter checked modulo 256).
DecodeStatus UnpackSync(uint32_t id, const uint8_t* data, uint8_t dlc, Sync* out,
                        CounterTracker* tracker = nullptr);
/// Unpacks a torque command; *side = 0 or 1.
DecodeStatus UnpackTorqueCommand(uint32_t id, const uint8_t* data, uint8_t dlc, TorqueCommand* out,
                                 int* side, CounterTracker* tracker = nullptr);
/// Unpacks a power unit's measurements; *index = 0..5.
DecodeStatus UnpackPowerUnitStatus(uint32_t id, const uint8_t* data, uint8_t dlc,
                                   PowerUnitStatus* out, int* index,
                                   CounterTracker* tracker = nullptr);
/// Unpacks a shoe's FRF frame; *side = 0 or 1.
DecodeStatus UnpackShoeFrf(uint32_t id, const uint8_t* data, uint8_t dlc, ShoeFrf* out, int* side,
                           CounterTracker* tracker = nullptr);
/// Unpacks the accelerometer frame.
DecodeStatus UnpackAccelerometer(uint32_t id, const uint8_t* data, uint8_t dlc, Accelerometer* out,
                                 CounterTracker* tracker = nullptr);
/// Unpacks the therapist's e-stop frame.
DecodeStatus UnpackEstop(uint32_t id, const uint8_t* data, uint8_t dlc, EstopStatus* out,
                         CounterTracker* tracker = nullptr);
/// Unpacks a device node's emergency message; *node = its sender.
DecodeStatus UnpackNodeEmergency(uint32_t id, const uint8_t* data, uint8_t dlc, NodeEmergency* out,
                                 Node* node, CounterTracker* tracker = nullptr);
/// Unpacks the controller's emergency message.
DecodeStatus UnpackControllerEmergency(uint32_t id, const uint8_t* data, uint8_t dlc,
                                       ControllerEmergency* out, CounterTracker* tracker = nullptr);
/// Unpacks a heartbeat; *node = its sender. A state value outside NodeState is kOutOfRange.
DecodeStatus UnpackHeartbeat(uint32_t id, const uint8_t* data, uint8_t dlc, Heartbeat* out,
                             Node* node, CounterTracker* tracker = nullptr);
/// Unpacks the telemetry state frame.
DecodeStatus UnpackTelemetryState(uint32_t id, const uint8_t* data, uint8_t dlc,
                                  TelemetryState* out);
/// Unpacks the left telemetry joint frame.
DecodeStatus UnpackTelemetryJointsLeft(uint32_t id, const uint8_t* data, uint8_t dlc,
                                       TelemetryJointsLeft* out);
/// Unpacks the right telemetry joint frame.
DecodeStatus UnpackTelemetryJointsRight(uint32_t id, const uint8_t* data, uint8_t dlc,
                                        TelemetryJointsRight* out);
/// Unpacks the joint reference frame (an ankle without a reference comes out NaN).
DecodeStatus UnpackTelemetryJointRefs(uint32_t id, const uint8_t* data, uint8_t dlc,
                                      TelemetryJointRefs* out);

}  // namespace halemu::bridge
