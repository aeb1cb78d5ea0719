// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include "halemu/emu/noise.hpp"
#include "halemu/emu/sampled_channel.hpp"

/// One power unit (motor, gear, driver, potentiometer) of the suit: a torque command in,
/// an applied joint torque out, measurements back (docs/devices.md).
namespace halemu::emu {

/// Potentiometer scale of the nominal calibration, rad per ADC count (340 deg / 4096).
inline constexpr double kPotRadPerCount = 1.4490e-3;
/// Count at theta = 0 of the nominal calibration.
inline constexpr double kPotZeroCount = 2048.0;
/// Largest 12-bit count.
inline constexpr int kPotMaxCount = 4095;

/// Nominal calibration counts = 2048 + theta / 1.4490e-3, rounded to the nearest count and
/// clamped to 0..4095 (docs/conventions.md).
uint16_t NominalPotCounts(double theta_rad);

/// Status code a power unit reports (uint8 on the bus). 0 = no fault.
enum class PowerUnitFault : uint8_t {
  kNone = 0,
  kCommandTimeout = 1,   ///< no command for command_timeout_us: output stage off, latched
  kOverCurrent = 2,      ///< reserved (fault injection)
  kOverTemperature = 3,  ///< reserved (fault injection)
  kPotentiometer = 4,    ///< reserved (fault injection)
  kInternal = 5,         ///< reserved (fault injection)
};

/// What a unit's own watchdog does when commands stop for command_timeout_us (its reaction
/// to losing its master), after the CiA 402 drive objects (docs/devices.md, "Safe states"):
enum class TimeoutAction : uint8_t {
  /// Safe torque off: the output stage off, the joint coasts (0x6007 = 2 disable voltage;
  /// STO, stop category 0).
  kTorqueOff = 0,
  /// Dynamic brake: the phases shorted, torque -brake_damping x joint speed, zero at
  /// standstill (0x6007 = 1 fault, 0x605E = -2 vendor-specific short-circuit brake).
  kBrake = 1,
  /// Local hold: the drive closes its own position loop on its pot at the angle it had at
  /// the timeout, keeping the torque it was giving (bumpless), for hold_duration_us, then
  /// brakes (0x6007 = 3 quick stop, 0x605A = 6: stay in quick-stop-active; the duration and
  /// the brake after it are this suit's vendor-specific part).
  kHold = 2,
};

/// The action's scenario word ("torque_off", "brake", "hold").
const char* TimeoutActionName(TimeoutAction action);

/// What the unit is doing because its watchdog fired (PowerUnitState::reaction).
enum class UnitReaction : uint8_t {
  kNone = 0,   ///< normal operation, or off
  kHold = 1,   ///< holding its angle on its own
  kBrake = 2,  ///< windings shorted
};

/// What an output stage that is off does with the windings (PowerUnitParams::off_state).
enum class OffState : uint8_t {
  /// Open: the bridge's switches all off; the back EMF of a joint moved by hand stays below
  /// the bus voltage, so no current flows (the body diodes never conduct): gear and motor
  /// friction only.
  kOpen = 0,
  /// Shorted: the drive closes its low-side switches whenever it is off (dynamic braking at
  /// disable, as many servo drives do): brake_damping_Nms_per_rad on top of the friction.
  kShorted = 1,
};

/// The off state's scenario word ("open", "shorted").
const char* OffStateName(OffState state);

/// What the firmware sends one power unit each control period.
struct PowerUnitCommand {
  double torque_Nm = 0.0;  ///< joint torque, flexion positive
  bool enable = false;     ///< output stage on
};

/// Parameters of one power unit. Defaults: docs/conventions.md (ratings, rate limit,
/// timeout) and plausible small-drive values (lag, friction, sensors).
struct PowerUnitParams {
  double torque_limit_Nm = 60.0;               ///< peak rating (hip 70, knee 60, ankle 40), > 0
  double torque_rate_limit_Nm_per_s = 1000.0;  ///< slope limit on the torque reference, > 0
  double current_loop_tau_s = 0.0015;          ///< first-order lag of the current loop, > 0
  double coulomb_friction_Nm = 0.3;            ///< gear Coulomb friction at the joint, >= 0
  double viscous_friction_Nms_per_rad = 0.05;  ///< gear viscous friction at the joint, >= 0
  double friction_smoothing_radps = 0.02;      ///< Coulomb term = Fc tanh(qd / this), > 0
  uint64_t command_timeout_us = 50000;         ///< watchdog: no command this long -> timeout_action
  /// What the watchdog does (the suit's default: hold, docs/safety.md "The suit's safe states").
  TimeoutAction timeout_action = TimeoutAction::kHold;
  /// Dynamic brake: joint torque per joint speed of the shorted windings (kt^2 / R at the
  /// joint), N m s/rad, > 0; the torque is clamped to torque_limit_Nm.
  double brake_damping_Nms_per_rad = 60.0;
  double hold_stiffness_Nm_per_rad = 400.0;    ///< hold: position gain on the unit's angle
  double hold_damping_Nms_per_rad = 20.0;      ///< hold: velocity gain
  uint64_t hold_duration_us = 30000000;        ///< hold this long, then brake
  /// Back-drive resistance of the unit while it does not deliver torque (docs/model.md, "A
  /// power unit that is off"): the torque at the joint needed to start turning the gear and
  /// motor from rest (breakaway, the catalogue's back-driving torque), N m, >= 0.
  double backdrive_breakaway_Nm = 3.0;
  /// Back-drive Coulomb torque once it turns, N m, 0..backdrive_breakaway_Nm.
  double backdrive_kinetic_Nm = 2.4;
  /// Back-drive viscous torque per joint speed (gear churning, reflected motor losses).
  double backdrive_viscous_Nms_per_rad = 0.5;
  /// Stick model: stiffness of the joint about the angle it stuck at (the gear's own
  /// torsional compliance and the bristle of the friction model), N m/rad, > 0. Bounded
  /// by the step: h^2 k / I well below 1 for the lightest joint (the ankle, I ~ 0.015).
  double stick_stiffness_Nm_per_rad = 1000.0;
  /// Stick model: damping of that spring, N m s/rad, >= 0: near critical, 2 sqrt(k I), for
  /// the joint's smallest inertia, so that a load below breakaway does not overshoot past
  /// it, and h c / I < 2 (the scenario's defaults per joint: hip 40, knee 30, ankle 6).
  double stick_damping_Nms_per_rad = 6.0;
  /// What an output stage that is off does with the windings.
  OffState off_state = OffState::kOpen;
  double torque_constant_Nm_per_A = 6.0;       ///< joint torque per motor current, > 0
  double current_noise_A = 0.02;               ///< current sensor noise (std dev), >= 0
  double current_resolution_A = 0.01;          ///< current quantum (bus: int16, 0.01 A), > 0
  double pot_offset_rad = 0.0;                 ///< mounting offset: the pot reads theta + offset
  double pot_gain = 1.0;                       ///< scale error of the pot (1 = nominal)
  double pot_noise_counts = 0.5;          ///< ADC noise (std dev, counts) before rounding, >= 0
  SamplingParams sampling{1000, 200, 0};  ///< measurement timing
};

/// One sample of a power unit as it would go on the bus.
struct PowerUnitMeasurement {
  uint64_t t_us = 0;                ///< time the sample was taken
  uint32_t seq = 0;                 ///< delivered samples since reset, from 1 (0: none yet)
  uint16_t pot_counts = 0;          ///< 12-bit ADC counts, 0..4095
  double current_A = 0.0;           ///< motor current, A, quantised
  double torque_estimate_Nm = 0.0;  ///< current x torque constant, N m
  bool enabled = false;             ///< output stage on
  PowerUnitFault fault = PowerUnitFault::kNone;
  uint8_t alive = 0;  ///< counts samples taken, wraps at 256
};

/// The drive's internal (true) state, for the trace and the oracle.
struct PowerUnitState {
  double command_Nm = 0.0;       ///< last accepted command
  double reference_Nm = 0.0;     ///< command after torque and rate limits
  double motor_torque_Nm = 0.0;  ///< after the current loop (what the current measures)
  double friction_Nm = 0.0;      ///< gear friction on the joint (opposes motion)
  double joint_torque_Nm = 0.0;  ///< motor + friction: what the joint receives
  bool enabled = false;
  PowerUnitFault fault = PowerUnitFault::kNone;
  bool heard_command = false;  ///< a command arrived since reset (arms the timeout)
  uint64_t last_command_us = 0;
  UnitReaction reaction = UnitReaction::kNone;  ///< what the watchdog's action is doing
  uint64_t reaction_start_us = 0;               ///< when the watchdog fired
  double hold_angle_rad = 0.0;       ///< kHold: the angle held (the unit's own measurement)
  double hold_feedforward_Nm = 0.0;  ///< kHold: the motor torque at the timeout
  bool backdriven = false;    ///< the back-drive friction (stick model) is in force
  bool slipping = false;      ///< stick model: turning (kinetic), else stuck (static)
  bool slip_moved = false;    ///< stick model: it has turned the way it slips since breakaway
  double slip_direction = 0.0;  ///< stick model: +1 / -1, the way it slips
  double stick_anchor_rad = 0.0;  ///< stick model: the angle its spring pulls towards
  uint8_t alive = 0;
};

/// The motor model. Every physics step: the command is clamped to +-torque_limit, slewed at
/// most torque_rate_limit (the reference), passed through the current loop's first-order lag
/// (the motor torque), and gear friction is added (the joint torque):
/// - while the unit delivers torque (enabled, or its watchdog's hold), the running gear's
///   -(Fc tanh(qd/v0) + b qd);
/// - while it does not (never enabled since power-on, disabled, torque off after a fault, or
///   its watchdog's brake), the back-drive resistance of gear and motor, a stick model (an
///   elasto-plastic anchor, after Hayward & Armstrong 2000): stuck, the joint is held by a
///   spring-damper k (anchor - q) - c qd about the angle it stuck at, up to
///   backdrive_breakaway_Nm; beyond it the joint slips against backdrive_kinetic_Nm (the
///   anchor re-set where it stops) plus backdrive_viscous qd, and sticks again when its
///   speed reverses. With off_state = shorted, an output stage that is off also
///   brakes -brake_damping qd. A stick is stable at any step the spring is (no sign switch
///   at zero speed: no chatter), and a load below breakaway holds with a deflection load / k.
/// Enable/disable: enable = false turns the output stage off (reference 0 at once, the
/// current decays with the loop lag). Command timeout (the unit's watchdog): once a command
/// has been heard, no command for command_timeout_us latches kCommandTimeout, reports the
/// unit disabled (no longer under its master's control) and runs timeout_action:
/// - kTorqueOff: reference 0, the joint coasts;
/// - kBrake: motor torque = -clamp(brake_damping x qd, +-torque_limit), zero at standstill;
/// - kHold: reference = hold_feedforward + hold_stiffness (hold_angle - q) - hold_damping qd
///   (clamped, slewed, through the current loop) for hold_duration_us, then kBrake.
/// A command with enable = false acknowledges the fault and ends the reaction (disable
/// voltage: the joint is free); a later enable = true enables again. During a hold (not
/// after it has turned into a brake) a command with enable = true takes the unit back
/// (CiA 402 quick-stop-active -> operation enabled) with its reference preset to the hold's
/// torque, so the firmware resumes bumplessly from the state the unit is in. No unit
/// resumes by itself. A non-finite torque command is ignored like a corrupted frame.
class PowerUnit {
 public:
  explicit PowerUnit(const PowerUnitParams& params = {});
  const PowerUnitParams& Params() const { return params_; }
  /// Back to the power-on state: disabled, no fault, nothing heard, alive 0 (and the gear
  /// released: the next step sticks it where it is).
  void Reset();
  /// A power cycle of the drive (unpowered or booting): its electronics back to the
  /// power-on state, the gear's stick state kept (the mechanism does not reboot).
  void ResetElectronics();
  /// A command arrives at t_us.
  void ReceiveCommand(uint64_t t_us, const PowerUnitCommand& command);
  /// Advances the drive by dt_s to time t_us (the end of the step) with the joint at
  /// joint_angle_rad (true angle; the hold closes its loop on it, as on the unit's own pot)
  /// moving at joint_velocity_radps; returns the joint torque for this step, N m.
  double Step(uint64_t t_us, double dt_s, double joint_angle_rad, double joint_velocity_radps);
  /// Takes one sample of the joint angle theta_rad (true) and the drive state.
  PowerUnitMeasurement Measure(double theta_rad, NoiseSource& noise);
  const PowerUnitState& State() const { return state_; }

 private:
  /// The watchdog fired at t_us with the joint at joint_angle_rad: begins timeout_action.
  void StartReaction(uint64_t t_us, double joint_angle_rad);
  /// The back-drive friction (stick model) on the joint at q moving at qd, N m.
  double BackdriveFriction(double joint_angle_rad, double joint_velocity_radps);

  PowerUnitParams params_;
  PowerUnitState state_;
};

}  // namespace halemu::emu
