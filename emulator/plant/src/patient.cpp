// SPDX-License-Identifier: MIT
#include "halemu/emu/patient.hpp"

#include <algorithm>
#include <cmath>

namespace halemu::emu {

double Patient::Ramp::Value(double t_s) const {
  if (duration_s <= 0.0 || t_s >= t0_s + duration_s) return t_s >= t0_s ? to : from;
  if (t_s <= t0_s) return from;
  // smooth (cosine) profile
  const double s = 0.5 - 0.5 * std::cos(M_PI * (t_s - t0_s) / duration_s);
  return from + (to - from) * s;
}

Patient::Patient(const PatientParams& params, double supported_weight_N,
                 double trunk_gravity_moment_Nm)
    : params_(params),
      supported_weight_N_(supported_weight_N),
      trunk_gravity_moment_Nm_(trunk_gravity_moment_Nm) {
  // history long enough for the trunk loop's delay at >= 0.1 ms periods is sized lazily in
  // Reset from the delay (assumes control periods >= 0.1 ms)
  Reset(0.0);
}

void Patient::Reset(double initial_trunk_rad) {
  next_step_ = 0;
  pending_ = false;
  pending_start_s_ = 0.0;
  last_start_s_ = 0.0;
  start_times_.assign(params_.script.size(), std::numeric_limits<double>::quiet_NaN());
  trunk_tracking_ = true;
  trunk_ = Ramp{initial_trunk_rad, initial_trunk_rad, 0.0, 0.0};
  vertical_ = Ramp{};
  horizontal_ = Ramp{};
  output_ = ArmWrench{};
  active_moment_Nm_ = 0.0;
  trunk_moment_Nm_ = 0.0;
  scripted_x_N_ = 0.0;
  scripted_z_N_ = 0.0;
  const std::size_t capacity =
      static_cast<std::size_t>(std::ceil(params_.feedback_delay_s / 1e-4)) + 2;
  history_.assign(std::min<std::size_t>(capacity, 20002), PatientPerception{});
  history_head_ = 0;
  history_count_ = 0;
}

double Patient::StepStartTime(int i) const {
  if (i < 0 || i >= static_cast<int>(start_times_.size())) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return start_times_[i];
}

const PatientPerception& Patient::Delayed(double t_s) const {
  // newest sample not younger than t_s - delay (the oldest kept if none is old enough)
  const double t_seen = t_s - params_.feedback_delay_s;
  const std::size_t n = history_.size();
  for (std::size_t k = 0; k < history_count_; ++k) {
    const std::size_t idx = (history_head_ + history_count_ - 1 - k) % n;
    if (history_[idx].t_s <= t_seen + 1e-9) return history_[idx];
  }
  return history_[history_head_];
}

void Patient::StartStep(const BehaviourStep& step, double t_s, const PatientPerception& delayed) {
  const double from_trunk = trunk_tracking_ ? trunk_.Value(t_s) : delayed.trunk_angle_rad;
  const double release_s = std::max(step.duration_s, 0.0);
  switch (step.action) {
    case PatientAction::kLeanForward:
      trunk_tracking_ = true;
      trunk_ = Ramp{from_trunk, step.angle_rad, t_s, step.duration_s};
      break;
    case PatientAction::kReachForward:
      trunk_tracking_ = true;
      trunk_ = Ramp{from_trunk, step.angle_rad, t_s, step.duration_s};
      vertical_ = Ramp{vertical_.Value(t_s), 0.0, t_s, release_s};
      horizontal_ = Ramp{horizontal_.Value(t_s), 0.0, t_s, release_s};
      break;
    case PatientAction::kHold:
      trunk_tracking_ = true;
      trunk_ = Ramp{delayed.trunk_angle_rad, delayed.trunk_angle_rad, t_s, 0.0};
      break;
    case PatientAction::kFollow:
      trunk_tracking_ = false;
      break;
    case PatientAction::kUnload:
      vertical_ =
          Ramp{vertical_.Value(t_s), step.fraction * supported_weight_N_, t_s, step.duration_s};
      break;
    case PatientAction::kPullForward:
      horizontal_ = Ramp{horizontal_.Value(t_s), step.force_N, t_s, step.duration_s};
      break;
    case PatientAction::kPushCopBack:
      horizontal_ = Ramp{horizontal_.Value(t_s), -step.force_N, t_s, step.duration_s};
      break;
    case PatientAction::kHoldBars:
      gripping_ = true;
      grip_x_m_ = delayed.shoulder_x_m;
      break;
    case PatientAction::kReleaseBars:
      gripping_ = false;
      break;
    case PatientAction::kRelax:
      trunk_tracking_ = false;
      gripping_ = false;
      vertical_ = Ramp{vertical_.Value(t_s), 0.0, t_s, release_s};
      horizontal_ = Ramp{horizontal_.Value(t_s), 0.0, t_s, release_s};
      break;
  }
}

const ArmWrench& Patient::Step(const PatientPerception& now, double dt_s) {
  const double t = now.t_s;
  // remember what he perceived
  const std::size_t n = history_.size();
  history_[(history_head_ + history_count_) % n] = now;
  if (history_count_ < n) {
    ++history_count_;
  } else {
    history_head_ = (history_head_ + 1) % n;
  }
  const PatientPerception& delayed = Delayed(t);

  // script: start every step whose trigger is met (events after his reaction time)
  const int num_steps = static_cast<int>(params_.script.size());
  while (next_step_ < num_steps) {
    const BehaviourStep& step = params_.script[next_step_];
    bool start = false;
    if (pending_) {
      start = t + 1e-9 >= pending_start_s_;
    } else {
      bool event = false;
      switch (step.trigger) {
        case PatientTrigger::kAtTime:
          start = t + 1e-9 >= step.time_s;
          break;
        case PatientTrigger::kAfterPrevious:
          start = t + 1e-9 >= last_start_s_ + step.time_s;
          break;
        case PatientTrigger::kOnPhase:
          event = now.monitor.valid && now.monitor.phase == step.phase;
          break;
        case PatientTrigger::kTrunkAbove:
          event = now.trunk_angle_rad > step.trigger_angle_rad;
          break;
        case PatientTrigger::kTrunkBelow:
          event = now.trunk_angle_rad < step.trigger_angle_rad;
          break;
      }
      if (event) {
        pending_ = true;
        pending_start_s_ = t + params_.reaction_time_s;
        start = params_.reaction_time_s <= 0.0;
      }
    }
    if (!start) break;
    StartStep(step, t, delayed);
    start_times_[next_step_] = t;
    last_start_s_ = t;
    pending_ = false;
    ++next_step_;
  }

  // desired wrench: ramps for the forces, PD (+ gravity feedforward) on the delayed trunk
  ArmWrench desired;
  desired.force_z_N = std::clamp(vertical_.Value(t), 0.0, 2.0 * params_.max_vertical_per_arm_N);
  desired.force_x_N = std::clamp(horizontal_.Value(t), -2.0 * params_.max_horizontal_per_arm_N,
                                 2.0 * params_.max_horizontal_per_arm_N);
  // (the damping is intrinsic, muscle co-contraction: on the present rate, no delay or lag)
  double damping_Nm = 0.0;
  if (trunk_tracking_) {
    const double ref = trunk_.Value(t);
    desired.moment_y_Nm = params_.trunk_kp_Nm_per_rad * (ref - delayed.trunk_angle_rad) -
                          params_.trunk_gravity_comp * trunk_gravity_moment_Nm_ * std::sin(ref);
    damping_Nm = -params_.trunk_kd_Nms_per_rad * now.trunk_rate_radps;
  } else {
    damping_Nm = -params_.follow_kd_Nms_per_rad * now.trunk_rate_radps;
  }
  // muscle lag on the active parts
  const double alpha = params_.muscle_time_constant_s > 0.0
                           ? 1.0 - std::exp(-dt_s / params_.muscle_time_constant_s)
                           : 1.0;
  scripted_x_N_ += alpha * (desired.force_x_N - scripted_x_N_);
  scripted_z_N_ += alpha * (desired.force_z_N - scripted_z_N_);
  active_moment_Nm_ += alpha * (desired.moment_y_Nm - active_moment_Nm_);
  const double trunk_moment_Nm =
      std::clamp(active_moment_Nm_ + damping_Nm, -params_.max_moment_Nm, params_.max_moment_Nm);
  // the trunk moment as a force at the shoulder perpendicular to the hip-shoulder line
  // (hands on parallel bars exert no sagittal couple): F = M (r_z, -r_x) / |r|^2
  const double c = std::cos(now.trunk_angle_rad), sn = std::sin(now.trunk_angle_rad);
  const Eigen::Vector3d& s_R = params_.shoulder_in_root_m;
  const double r_x = c * s_R.x() + sn * s_R.z();
  const double r_z = -sn * s_R.x() + c * s_R.z();
  const double r2 = std::max(r_x * r_x + r_z * r_z, 1e-4);
  // bounded by what two arms can do (pulling down on the bars: grip, like a horizontal pull)
  const double max_z = 2.0 * params_.max_vertical_per_arm_N;
  const double max_x = 2.0 * params_.max_horizontal_per_arm_N;
  // braced arms: a spring-damper between his shoulders and where he gripped the bars; the
  // grip point follows his shoulders slowly
  if (gripping_) {
    if (params_.grip_brace_back_only && now.shoulder_x_m > grip_x_m_) {
      grip_x_m_ = now.shoulder_x_m;  // he goes with the suit when it brings him forward
    } else if (params_.grip_follow_time_constant_s > 0.0) {
      grip_x_m_ += (1.0 - std::exp(-dt_s / params_.grip_follow_time_constant_s)) *
                   (now.shoulder_x_m - grip_x_m_);
    }
  }
  double grip_N = gripping_ ? params_.grip_stiffness_N_per_m * (grip_x_m_ - now.shoulder_x_m) -
                                  params_.grip_damping_Ns_per_m * now.shoulder_vx_mps
                            : 0.0;
  // bracing against falling back only: his arms push him forward, never hold him back
  if (params_.grip_brace_back_only && grip_N < 0.0) grip_N = 0.0;
  output_.force_x_N =
      std::clamp(scripted_x_N_ + grip_N + trunk_moment_Nm * r_z / r2, -max_x, max_x);
  output_.force_z_N = std::clamp(scripted_z_N_ - trunk_moment_Nm * r_x / r2, -max_x, max_z);
  output_.moment_y_Nm = 0.0;
  trunk_moment_Nm_ = trunk_moment_Nm;
  return output_;
}

}  // namespace halemu::emu
