// SPDX-License-Identifier: MIT
#include "halemu/fw/controller.hpp"

#include <cmath>

#include "halemu/fw/control_law.hpp"
#include "halemu/fw/cop_loss.hpp"
#include "halemu/fw/intention.hpp"
#include "halemu/fw/link_resume.hpp"
#include "halemu/fw/motion_torque.hpp"
#include "halemu/fw/rise_fault.hpp"
#include "halemu/fw/seated_hold.hpp"
#include "halemu/fw/sensor_stage.hpp"
#include "halemu/fw/step_context.hpp"
#include "halemu/fw/supervisor.hpp"
#include "halemu/fw/torque_loss.hpp"
#include "halemu/fw/transfer_reference.hpp"

namespace halemu::fw {

using namespace step;  // NOLINT: the stages of Step

ParamCheck Init(const Params& params, State* state) {
  *state = State{};
  state->params_check = ValidateParams(params);
  state->initialised = true;
  state->cop_ref_m = params.cop_ref_m;
  if (state->params_check.status != ParamStatus::kOk) {
    state->supervisor.fault_bits |= kFaultParams;
  } else if (params.start_standing) {
    // switched on standing: phase 2 as after a rise from his chair's seated knee angle
    state->phase = Phase::kStanding;
    for (int side = 0; side < kNumSides; ++side) {
      state->knee_at_rise_start_rad[side] = params.start_standing_seat_knee_rad;
      state->knee_ref_rad[side] = params.stand_knee_ref_rad;
    }
  }
  return state->params_check;
}

Outputs Step(const Params& p, const Inputs& in, State* s) {
  Outputs out;
  Telemetry& tm = out.telemetry;
  SupervisorState& sup = s->supervisor;

  // parameters: an invalid set never enables anything
  s->params_check = ValidateParams(p);
  if (!s->initialised || s->params_check.status != ParamStatus::kOk) {
    sup.fault_bits |= kFaultParams;
    tm.fault_bits = sup.fault_bits;
    tm.reaction = Reaction::kTorqueOff;
    tm.params_invalid_field = s->params_check.field_number;
    s->last_cmd_Nm = out.torque_cmd_Nm;
    s->last_enable = out.enable;
    return out;
  }

  // period length from the time stamps; an overrun or a clock going back is a fault
  Derived d;
  uint32_t dt_us = p.control_period_us;
  if (s->have_last_t) {
    if (in.t_us <= s->last_t_us || in.t_us - s->last_t_us > p.deadline_max_us) {
      d.active_bits |= kFaultDeadline;
    }
    if (in.t_us > s->last_t_us) {
      const uint64_t gap = in.t_us - s->last_t_us;
      const uint64_t cap = 10ULL * p.control_period_us;
      dt_us = static_cast<uint32_t>(gap < cap ? gap : cap);
    }
  }
  s->last_t_us = in.t_us;
  s->have_last_t = true;
  s->time_in_phase_us += dt_us;
  if (!s->hold && s->plan_time_us < 0xF0000000U) s->plan_time_us += dt_us;

  // sensing and per-device checks
  ProcessJoints(p, in, dt_us, s, &d);
  ProcessShoes(p, in, dt_us, s, &d);
  ProcessAccel(p, in, dt_us, s, &d);
  TrackUnitLinks(p, in, dt_us, s, &d);
  CheckActuators(p, in, dt_us, s, &d);
  CheckPartialTorque(p, in, dt_us, s, &d);
  CheckMotionTorque(p, in, dt_us, s, &d);
  CheckMotion(p, dt_us, s, &d);
  if (in.estop) d.active_bits |= kFaultEstop;
  NoteLinkFaults(in, d, s);

  // latch; a manual restart clears only faults whose condition is gone
  const bool restart_edge = in.restart_request && !sup.restart_prev;
  sup.restart_prev = in.restart_request;
  if (restart_edge && sup.fault_bits != 0) {
    if (d.active_bits == 0 && d.active_joint_mask == 0 && d.active_unit_mask == 0 &&
        d.active_shoe_mask == 0) {
      const bool was_held = s->hold;
      const bool was_lowered = sup.stop_down;
      ResetStopLowering(&sup);
      sup.fault_bits = 0;
      sup.joint_fault_mask = 0;
      sup.unit_fault_mask = 0;
      sup.shoe_fault_mask = 0;
      sup.restart_refused = false;
      s->hold = false;
      // after a stop mid-transfer the way on is down, slowly, from where he is; a stop that
      // has already lowered him onto the seat leaves him seated
      if (was_lowered) {
        EnterPhase(p, Phase::kSitting, d, s);
      } else if (was_held &&
                 (s->phase == Phase::kSitToStand || s->phase == Phase::kStandToSit)) {
        EnterPhase(p, Phase::kStandToSit, d, s);
      }
      // seated: the start must re-arm (conditions absent for rearm_us) after a restart
      if (s->phase == Phase::kSitting) {
        s->armed = false;
        s->rearm.held_us = 0;
      }
    } else {
      sup.restart_refused = true;
    }
  }
  sup.fault_bits |= d.active_bits;
  sup.joint_fault_mask |= d.active_joint_mask;
  sup.unit_fault_mask |= d.active_unit_mask;
  sup.shoe_fault_mask |= d.active_shoe_mask;

  // reaction for this phase
  DecideRiseFault(p, d, s);
  const ReactionPlan plan = PlanReaction(p, *s, d);
  const bool hold_begins = plan.hold && !s->hold;
  s->hold = plan.hold;
  sup.joint_off_mask = plan.joint_off_mask;
  if (plan.torque_off) sup.joint_off_mask = 0x3F;

  // the ankle law falls back to the angle when the COP is unusable; and while a stop lowers
  // him from just above the seat (within seat_height_margin_m of it) the shanks hold their
  // angle softly (ankle_hold gains): he sits back within a second, before his own pull on
  // the bars can pivot him over his feet against a stiff shank (phases campaign)
  const bool want_angle_mode = !d.cop_ok || (sup.fault_bits & kCopFaults) != 0 ||
                               (plan.lower && s->phase == Phase::kSitToStand &&
                                sup.stop_lowering && sup.stop_near_seat);
  if (want_angle_mode && !s->ankle_angle_mode) {
    s->ankle_hold_ref_rad[kLeft] = d.angle_rad[JointIndex(kLeft, kAnkle)];
    s->ankle_hold_ref_rad[kRight] = d.angle_rad[JointIndex(kRight, kAnkle)];
  }
  s->ankle_angle_mode = want_angle_mode;

  // phase machine
  uint8_t start_bits = 0;
  const PhaseConditions cond = EvaluateConditions(p, d, plan, dt_us, s, &start_bits);
  const Phase next = NextPhase(s->phase, cond);
  if (next != s->phase) EnterPhase(p, next, d, s);

  // references (frozen during a protective stop, or lowering him onto the seat)
  if (!s->hold) {
    UpdateReferences(p, d, dt_us, s);
  } else if (hold_begins) {
    for (int side = 0; side < kNumSides; ++side) s->knee_ref_speed_rad_s[side] = 0.0F;
  }
  if (s->hold && plan.lower) {
    if (s->phase == Phase::kSitToStand) {
      if (!sup.stop_lowering) BeginStopLoweringRise(p, d, s);
      UpdateStopLoweringRise(dt_us, s);
    } else {
      // (in the period the stop begins the plan's clock has already run its period)
      if (!hold_begins) AdvanceStopPlan(p, dt_us, s);
      UpdateReferences(p, d, dt_us, s);
    }
    sup.stop_lowering = true;
    UpdateStopSettle(p, d, dt_us, s);
  } else {
    ResetStopLowering(&sup);
  }
  // a rise returned to the seat (no fault): once down, seated again (phase 0, re-arming)
  if (sup.rise_return && (sup.stop_down || s->phase != Phase::kSitToStand)) {
    const bool down = sup.stop_down && s->phase == Phase::kSitToStand;
    sup.rise_return = false;
    if (down && sup.fault_bits == 0) {
      ResetStopLowering(&sup);
      s->hold = false;
      EnterPhase(p, Phase::kSitting, d, s);
    }
  }
  if (s->phase == Phase::kSeating && !s->hold) {
    const float u = Clamp(static_cast<float>(s->time_in_phase_us) /
                              static_cast<float>(p.seat_decay_us), 0.0F, 1.0F);
    s->decay = 0.5F * (1.0F + std::cos(kPi * u));
  }

  // the model CoM (13) in each leg's posture and its rate, for (7)
  UpdateModelCom(p, dt_us, s, &d);

  // control law, blended with the seated output in phases 0 and 4
  LoadShare(p, d, dt_us, s);
  ShareOffKnee(p, dt_us, s);
  std::array<float, kNumJoints> law{};
  std::array<float, kNumJoints> gravity{};
  std::array<float, kNumJoints> seated{};
  Derived cop_free{};
  ControlLaw(p, CopFreeLawInputs(p, d, s, &cop_free), static_cast<float>(dt_us) * kUsToS, s, &law,
             &gravity);
  FinishAnkles(p, d, *s, &law);
  SeatedTorque(p, d, &seated);
  // phase 0: the seated posture held once the self-test has passed (seated_hold.hpp); under
  // a fault, phase 0's protective stop, held with its angles frozen (seated_fault_hold)
  SeatedHoldMode hold_mode = SeatedHoldMode::kOff;
  if (p.seated_hold && s->phase == Phase::kSitting && sup.self_test_done) {
    if (sup.fault_bits == 0) {
      hold_mode = SeatedHoldMode::kFollow;
    } else if (plan.hold) {
      hold_mode = SeatedHoldMode::kFrozen;
    }
  }
  UpdateSeatedHold(p, d.angle_rad, dt_us, hold_mode, &s->seated_hold);
  // (its last torque is kept only for the rise's blend out of it)
  if (hold_mode != SeatedHoldMode::kFollow && s->phase == Phase::kSitting) {
    s->seated_hold.last_tau_Nm = {};
  }
  const std::array<float, kNumJoints> seated_hold =
      SeatedHoldTorque(p, &s->seated_hold, d.angle_rad, d.speed_rad_s);
  std::array<float, kNumJoints> tau{};
  std::array<bool, kNumJoints> enable{};
  for (int j = 0; j < kNumJoints; ++j) {
    const bool knee = j % kJointsPerLeg == kKnee;
    switch (s->phase) {
      case Phase::kSitting:
        tau[j] = seated[j] + seated_hold[j];
        enable[j] = (knee && p.sit_spring_compensation_fraction > 0.0F) || s->seated_hold.active;
        break;
      case Phase::kSeating:
        tau[j] = s->decay * law[j] + (1.0F - s->decay) * seated[j];
        enable[j] = true;
        break;
      case Phase::kSitToStand: {
        // bumpless start: a cosine blend from the seated output into the law
        const float u = p.rise_ramp_in_us == 0
                            ? 1.0F
                            : Clamp(static_cast<float>(s->time_in_phase_us) /
                                        static_cast<float>(p.rise_ramp_in_us),
                                    0.0F, 1.0F);
        const float w = 0.5F * (1.0F - std::cos(kPi * u));
        // (from the seated output with the hold's last torque: seated_hold.hpp)
        tau[j] = w * law[j] + (1.0F - w) * (seated[j] + s->seated_hold.last_tau_Nm[j]);
        enable[j] = true;
        break;
      }
      default:
        tau[j] = law[j];
        enable[j] = true;
        break;
    }
  }

  // a stop that lowered him onto the seat hands over to the seated output (as phase 4);
  // the hips go on holding his trunk at the lowering's end posture (stop_seated_hip_hold)
  if (sup.stop_settling) {
    const float w = StopSettleWeight(p, sup);
    for (int j = 0; j < kNumJoints; ++j) {
      if (p.stop_seated_hip_hold && j % kJointsPerLeg == kHip) continue;
      tau[j] = w * tau[j] + (1.0F - w) * seated[j];
    }
  }

  // units taken back after their watchdog or a lost link: from their torque into the law's
  BlendResumedUnits(p, *s, &tau);

  // limits: rating, rate, supervisor switch-off
  for (int j = 0; j < kNumJoints; ++j) {
    const bool off = (sup.joint_off_mask & Bit(j)) != 0 || !Finite(tau[j]);
    if (off || !enable[j]) {
      out.torque_cmd_Nm[j] = 0.0F;
      out.enable[j] = false;
      continue;
    }
    const float limited = Clamp(tau[j], -p.torque_limit_Nm[j], p.torque_limit_Nm[j]);
    const float previous = s->last_enable[j] ? s->last_cmd_Nm[j] : 0.0F;
    const float rate_step =
        p.torque_rate_limit_Nm_per_s[j] * static_cast<float>(dt_us) * kUsToS;
    out.torque_cmd_Nm[j] = Slew(previous, limited, rate_step);
    out.enable[j] = true;
  }
  // adrift units (their watchdog, or the lost link, has them): their own torque, enabled
  CommandAdriftUnits(p, *s, &out);
  s->last_cmd_Nm = out.torque_cmd_Nm;
  s->last_enable = out.enable;

  // telemetry
  tm.phase = s->phase;
  tm.reaction = plan.reaction;
  tm.fault_bits = sup.fault_bits;
  tm.joint_fault_mask = sup.joint_fault_mask;
  tm.joint_off_mask = sup.joint_off_mask;
  tm.shoe_fault_mask = sup.shoe_fault_mask;
  tm.start_conditions = start_bits;
  tm.restart_refused = sup.restart_refused;
  tm.time_in_phase_us = s->time_in_phase_us;
  tm.x_cop_m = d.cop.x_cop_m;
  tm.cop_pct = d.cop.cop_pct;
  tm.cop_valid = d.cop_ok;
  tm.foot_cop_m = d.cop.foot_cop_m;
  tm.frf_total_N = d.cop.total_N;
  tm.frf_per_kg_N_per_kg = d.cop.total_N / p.total_mass_kg;
  tm.load_share[kLeft] = s->load_share_left;
  tm.load_share[kRight] = 1.0F - s->load_share_left;
  tm.joint_angle_rad = d.angle_rad;
  tm.joint_speed_rad_s = d.speed_rad_s;
  tm.trunk_angle_rad = s->trunk.trunk_rad;
  tm.trunk_angle_accel_rad = s->accel_pitch_rad;
  tm.knee_ref_rad = s->knee_ref_rad;
  tm.hip_ref_rad = s->hip_ref_rad;
  tm.hip_ref_saturated = s->hip_ref_saturated;
  // telemetry only: the ankle's angle reference where ControlLaw runs a position loop on it
  for (int side = 0; side < kNumSides; ++side) {
    const bool angle_loop = s->phase != Phase::kSitting &&
                            (s->ankle_angle_mode || s->phase == Phase::kStandToSit);
    const float ref = s->ankle_angle_mode ? s->ankle_hold_ref_rad[side] : s->ankle_ref_rad[side];
    tm.ankle_ref_rad[side] = angle_loop ? ref : std::nanf("");
  }
  tm.cop_ref_m = s->cop_ref_m;
  tm.cop_trim_m = s->cop_trim_m;
  tm.gravity_torque_Nm = gravity;
  tm.law_torque_Nm = tau;
  tm.decay = s->decay;
  tm.params_invalid_field = 0;
  return out;
}

}  // namespace halemu::fw
