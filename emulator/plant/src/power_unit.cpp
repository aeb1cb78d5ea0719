// SPDX-License-Identifier: MIT
#include "halemu/emu/power_unit.hpp"

#include <algorithm>
#include <cmath>

namespace halemu::emu {

namespace {
/// Stick model: a slip that has not yet moved its way ends once it turns back faster than
/// this, rad/s (the load fell away at the breakaway instant).
constexpr double kSlipReverse_radps = 1.0e-3;
/// Stick model: a unit that stops delivering while its joint turns faster than this, rad/s,
/// begins slipping (checked only at that instant).
constexpr double kStickEntrySpeed_radps = 0.05;
}  // namespace

uint16_t NominalPotCounts(double theta_rad) {
  const double counts = std::round(kPotZeroCount + theta_rad / kPotRadPerCount);
  return static_cast<uint16_t>(std::clamp(counts, 0.0, static_cast<double>(kPotMaxCount)));
}

const char* TimeoutActionName(TimeoutAction action) {
  switch (action) {
    case TimeoutAction::kTorqueOff:
      return "torque_off";
    case TimeoutAction::kBrake:
      return "brake";
    case TimeoutAction::kHold:
      return "hold";
  }
  return "?";
}

const char* OffStateName(OffState state) {
  return state == OffState::kShorted ? "shorted" : "open";
}

PowerUnit::PowerUnit(const PowerUnitParams& params) : params_(params) { Reset(); }

void PowerUnit::Reset() { state_ = PowerUnitState{}; }

void PowerUnit::ResetElectronics() {
  PowerUnitState fresh;
  // the gear's mechanical state (stuck where it is, or turning) does not reboot
  fresh.backdriven = state_.backdriven;
  fresh.slipping = state_.slipping;
  fresh.slip_moved = state_.slip_moved;
  fresh.slip_direction = state_.slip_direction;
  fresh.stick_anchor_rad = state_.stick_anchor_rad;
  state_ = fresh;
}

void PowerUnit::ReceiveCommand(uint64_t t_us, const PowerUnitCommand& command) {
  if (!std::isfinite(command.torque_Nm)) return;
  state_.heard_command = true;
  state_.last_command_us = t_us;
  state_.command_Nm = command.torque_Nm;
  // a latched fault is acknowledged by a disable (which also ends the watchdog's reaction:
  // disable voltage), and only then may enable work again; a hold is taken back by an enable
  if (!command.enable) {
    state_.enabled = false;
    state_.fault = PowerUnitFault::kNone;
    state_.reaction = UnitReaction::kNone;
  } else if (state_.reaction == UnitReaction::kHold) {
    state_.reaction = UnitReaction::kNone;
    state_.fault = PowerUnitFault::kNone;
    state_.enabled = true;
    state_.reference_Nm = state_.motor_torque_Nm;  // bumpless: slew on from the hold's torque
  } else if (state_.fault == PowerUnitFault::kNone) {
    state_.enabled = true;
  }
}

void PowerUnit::StartReaction(uint64_t t_us, double joint_angle_rad) {
  state_.reaction_start_us = t_us;
  switch (params_.timeout_action) {
    case TimeoutAction::kTorqueOff:
      state_.reaction = UnitReaction::kNone;
      break;
    case TimeoutAction::kBrake:
      state_.reaction = UnitReaction::kBrake;
      break;
    case TimeoutAction::kHold:
      state_.reaction = UnitReaction::kHold;
      state_.hold_angle_rad = joint_angle_rad;
      state_.hold_feedforward_Nm = state_.enabled ? state_.motor_torque_Nm : 0.0;
      break;
  }
}

double PowerUnit::Step(uint64_t t_us, double dt_s, double joint_angle_rad,
                       double joint_velocity_radps) {
  // the watchdog: fault latched, the unit leaves its master's control, the action runs
  if (state_.heard_command && t_us >= state_.last_command_us &&
      t_us - state_.last_command_us >= params_.command_timeout_us &&
      state_.fault == PowerUnitFault::kNone) {
    state_.fault = PowerUnitFault::kCommandTimeout;
    StartReaction(t_us, joint_angle_rad);
    state_.enabled = false;
  }
  // a hold that has lasted its duration turns into the brake
  if (state_.reaction == UnitReaction::kHold &&
      t_us - state_.reaction_start_us >= params_.hold_duration_us) {
    state_.reaction = UnitReaction::kBrake;
  }
  const double limit = params_.torque_limit_Nm;
  const double max_step = params_.torque_rate_limit_Nm_per_s * dt_s;
  const double alpha = 1.0 - std::exp(-dt_s / params_.current_loop_tau_s);
  // delivering torque: under its master's current loop, or its own hold's
  const bool delivering = state_.enabled || state_.reaction == UnitReaction::kHold;
  const bool shorted = state_.reaction == UnitReaction::kBrake ||
                       (!delivering && params_.off_state == OffState::kShorted);
  if (shorted) {
    // shorted windings: the back EMF drives the current, no reference, no current loop
    state_.reference_Nm = 0.0;
    state_.motor_torque_Nm =
        std::clamp(-params_.brake_damping_Nms_per_rad * joint_velocity_radps, -limit, limit);
  } else {
    // reference: torque limit, then slew limit; zero at once when off
    if (delivering) {
      double target = state_.command_Nm;
      if (state_.reaction == UnitReaction::kHold) {
        target = state_.hold_feedforward_Nm +
                 params_.hold_stiffness_Nm_per_rad * (state_.hold_angle_rad - joint_angle_rad) -
                 params_.hold_damping_Nms_per_rad * joint_velocity_radps;
      }
      target = std::clamp(target, -limit, limit);
      state_.reference_Nm += std::clamp(target - state_.reference_Nm, -max_step, max_step);
    } else {
      state_.reference_Nm = 0.0;
    }
    // current loop: first-order lag (exact discretisation)
    state_.motor_torque_Nm += alpha * (state_.reference_Nm - state_.motor_torque_Nm);
  }
  if (delivering) {
    // the running gear's friction
    state_.backdriven = false;
    state_.friction_Nm =
        -(params_.coulomb_friction_Nm *
              std::tanh(joint_velocity_radps / params_.friction_smoothing_radps) +
          params_.viscous_friction_Nms_per_rad * joint_velocity_radps);
  } else {
    // not delivering: the joint back-drives gear and motor
    state_.friction_Nm = BackdriveFriction(joint_angle_rad, joint_velocity_radps);
  }
  state_.joint_torque_Nm = state_.motor_torque_Nm + state_.friction_Nm;
  return state_.joint_torque_Nm;
}

double PowerUnit::BackdriveFriction(double q_rad, double qd_radps) {
  const double breakaway = params_.backdrive_breakaway_Nm;
  const double kinetic = params_.backdrive_kinetic_Nm;
  if (!state_.backdriven) {
    // it sticks where it is when it stops delivering; a joint still turning slips on
    state_.backdriven = true;
    state_.stick_anchor_rad = q_rad;
    state_.slipping = std::abs(qd_radps) > kStickEntrySpeed_radps;
    state_.slip_moved = state_.slipping;
    state_.slip_direction = qd_radps >= 0.0 ? 1.0 : -1.0;
  }
  if (state_.slipping) {
    const double along = qd_radps * state_.slip_direction;
    if (along > 0.0) state_.slip_moved = true;
    // it sticks again once its speed reverses (or, before it has moved, clearly reverses:
    // the load fell away at the breakaway instant)
    const bool stops = along <= 0.0 && (state_.slip_moved || along < -kSlipReverse_radps);
    if (!stops) {
      return -state_.slip_direction * kinetic -
             params_.backdrive_viscous_Nms_per_rad * qd_radps;
    }
    // stuck where it stopped: the spring relaxed there (a spring left stretched by the
    // kinetic torque would throw the joint back by kinetic / k once the load is gone)
    state_.slipping = false;
    state_.stick_anchor_rad = q_rad;
  }
  // stuck: the breakaway is a matter of the spring's deflection (the pre-sliding
  // displacement), the damping only shapes the approach (a step load would otherwise
  // break away on the damping's transient)
  const double spring = params_.stick_stiffness_Nm_per_rad * (state_.stick_anchor_rad - q_rad);
  if (std::abs(spring) <= breakaway) {
    // (the damping bounded by the breakaway: it only settles the stuck spring)
    return spring - std::clamp(params_.stick_damping_Nms_per_rad * qd_radps, -breakaway,
                               breakaway);
  }
  const double f = spring;
  // breakaway: slips the way the load pushes it (the friction pushed back the other way)
  state_.slipping = true;
  state_.slip_moved = false;
  state_.slip_direction = f < 0.0 ? 1.0 : -1.0;
  return -state_.slip_direction * kinetic - params_.backdrive_viscous_Nms_per_rad * qd_radps;
}

PowerUnitMeasurement PowerUnit::Measure(double theta_rad, NoiseSource& noise) {
  PowerUnitMeasurement m;
  // potentiometer: gain and offset error, ADC noise, rounding, 12-bit range
  const double theta_seen = params_.pot_gain * theta_rad + params_.pot_offset_rad;
  const double counts = std::round(kPotZeroCount + theta_seen / kPotRadPerCount +
                                   noise.Gaussian(params_.pot_noise_counts));
  m.pot_counts = static_cast<uint16_t>(std::clamp(counts, 0.0, static_cast<double>(kPotMaxCount)));
  // current sensor: motor torque / kt, noise, quantum
  const double current = state_.motor_torque_Nm / params_.torque_constant_Nm_per_A +
                         noise.Gaussian(params_.current_noise_A);
  m.current_A = std::round(current / params_.current_resolution_A) * params_.current_resolution_A;
  m.torque_estimate_Nm = m.current_A * params_.torque_constant_Nm_per_A;
  // status
  m.enabled = state_.enabled;
  m.fault = state_.fault;
  m.alive = state_.alive;
  state_.alive = static_cast<uint8_t>(state_.alive + 1);
  return m;
}

}  // namespace halemu::emu
