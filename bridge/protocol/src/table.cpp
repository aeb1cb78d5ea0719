// SPDX-License-Identifier: MIT
// The one table of messages and signal scalings. Must match bridge/protocol/halemu.dbc
// signal for signal: tests/bridge/dbc_check.py compares them (ids, DLC, bits, byte order,
// signedness, factor, offset, range, unit, sender, receivers, cycle times and offsets, E2E
// data IDs).
#include "halemu/bridge/protocol.hpp"

namespace halemu::bridge {
namespace {

// shared E2E header: CRC in byte 0, alive counter in the low nibble of byte 1
constexpr SignalDef kCrc{"E2E_CRC", 0, 8, false, 1.0F, 0.0F, 0.0F, 255.0F, ""};
constexpr SignalDef kCounter{"ALIVE_COUNTER", 8, 4, false, 1.0F, 0.0F, 0.0F, 15.0F, ""};

constexpr SignalDef kEstopSignals[] = {
    kCrc,
    kCounter,
    {"ESTOP_PRESSED", 12, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
    {"RESTART_REQUEST", 13, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
};

constexpr SignalDef kControllerEmergencySignals[] = {
    kCrc,
    kCounter,
    {"FAULT_BITS", 16, 32, false, 1.0F, 0.0F, 0.0F, 4294967295.0F, ""},
};

constexpr SignalDef kNodeEmergencySignals[] = {
    kCrc,
    kCounter,
    {"FAULT_ACTIVE", 12, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
    {"FAULT_CODE", 16, 8, false, 1.0F, 0.0F, 0.0F, 255.0F, ""},
};

constexpr SignalDef kSyncSignals[] = {
    kCrc,
    {"SYNC_COUNTER", 8, 8, false, 1.0F, 0.0F, 0.0F, 255.0F, ""},
};

constexpr SignalDef kTorqueCommandSignals[] = {
    kCrc,
    kCounter,
    {"ENABLE_HIP", 12, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
    {"ENABLE_KNEE", 13, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
    {"ENABLE_ANKLE", 14, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
    {"TORQUE_HIP", 16, 16, true, 0.01F, 0.0F, -100.0F, 100.0F, "Nm"},
    {"TORQUE_KNEE", 32, 16, true, 0.01F, 0.0F, -100.0F, 100.0F, "Nm"},
    {"TORQUE_ANKLE", 48, 16, true, 0.01F, 0.0F, -100.0F, 100.0F, "Nm"},
};

constexpr SignalDef kPowerUnitStatusSignals[] = {
    kCrc,
    kCounter,
    {"ENABLED", 12, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
    {"POT_COUNTS", 13, 12, false, 1.0F, 0.0F, 0.0F, 4095.0F, "counts"},
    {"FAULT_CODE", 25, 8, false, 1.0F, 0.0F, 0.0F, 255.0F, ""},
    {"CURRENT", 33, 16, true, 0.01F, 0.0F, -327.68F, 327.67F, "A"},
    {"TORQUE_ESTIMATE", 49, 15, true, 0.01F, 0.0F, -163.84F, 163.83F, "Nm"},
};

constexpr SignalDef kShoeFrfSignals[] = {
    kCrc,
    kCounter,
    {"FRF_TOE", 12, 11, false, 0.5F, 0.0F, 0.0F, 1000.0F, "N"},
    {"FRF_BALL", 23, 11, false, 0.5F, 0.0F, 0.0F, 1000.0F, "N"},
    {"FRF_HEEL", 34, 11, false, 0.5F, 0.0F, 0.0F, 1000.0F, "N"},
    {"AIRBAG_WEIGHT", 45, 11, false, 0.1F, 0.0F, 0.0F, 200.0F, "kg"},
    {"FAULT_CODE", 56, 8, false, 1.0F, 0.0F, 0.0F, 255.0F, ""},
};

constexpr SignalDef kAccelerometerSignals[] = {
    kCrc,
    kCounter,
    {"FAULT_CODE", 12, 4, false, 1.0F, 0.0F, 0.0F, 15.0F, ""},
    {"SPECIFIC_FORCE_X", 16, 16, true, 0.00125F, 0.0F, -39.2266F, 39.2266F, "m/s^2"},
    {"SPECIFIC_FORCE_Y", 32, 16, true, 0.00125F, 0.0F, -39.2266F, 39.2266F, "m/s^2"},
    {"SPECIFIC_FORCE_Z", 48, 16, true, 0.00125F, 0.0F, -39.2266F, 39.2266F, "m/s^2"},
};

constexpr SignalDef kTelemetryStateSignals[] = {
    {"PHASE", 0, 4, false, 1.0F, 0.0F, 0.0F, 15.0F, ""},
    {"REACTION", 4, 4, false, 1.0F, 0.0F, 0.0F, 15.0F, ""},
    {"FAULT_BITS", 8, 32, false, 1.0F, 0.0F, 0.0F, 4294967295.0F, ""},
    {"COP_X", 40, 12, true, 0.0005F, 0.0F, -1.024F, 1.0235F, "m"},
    {"COP_PCT", 52, 12, true, 0.1F, 0.0F, -204.8F, 204.7F, "%"},
};

constexpr SignalDef kTelemetryJointsLeftSignals[] = {
    {"HIP_ANGLE", 0, 16, true, 0.001F, 0.0F, -32.768F, 32.767F, "rad"},
    {"KNEE_ANGLE", 16, 16, true, 0.001F, 0.0F, -32.768F, 32.767F, "rad"},
    {"ANKLE_ANGLE", 32, 16, true, 0.001F, 0.0F, -32.768F, 32.767F, "rad"},
    {"TRUNK_ANGLE", 48, 16, true, 0.001F, 0.0F, -32.768F, 32.767F, "rad"},
};

constexpr SignalDef kTelemetryJointsRightSignals[] = {
    {"HIP_ANGLE", 0, 16, true, 0.001F, 0.0F, -32.768F, 32.767F, "rad"},
    {"KNEE_ANGLE", 16, 16, true, 0.001F, 0.0F, -32.768F, 32.767F, "rad"},
    {"ANKLE_ANGLE", 32, 16, true, 0.001F, 0.0F, -32.768F, 32.767F, "rad"},
    {"COP_REF_X", 48, 16, true, 0.0001F, 0.0F, -3.2768F, 3.2767F, "m"},
};

// the references per leg in 32 bits: hip and knee 11 bits (2 mrad, -1 rad offset: the
// joints' whole allowed range -0.8..2.6 rad and more), ankle 9 bits signed (2 mrad), and
// whether the ankle has a reference (it follows the COP outside its position loops)
constexpr SignalDef kTelemetryJointRefsSignals[] = {
    {"HIP_REF_L", 0, 11, false, 0.002F, -1.0F, -1.0F, 3.094F, "rad"},
    {"KNEE_REF_L", 11, 11, false, 0.002F, -1.0F, -1.0F, 3.094F, "rad"},
    {"ANKLE_REF_L", 22, 9, true, 0.002F, 0.0F, -0.512F, 0.510F, "rad"},
    {"ANKLE_REF_L_VALID", 31, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
    {"HIP_REF_R", 32, 11, false, 0.002F, -1.0F, -1.0F, 3.094F, "rad"},
    {"KNEE_REF_R", 43, 11, false, 0.002F, -1.0F, -1.0F, 3.094F, "rad"},
    {"ANKLE_REF_R", 54, 9, true, 0.002F, 0.0F, -0.512F, 0.510F, "rad"},
    {"ANKLE_REF_R_VALID", 63, 1, false, 1.0F, 0.0F, 0.0F, 1.0F, ""},
};

constexpr SignalDef kHeartbeatSignals[] = {
    kCrc,
    kCounter,
    {"NODE_STATE", 12, 4, false, 1.0F, 0.0F, 0.0F, 4.0F, ""},
};

template <size_t N>
constexpr uint8_t Count(const SignalDef (&)[N]) {
  return static_cast<uint8_t>(N);
}

// receiver sets
constexpr uint16_t kController = NodeBit(Node::kController);
constexpr uint16_t kMonitor = NodeBit(Node::kMonitor);
constexpr uint16_t kLeftUnits =
    NodeBit(Node::kPuHipL) | NodeBit(Node::kPuKneeL) | NodeBit(Node::kPuAnkleL);
constexpr uint16_t kRightUnits =
    NodeBit(Node::kPuHipR) | NodeBit(Node::kPuKneeR) | NodeBit(Node::kPuAnkleR);
constexpr uint16_t kSensorNodes =
    NodeBit(Node::kShoeL) | NodeBit(Node::kShoeR) | NodeBit(Node::kAccel);
constexpr uint16_t kDevices = kLeftUnits | kRightUnits | kSensorNodes | NodeBit(Node::kEstop);

// timing
constexpr uint32_t kHeartbeatUs = 100000;    // 10 Hz
constexpr uint32_t kTelemetryUs = 20000;     // 50 Hz: a display
// the joint references go half a telemetry period after the other three telemetry frames:
// all four in one control period would take 1027 us of the 1000 us (docs/protocol.md)
constexpr uint32_t kTelemetryRefsOffsetUs = 10000;
constexpr uint32_t kEstopUs = 10000;         // 100 Hz cyclic + on change
constexpr uint32_t kEstopMinUs = 5000;       // on-change frames at most every 5 ms
constexpr uint32_t kEmergencyMinUs = 20000;  // inhibit time of emergency messages

constexpr uint16_t DataId(uint32_t id) { return static_cast<uint16_t>(0x4000U + id); }

// one row per message; a helper keeps the rows short (timer offset 0 unless OffsetRow)
constexpr MessageDef Row(const char* name, uint32_t id, uint8_t dlc, MessageKind kind,
                         uint8_t instance, Node sender, uint16_t receivers, uint8_t ticks,
                         uint32_t cycle_us, uint32_t min_us, bool e2e, const SignalDef* sigs,
                         uint8_t n) {
  return MessageDef{name,
                    id,
                    dlc,
                    kind,
                    instance,
                    sender,
                    receivers,
                    ticks,
                    cycle_us,
                    0,
                    min_us,
                    e2e,
                    e2e ? DataId(id) : uint16_t{0},
                    sigs,
                    n};
}
// a timer message sent offset_us after its timer's start, then every cycle_us
constexpr MessageDef OffsetRow(MessageDef row, uint32_t offset_us) {
  row.cycle_offset_us = offset_us;
  return row;
}

#define HALEMU_SIGS(a) a, Count(a)
using K = MessageKind;
using N = Node;

}  // namespace

const MessageDef kMessages[] = {
    Row("ESTOP_STATUS", kEstopId, 2, K::kEstop, 0, N::kEstop, kController | kMonitor, 0, kEstopUs,
        kEstopMinUs, true, HALEMU_SIGS(kEstopSignals)),
    Row("EMCY_CONTROLLER", kControllerEmergencyId, 6, K::kControllerEmergency, 0, N::kController,
        kLeftUnits | kRightUnits | kMonitor, 0, 0, kEmergencyMinUs, true,
        HALEMU_SIGS(kControllerEmergencySignals)),
    Row("EMCY_PU_HIP_L", 0x021, 3, K::kNodeEmergency, 1, N::kPuHipL, kController | kMonitor, 0, 0,
        kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_PU_KNEE_L", 0x022, 3, K::kNodeEmergency, 2, N::kPuKneeL, kController | kMonitor, 0, 0,
        kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_PU_ANKLE_L", 0x023, 3, K::kNodeEmergency, 3, N::kPuAnkleL, kController | kMonitor, 0,
        0, kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_PU_HIP_R", 0x024, 3, K::kNodeEmergency, 4, N::kPuHipR, kController | kMonitor, 0, 0,
        kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_PU_KNEE_R", 0x025, 3, K::kNodeEmergency, 5, N::kPuKneeR, kController | kMonitor, 0, 0,
        kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_PU_ANKLE_R", 0x026, 3, K::kNodeEmergency, 6, N::kPuAnkleR, kController | kMonitor, 0,
        0, kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_SHOE_L", 0x027, 3, K::kNodeEmergency, 7, N::kShoeL, kController | kMonitor, 0, 0,
        kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_SHOE_R", 0x028, 3, K::kNodeEmergency, 8, N::kShoeR, kController | kMonitor, 0, 0,
        kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_ACCEL", 0x029, 3, K::kNodeEmergency, 9, N::kAccel, kController | kMonitor, 0, 0,
        kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("EMCY_ESTOP", 0x02A, 3, K::kNodeEmergency, 10, N::kEstop, kController | kMonitor, 0, 0,
        kEmergencyMinUs, true, HALEMU_SIGS(kNodeEmergencySignals)),
    Row("SYNC", kSyncId, 2, K::kSync, 0, N::kController, kDevices & ~NodeBit(N::kEstop), 1, 0, 0,
        true, HALEMU_SIGS(kSyncSignals)),
    Row("TORQUE_CMD_L", 0x050, 8, K::kTorqueCommand, 0, N::kController, kLeftUnits, 1, 0, 0, true,
        HALEMU_SIGS(kTorqueCommandSignals)),
    Row("TORQUE_CMD_R", 0x051, 8, K::kTorqueCommand, 1, N::kController, kRightUnits, 1, 0, 0, true,
        HALEMU_SIGS(kTorqueCommandSignals)),
    Row("PU_HIP_L_STATUS", 0x100, 8, K::kPowerUnitStatus, 0, N::kPuHipL, kController, 1, 0, 0, true,
        HALEMU_SIGS(kPowerUnitStatusSignals)),
    Row("PU_KNEE_L_STATUS", 0x101, 8, K::kPowerUnitStatus, 1, N::kPuKneeL, kController, 1, 0, 0,
        true, HALEMU_SIGS(kPowerUnitStatusSignals)),
    Row("PU_ANKLE_L_STATUS", 0x102, 8, K::kPowerUnitStatus, 2, N::kPuAnkleL, kController, 1, 0, 0,
        true, HALEMU_SIGS(kPowerUnitStatusSignals)),
    Row("PU_HIP_R_STATUS", 0x103, 8, K::kPowerUnitStatus, 3, N::kPuHipR, kController, 1, 0, 0, true,
        HALEMU_SIGS(kPowerUnitStatusSignals)),
    Row("PU_KNEE_R_STATUS", 0x104, 8, K::kPowerUnitStatus, 4, N::kPuKneeR, kController, 1, 0, 0,
        true, HALEMU_SIGS(kPowerUnitStatusSignals)),
    Row("PU_ANKLE_R_STATUS", 0x105, 8, K::kPowerUnitStatus, 5, N::kPuAnkleR, kController, 1, 0, 0,
        true, HALEMU_SIGS(kPowerUnitStatusSignals)),
    Row("SHOE_L_FRF", 0x110, 8, K::kShoeFrf, 0, N::kShoeL, kController, 2, 0, 0, true,
        HALEMU_SIGS(kShoeFrfSignals)),
    Row("SHOE_R_FRF", 0x111, 8, K::kShoeFrf, 1, N::kShoeR, kController, 2, 0, 0, true,
        HALEMU_SIGS(kShoeFrfSignals)),
    Row("ACCEL", kAccelerometerId, 8, K::kAccelerometer, 0, N::kAccel, kController, 2, 0, 0, true,
        HALEMU_SIGS(kAccelerometerSignals)),
    Row("TELEMETRY_STATE", kTelemetryStateId, 8, K::kTelemetryState, 0, N::kController, kMonitor, 0,
        kTelemetryUs, 0, false, HALEMU_SIGS(kTelemetryStateSignals)),
    Row("TELEMETRY_JOINTS_L", kTelemetryJointsLeftId, 8, K::kTelemetryJointsLeft, 0, N::kController,
        kMonitor, 0, kTelemetryUs, 0, false, HALEMU_SIGS(kTelemetryJointsLeftSignals)),
    Row("TELEMETRY_JOINTS_R", kTelemetryJointsRightId, 8, K::kTelemetryJointsRight, 0,
        N::kController, kMonitor, 0, kTelemetryUs, 0, false,
        HALEMU_SIGS(kTelemetryJointsRightSignals)),
    OffsetRow(Row("TELEMETRY_JOINT_REFS", kTelemetryJointRefsId, 8, K::kTelemetryJointRefs, 0,
                  N::kController, kMonitor, 0, kTelemetryUs, 0, false,
                  HALEMU_SIGS(kTelemetryJointRefsSignals)),
              kTelemetryRefsOffsetUs),
    Row("HEARTBEAT_CONTROLLER", 0x700, 2, K::kHeartbeat, 0, N::kController, kDevices, 0,
        kHeartbeatUs, 0, true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_PU_HIP_L", 0x701, 2, K::kHeartbeat, 1, N::kPuHipL, kController, 0, kHeartbeatUs,
        0, true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_PU_KNEE_L", 0x702, 2, K::kHeartbeat, 2, N::kPuKneeL, kController, 0,
        kHeartbeatUs, 0, true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_PU_ANKLE_L", 0x703, 2, K::kHeartbeat, 3, N::kPuAnkleL, kController, 0,
        kHeartbeatUs, 0, true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_PU_HIP_R", 0x704, 2, K::kHeartbeat, 4, N::kPuHipR, kController, 0, kHeartbeatUs,
        0, true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_PU_KNEE_R", 0x705, 2, K::kHeartbeat, 5, N::kPuKneeR, kController, 0,
        kHeartbeatUs, 0, true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_PU_ANKLE_R", 0x706, 2, K::kHeartbeat, 6, N::kPuAnkleR, kController, 0,
        kHeartbeatUs, 0, true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_SHOE_L", 0x707, 2, K::kHeartbeat, 7, N::kShoeL, kController, 0, kHeartbeatUs, 0,
        true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_SHOE_R", 0x708, 2, K::kHeartbeat, 8, N::kShoeR, kController, 0, kHeartbeatUs, 0,
        true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_ACCEL", 0x709, 2, K::kHeartbeat, 9, N::kAccel, kController, 0, kHeartbeatUs, 0,
        true, HALEMU_SIGS(kHeartbeatSignals)),
    Row("HEARTBEAT_ESTOP", 0x70A, 2, K::kHeartbeat, 10, N::kEstop, kController, 0, kHeartbeatUs, 0,
        true, HALEMU_SIGS(kHeartbeatSignals)),
};

const size_t kMessageCount = sizeof(kMessages) / sizeof(kMessages[0]);

#undef HALEMU_SIGS

}  // namespace halemu::bridge
