// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

/// Inputs, outputs and telemetry of the firmware controller core (docs/conventions.md,
/// "The firmware core contract"). Plain fixed-size structs: the platform layer fills Inputs
/// from decoded CAN frames and sends Outputs; nothing here allocates or does I/O.
namespace halemu::fw {

/// Number of actuated joints / power units; index = side * 3 + joint.
inline constexpr int kNumJoints = 6;
/// Number of legs (left 0, right 1).
inline constexpr int kNumSides = 2;
/// Joints per leg (hip 0, knee 1, ankle 2).
inline constexpr int kJointsPerLeg = 3;
/// FRF pads per shoe (toe 0, ball 1, heel 2).
inline constexpr int kPadsPerShoe = 3;

/// Joint within a leg.
enum JointType : int { kHip = 0, kKnee = 1, kAnkle = 2 };
/// Leg side.
enum Side : int { kLeft = 0, kRight = 1 };
/// FRF pad within a shoe.
enum Pad : int { kToe = 0, kBall = 1, kHeel = 2 };

/// Index of a joint / power unit in the six-element arrays: side * 3 + joint.
constexpr int JointIndex(int side, int joint) { return side * kJointsPerLeg + joint; }

/// Status a power unit reports about itself (decoded by the platform layer).
struct PowerUnitStatus {
  bool enabled = false;     ///< the unit's output stage is enabled (after a reboot: false)
  uint8_t fault_code = 0;   ///< the unit's own fault code; 0 = no fault
};

/// One power unit's measurements for this period.
struct PowerUnitInput {
  uint16_t pot_counts = 2048;  ///< potentiometer, 12-bit ADC counts (0..4095)
  float current_A = 0.0F;      ///< motor current, A (signed, flexion torque positive)
  PowerUnitStatus status{};    ///< the unit's self-reported status
  bool fresh = false;          ///< a new valid sample arrived this period
  bool comm_error = false;     ///< the platform layer rejected a frame of this node this
                               ///< period (E2E check, alive counter, DLC, wrong sender)
  uint32_t age_us = 0;         ///< time since the last valid sample, us
};

/// One shoe's measurements for this period.
struct ShoeInput {
  std::array<float, kPadsPerShoe> frf_N{};  ///< normal force per pad (toe, ball, heel), N, >= 0
  float airbag_kg = 0.0F;  ///< load on this sole measured by the air bag, kg (force / g)
  bool fresh = false;      ///< a new valid sample arrived this period
  bool comm_error = false; ///< the platform layer rejected a frame of this node this period
  uint32_t age_us = 0;     ///< time since the last valid sample, us
};

/// The waist-box accelerometer's measurement for this period.
struct AccelInput {
  /// Specific force in the box frame (x forward, y left, z up when upright), m/s^2;
  /// upright at rest (0, 0, +9.81).
  std::array<float, 3> specific_force_mps2{0.0F, 0.0F, 9.81F};
  bool fresh = false;      ///< a new valid sample arrived this period
  bool comm_error = false; ///< the platform layer rejected a frame of this node this period
  uint32_t age_us = 0;     ///< time since the last valid sample, us
};

/// Everything the core sees in one control period.
struct Inputs {
  uint64_t t_us = 0;  ///< time stamp of this period, us (monotonic, from the platform clock)
  std::array<PowerUnitInput, kNumJoints> power_unit{};  ///< index = side * 3 + joint
  std::array<ShoeInput, kNumSides> shoe{};              ///< left 0, right 1
  AccelInput accel{};                                   ///< waist accelerometer
  bool estop = false;            ///< therapist's emergency stop (latched by the core)
  /// of which: the panel silent past its timeout (a lost safety input reads as pressed);
  /// false when it was heard pressed
  bool estop_silent = false;
  bool restart_request = false;  ///< manual restart after a latched fault (acts on its rising edge)
};

/// Phase of the transfer (paper's phases 0-4).
enum class Phase : uint8_t {
  kSitting = 0,     ///< 0: seated, motors passive, waiting for the intention to stand
  kSitToStand = 1,  ///< 1: rising
  kStanding = 2,    ///< 2: standing, balance held, waiting for the intention to sit
  kStandToSit = 3,  ///< 3: descending
  kSeating = 4,     ///< 4: torques decay to the seated state
};

/// Fault bits (Telemetry::fault_bits). Rationale, detection time and reaction per phase in
/// docs/safety.md. All are latched until a manual restart with the condition gone.
enum FaultBit : uint32_t {
  kFaultEstop = 1U << 0,             ///< emergency stop pressed
  kFaultUnitTimeout = 1U << 1,       ///< a power unit stopped reporting
  kFaultUnitReported = 1U << 2,      ///< a unit reports a fault or is disabled unexpectedly
  kFaultPotRange = 1U << 3,          ///< pot open/short or angle outside the joint's range
  kFaultPotJump = 1U << 4,           ///< pot samples jump implausibly (persisting spike/step)
  kFaultJointSpeed = 1U << 5,        ///< joint faster than the speed limit (runaway)
  kFaultTorqueTracking = 1U << 6,    ///< measured torque (current) disagrees with the command
  kFaultOvercurrent = 1U << 7,       ///< motor current beyond its limit
  kFaultShoeTimeout = 1U << 8,       ///< a shoe stopped reporting
  kFaultFrfRange = 1U << 9,          ///< an FRF pad negative, non-finite or saturated
  kFaultFrfPlausibility = 1U << 10,  ///< FRF sum disagrees with the air bag or the weight
  kFaultAccelTimeout = 1U << 11,     ///< the accelerometer stopped reporting
  kFaultAccelMagnitude = 1U << 12,   ///< |specific force| far from g for too long, or non-finite
  kFaultTrunkConsistency = 1U << 13, ///< accelerometer trunk angle disagrees with the pots
  kFaultCommIntegrity = 1U << 14,    ///< repeated rejected frames (E2E/counter) from one node
  kFaultAsymmetry = 1U << 15,        ///< left and right joint angles disagree
  kFaultTrackingError = 1U << 16,    ///< a joint does not follow its reference (locked / weak)
  kFaultDeadline = 1U << 17,         ///< control period overrun or time stamp not monotonic
  kFaultSelfTest = 1U << 18,         ///< start-up posture check failed (not seated-plausible)
  kFaultParams = 1U << 19,           ///< parameter set invalid: never enables
  kFaultDescentOverrun = 1U << 20,   ///< knee beyond the expected seat angle (chair missing)
  kFaultTransferTimeout = 1U << 21,  ///< a transfer phase lasted far longer than planned
  kFaultChainConsistency = 1U << 22, ///< the two legs' pot chains disagree on the trunk angle
  kFaultPotStuck = 1U << 23,         ///< a pot still while the same joint of the other leg moves
  /// the link to the units lost: a unit reports its own command timeout (its watchdog's
  /// safe state runs), or link_loss_min_units fall silent together; those units are taken
  /// back bumplessly, never switched off for it (docs/safety.md, "Link resume")
  kFaultLinkLost = 1U << 24,
  /// a unit delivers only part of its command (its current short of it by more than
  /// partial_torque_fraction); the unit is named and kept working (docs/safety.md)
  kFaultPartialTorque = 1U << 25,
};

/// PowerUnitStatus::fault_code of a unit whose own watchdog found no command for its
/// command timeout (docs/devices.md, status codes): its timeout_action is running
inline constexpr uint8_t kUnitFaultCodeCommandTimeout = 1;

/// Supervisor reaction in force (Telemetry::reaction).
enum class Reaction : uint8_t {
  kNone = 0,         ///< normal operation
  kInhibitStart = 1, ///< transfer continues / motors passive, but no new transfer may start
  kHold = 2,         ///< protective stop (ISO 13482 cat. 2): references frozen, posture held
  kTorqueOff = 3,    ///< all power units disabled (only where the wearer is seated)
  /// protective stop that lowers him onto the seat along a bounded plan (a controlled sit:
  /// docs/safety.md, "Lowering"); the same latch as kHold, no phase transition
  kLower = 4,
  /// a rise that did not bring him over his feet by the stated point is taken back: he is
  /// lowered onto the seat along the stop's bounded plan, then seated again (phase 0), no
  /// fault latched (docs/controller.md section 2, "Arrival"; DBC VAL_ REACTION 5)
  kReturnToSeat = 5,
};

/// Telemetry for the monitor, the CAN layer and the emulator's trace. Fixed size.
struct Telemetry {
  Phase phase = Phase::kSitting;        ///< current phase
  Reaction reaction = Reaction::kNone;  ///< supervisor reaction in force
  uint32_t fault_bits = 0;              ///< latched FaultBit set
  uint8_t joint_fault_mask = 0;         ///< bit j: joint j has a latched joint-specific fault
  uint8_t joint_off_mask = 0;           ///< bit j: power unit j disabled by the supervisor
  uint8_t shoe_fault_mask = 0;          ///< bit s: shoe s has a latched fault
  uint8_t start_conditions = 0;         ///< bits: 0 hip (1), 1 COP (2), 2 FRF (3), 3 trunk lean,
                                        ///< 4 armed (raw, before debounce)
  bool restart_refused = false;         ///< last restart request refused (a fault persists)
  uint32_t time_in_phase_us = 0;        ///< time since the phase began, us
  float x_cop_m = 0.0F;                 ///< system COP (12) from the ankle axis, m (forward +)
  float cop_pct = 0.0F;                 ///< COP, % of the support polygon (heel 0, toe 100)
  bool cop_valid = false;               ///< enough load on the feet for a COP
  std::array<float, kNumSides> foot_cop_m{};  ///< per-foot COP (11), m
  float frf_total_N = 0.0F;             ///< sum of the six FRF pads, N
  float frf_per_kg_N_per_kg = 0.0F;     ///< F of condition (3): FRF sum / total mass, N/kg
  std::array<float, kNumSides> load_share{};  ///< upper-body weight share per leg (sums to 1)
  std::array<float, kNumJoints> joint_angle_rad{};     ///< decoded joint angles, rad
  std::array<float, kNumJoints> joint_speed_rad_s{};   ///< filtered joint speeds, rad/s
  float trunk_angle_rad = 0.0F;         ///< fused trunk pitch from vertical, rad (forward +)
  float trunk_angle_accel_rad = 0.0F;   ///< raw accelerometer trunk pitch atan2(-fx, fz), rad
  std::array<float, kNumSides> knee_ref_rad{};  ///< knee reference per leg, rad
  std::array<float, kNumSides> hip_ref_rad{};   ///< hip reference per leg (14), rad
  std::array<bool, kNumSides> hip_ref_saturated{};  ///< (14) had no exact solution this period
  /// Ankle angle reference per leg, rad, where the ankle runs a position loop (the descent's
  /// planned shank angle; the angle hold while the COP is unusable); NaN where it follows
  /// the COP reference (cop_ref_m) or is not driven (seated). For the telemetry.
  std::array<float, kNumSides> ankle_ref_rad{};
  float cop_ref_m = 0.0F;               ///< COP reference, m
  float cop_trim_m = 0.0F;              ///< measured-COP trim of the (14) target, m
  std::array<float, kNumJoints> gravity_torque_Nm{};  ///< gravity compensation (15)-(17), N m
  std::array<float, kNumJoints> law_torque_Nm{};  ///< control-law torque before limits, N m
  float decay = 1.0F;                   ///< phase-4 torque weight (1 -> 0)
  uint32_t params_invalid_field = 0;    ///< index of the first invalid parameter + 1 (0 = OK)
};

/// What the core commands in one period.
struct Outputs {
  std::array<float, kNumJoints> torque_cmd_Nm{};  ///< torque commands, N m, flexion positive
  std::array<bool, kNumJoints> enable{};          ///< power unit enable flags
  Telemetry telemetry{};                          ///< monitor / trace data
};

}  // namespace halemu::fw
