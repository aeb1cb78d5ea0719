// SPDX-License-Identifier: MIT
#include "halemu/fw/supervisor.hpp"

#include <cmath>

#include "halemu/fw/link_resume.hpp"
#include "halemu/fw/rise_fault.hpp"

namespace halemu::fw::step {

/// A runaway's unit pushes its joint with at least this fraction of its rating (a unit
/// that is off, or only holding, does not run away).
constexpr float kRunawayMinTorqueFraction = 0.1F;

void CheckActuators(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d) {
  for (int j = 0; j < kNumJoints; ++j) {
    const PowerUnitInput& u = in.power_unit[j];
    JointState& js = s->joint[j];
    const float rating = kPowerUnitRatingNm[j % kJointsPerLeg];
    const bool sample = u.fresh && !u.comm_error;
    // the unit's own report (its command timeout is the link's: link_resume.cpp, bit 24)
    if (sample && u.status.fault_code != 0 &&
        u.status.fault_code != kUnitFaultCodeCommandTimeout) {
      d->active_bits |= kFaultUnitReported;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    // per-sample verdicts stand until the next sample (a lost frame neither restarts nor
    // skips a debounce); a unit past its timeout is the timeout fault's
    if (u.age_us > p.unit_timeout_us) {
      js.unit_disabled.Forget();
      js.torque_mismatch.Forget();
      js.overcurrent.Forget();
    }
    // (not while its watchdog has it: a holding unit reports disabled until taken back)
    const bool lost_enable = s->last_enable[j] && !u.status.enabled && !UnitAdrift(*s, j);
    if (js.unit_disabled.Update(sample, lost_enable, dt_us, p.unit_disabled_debounce_us)) {
      d->active_bits |= kFaultUnitReported;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    // measured torque vs what was commanded last period (0 when disabled)
    const bool finite = Finite(u.current_A);
    if (sample && !finite) {
      d->active_bits |= kFaultUnitReported;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    const bool judged = sample && finite;
    const float measured = judged ? u.current_A * p.torque_per_current_Nm_per_A[j] : 0.0F;
    const float expected = s->last_enable[j] ? s->last_cmd_Nm[j] : 0.0F;
    // ... or the unit at its limit while not asked for it (a runaway in the direction of a
    // large command differs from it by less than the tracking threshold)
    const bool saturated = Abs(measured) >= p.torque_saturation_fraction * rating &&
                           Abs(expected) <= p.torque_saturation_command_fraction * rating;
    const bool mismatch =
        Abs(measured - expected) > p.torque_tracking_fraction * rating || saturated;
    if (js.torque_mismatch.Update(judged, mismatch, dt_us, p.torque_tracking_debounce_us)) {
      d->active_bits |= kFaultTorqueTracking;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    // runaway: faster than any transfer needs; with runaway_needs_unit_torque, only with the
    // unit's own torque behind the motion (at least 10 % of its rating) and not its
    // command's: the command pushes the other way or is 0, or the current disagrees with
    // it. A joint moved fast against its unit's torque is moved from outside (a spasm, W2),
    // and one moved by the torque the unit was told to make is the control law's (a PD's
    // rebound after a spasm's push): switching that unit off dropped a standing man onto
    // the chair at 2.2 m/s (W2 +30 N m, phases campaign). A unit that really ignores its
    // command is also bit 6 within 20 ms.
    const float speed = d->speed_rad_s[j];
    const bool unit_drives =
        judged && measured * speed > 0.0F && Abs(measured) > kRunawayMinTorqueFraction * rating;
    const bool not_commanded = mismatch || expected * speed <= 0.0F;
    // Seated (phase 0, seated_runaway_needs_unit_torque) always so: the firmware drives
    // no joint fast there (the hip not at all, the knees and ankles only with the seated
    // hold's bounded torque), and what swings a seated joint fast without its unit's torque
    // is the wearer himself: his trunk through the free hip as he leans to convey a stand-up
    // (0.4-1.4 rad of hip within 1-2 s, 3-5 rad/s peaks), a spasm, a helper. Latching bit 5
    // for it inhibited every rise of 22 of 50 population wearers. A runaway unit shows its
    // torque in its current (A1: the rating) and is still bit 5 in the same time, and bit 6.
    const bool needs_torque =
        p.runaway_needs_unit_torque ||
        (p.seated_runaway_needs_unit_torque && s->phase == Phase::kSitting);
    const bool fast = d->own_angle[j] && Abs(speed) > p.joint_speed_limit_rad_s &&
                      (!needs_torque || (unit_drives && not_commanded));
    if (js.over_speed.Update(fast, dt_us, p.speed_debounce_us)) {
      d->active_bits |= kFaultJointSpeed;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
    const bool over = Abs(measured) > p.overcurrent_fraction * rating;
    if (js.overcurrent.Update(judged, over, dt_us, p.overcurrent_debounce_us)) {
      d->active_bits |= kFaultOvercurrent;
      d->active_joint_mask |= Bit(j);
      d->active_unit_mask |= Bit(j);
    }
  }
}

void CheckMotion(const Params& p, uint32_t dt_us, State* s, Derived* d) {
  SupervisorState& sup = s->supervisor;
  const bool transfer = s->phase == Phase::kSitToStand || s->phase == Phase::kStandToSit;
  const bool on_feet = transfer || s->phase == Phase::kStanding;
  // left vs right hip and knee while the legs carry him
  for (int type = 0; type < 2; ++type) {
    const int l = JointIndex(kLeft, type);
    const int r = JointIndex(kRight, type);
    const bool both = d->own_angle[l] && d->own_angle[r];
    const bool apart = on_feet && both && Abs(d->angle_rad[l] - d->angle_rad[r]) > p.asymmetry_max_rad;
    if (sup.asymmetry[type].Update(apart, dt_us, p.asymmetry_debounce_us)) {
      d->active_bits |= kFaultAsymmetry;
    }
  }
  // left vs right pot chain: both feet flat (each loaded) under one pelvis, ankle - knee +
  // hip is the trunk angle on either side. A pot the control loop follows hides its error
  // from the same joint of the other leg (the loop moves the real joint instead), not from
  // the chain: the real body still closes it, so the difference is the pot's error itself
  bool own_all = true;
  for (int j = 0; j < kNumJoints; ++j) own_all = own_all && d->own_angle[j];
  const float min_foot_N = p.chain_min_foot_load_N_per_kg * p.total_mass_kg;
  const bool flat = ShoesHealthy(*d, *s) && d->cop.foot_load_N[kLeft] >= min_foot_N &&
                    d->cop.foot_load_N[kRight] >= min_foot_N;
  std::array<float, kNumSides> chain_rad{};
  for (int side = 0; side < kNumSides; ++side) chain_rad[side] = PotChainRad(d->angle_rad, side);
  const bool broken = on_feet && own_all && flat &&
                      Abs(chain_rad[kLeft] - chain_rad[kRight]) > p.chain_consistency_max_rad;
  if (sup.chain_consistency.Update(broken, dt_us, p.chain_consistency_debounce_us)) {
    d->active_bits |= kFaultChainConsistency;
  }
  // the joints follow their references during the transfers (locked joint, weak unit)
  for (int side = 0; side < kNumSides; ++side) {
    const int h = JointIndex(side, kHip);
    const int k = JointIndex(side, kKnee);
    const bool hip_off = transfer && !s->hold &&
                         Abs(s->hip_ref_rad[side] - d->angle_rad[h]) > p.tracking_error_max_rad;
    const bool knee_off = transfer && !s->hold &&
                          Abs(s->knee_ref_rad[side] - d->angle_rad[k]) > p.tracking_error_max_rad;
    if (s->joint[h].tracking.Update(hip_off, dt_us, p.tracking_error_debounce_us) ||
        s->joint[k].tracking.Update(knee_off, dt_us, p.tracking_error_debounce_us)) {
      d->active_bits |= kFaultTrackingError;
    }
  }
  // a transfer far longer than planned (not while a protective stop has stopped it)
  if (transfer && !s->hold) {
    // (the rise's plan time withheld while he lagged, rise_lag_margin_m, is planned time)
    const float held_us =
        s->phase == Phase::kSitToStand ? static_cast<float>(s->rise_lag_held_us) : 0.0F;
    const float planned_us = s->knee_plan[kLeft].duration_s * 1.0e6F + held_us;
    if (static_cast<float>(s->time_in_phase_us) >
        planned_us + static_cast<float>(p.transfer_timeout_margin_us)) {
      d->active_bits |= kFaultTransferTimeout;
    }
  }
  // descending past the seat: the chair is not where it was
  if (s->phase == Phase::kStandToSit || s->phase == Phase::kSeating) {
    for (int side = 0; side < kNumSides; ++side) {
      const float target = s->knee_plan[side].end_rad;
      if (d->angle_rad[JointIndex(side, kKnee)] > target + p.descent_overrun_rad) {
        d->active_bits |= kFaultDescentOverrun;
      }
    }
  }
  // no seat where it should be (W5): the seat search has gone its whole way and waited, or the
  // hip is seat_search_depth_m below the seat's height, and the feet still carry him
  if (s->phase == Phase::kStandToSit && s->seat_search && !s->hold) {
    bool at_end = true;
    for (int side = 0; side < kNumSides; ++side) {
      at_end = at_end && s->knee_ref_rad[side] >= s->knee_plan[side].end_rad +
                                                      p.seat_search_knee_extra_rad - 1.0e-3F;
    }
    if (ShoesHealthy(*d, *s) && d->cop.total_N > s->seat_frf_max_N) {
      s->seat_frf_max_N = d->cop.total_N;
    }
    const bool carried = SeatCarries(p, *d, *s, s->seat_frf_max_N);
    const bool too_low = s->rise_seen && HipHeight(p, d->angle_rad) <
                                             s->hip_height_at_rise_start_m - p.seat_search_depth_m;
    if (s->seat_search_end.Update(at_end && !carried, dt_us, p.seat_search_wait_us) ||
        (too_low && !carried)) {
      d->active_bits |= kFaultDescentOverrun;
    }
  }
  // start-up self-test: seated (or standing, when switched on standing), every pot inside
  // that posture's window
  sup.since_init_us += dt_us;
  if (!sup.self_test_done && sup.since_init_us >= p.self_test_us) {
    sup.self_test_done = true;
    const auto& lo = p.start_standing ? p.standing_min_rad : p.seated_min_rad;
    const auto& hi = p.start_standing ? p.standing_max_rad : p.seated_max_rad;
    bool in_window = true;
    for (int j = 0; j < kNumJoints; ++j) {
      const int type = j % kJointsPerLeg;
      in_window = in_window && d->own_angle[j] && d->angle_rad[j] >= lo[type] &&
                  d->angle_rad[j] <= hi[type];
    }
    if (!in_window) d->active_bits |= kFaultSelfTest;
  }
}

ReactionPlan PlanReaction(const Params& p, const State& s, const Derived& d) {
  ReactionPlan r = FaultReaction(p, s, d);
  // a rise that did not bring him over his feet is taken back, with or without a fault that
  // does not already stop it
  if (s.supervisor.rise_return && s.phase == Phase::kSitToStand && !r.hold && !r.torque_off) {
    r.hold = true;
    r.lower = true;
    r.inhibit_start = true;
    r.reaction = Reaction::kReturnToSeat;
  }
  // (the return along the rise's own plan backwards, rise_return_plan_speed_fraction: no
  // stop, the references run it; stated on the bus the same)
  if (s.rise_reversing && s.phase == Phase::kSitToStand && !r.hold && !r.torque_off) {
    r.inhibit_start = true;
    r.reaction = Reaction::kReturnToSeat;
  }
  return r;
}

ReactionPlan FaultReaction(const Params& p, const State& s, const Derived& d) {
  ReactionPlan r;
  const SupervisorState& sup = s.supervisor;
  const uint32_t bits = sup.fault_bits;
  if (bits == 0) return r;
  r.inhibit_start = true;
  r.reaction = Reaction::kInhibitStart;
  // a joint whose unit misbehaves is switched off; a lost pot with no substitute too
  uint8_t off = sup.unit_fault_mask;
  // (an adrift unit is not: its own hold has the joint, and enable = false would end it)
  for (int j = 0; j < kNumJoints; ++j) {
    if (!d.angle_ok[j] && !UnitAdrift(s, j)) off |= Bit(j);
  }
  r.joint_off_mask = off;
  switch (s.phase) {
    case Phase::kSitting:
      // seated: held where he sits, nothing may start (docs/safety.md, "Phase 0's safe
      // state"). "Seated, passive is safe" is false with the suit's knee spring: with the knee
      // units off it straightens his knees (41 N m each at 90 deg) and he slides off the
      // seat. So the seated output goes on (the knees cancelling the spring) with the seated
      // hold's angles frozen (controller.cpp), the hips free; a unit at fault or a joint
      // with no angle is off (joint_off_mask). A failed self-test is a configuration not to
      // be trusted (a wrong pot, an odd posture): it enables nothing
      if (p.seated_fault_hold && (bits & kFaultSelfTest) == 0) {
        r.hold = true;
        r.reaction = Reaction::kHold;
      } else {
        r.torque_off = true;
        r.reaction = Reaction::kTorqueOff;
      }
      break;
    case Phase::kSitToStand:
    case Phase::kStanding:
    case Phase::kStandToSit:
      // on his feet: never drop him; hold unless the fault only concerns starting
      if ((bits & ~kStartOnlyFaults) != 0) {
        r.hold = true;
        r.reaction = Reaction::kHold;
        // half-way up or down a frozen posture is not one he can keep (his arms let go, a
        // unit is off): the stop lowers him onto the seat along the transfer's own plan,
        // unless the seat is not where it was (then it only holds)
        // (sitting down with only a weak unit, every unit still works: the descent goes on
        // to the seat, slowly, rather than holding him half-way: partial_torque_lowers_descent)
        const bool only_weak = (bits & ~(kFaultPartialTorque | kStartOnlyFaults)) == 0;
        const bool lower_descent =
            p.stop_lowers_descent || (only_weak && p.partial_torque_lowers_descent);
        r.lower = (s.phase == Phase::kSitToStand ? p.stop_lowers_rise
                                                 : s.phase == Phase::kStandToSit &&
                                                       lower_descent) &&
                  (bits & kFaultDescentOverrun) == 0;
        if (r.lower) r.reaction = Reaction::kLower;
        // (late in the rise, over his feet: finished rather than lowered, rise_fault.cpp)
        ApplyRiseFinish(s, &r);
      }
      break;
    case Phase::kSeating:
      // the decay is itself the safe stop; only a missing chair stops it
      if ((bits & kSeatingHoldFaults) != 0) {
        r.hold = true;
        r.reaction = Reaction::kHold;
      }
      break;
  }
  return r;
}

// --- protective stop in phases 1 and 3: lowering him onto the seat ----------------------

/// Under a stop that lowers him in the descent, moves the descent plan's clock on (the
/// descent continued): at most at the plan's own speed, and slower where the plan's hip
/// height (l1 + l2 cos knee, shank upright, the profile the plan is made in) would sink
/// faster than stop_lowering_speed_mps.
void AdvanceStopPlan(const Params& p, uint32_t dt_us, State* s) {
  const float t_s = static_cast<float>(s->plan_time_us) * kUsToS;
  float height_speed_mps = 0.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const KneeSample k = SampleKneeTrajectory(s->knee_plan[side], t_s);
    const float v = p.thigh_length_m * Abs(std::sin(k.angle_rad) * k.speed_rad_s);
    if (v > height_speed_mps) height_speed_mps = v;
  }
  const float rate =
      height_speed_mps > p.stop_lowering_speed_mps ? p.stop_lowering_speed_mps / height_speed_mps
                                                   : 1.0F;
  const auto step = static_cast<uint32_t>(std::lround(rate * static_cast<float>(dt_us)));
  if (s->plan_time_us < 0xF0000000U) s->plan_time_us += step;
}

/// A stop that lowers him during the rise begins: the knees are planned from where they are
/// back to the angle the rise began from (PlanKneeTrajectory, the rise's own min-jerk in
/// hip height, l1 + l2 cos knee), over the time that keeps the hip height's peak speed
/// (1.875 x its change / duration for that profile) at stop_lowering_speed_mps, at least
/// 1 s; the hips go back to the angle the rise began from along the same profile, the
/// shanks hold the angle they had at the stop (the ankle on the descent's position loop):
/// the thighs and the trunk return to the seated posture he rose from, starting from the
/// measured one (no pull towards a plan he is ahead of).
void BeginStopLoweringRise(const Params& p, const Derived& d, State* s) {
  SupervisorState& sup = s->supervisor;
  float dh_m = 0.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const float from = d.angle_rad[JointIndex(side, kKnee)];
    const float to = s->knee_at_rise_start_rad[side];
    const float dh = p.thigh_length_m * Abs(std::cos(to) - std::cos(from));
    if (dh > dh_m) dh_m = dh;
  }
  float period_s = 1.875F * dh_m / p.stop_lowering_speed_mps;
  if (period_s < 1.0F) period_s = 1.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const float from = d.angle_rad[JointIndex(side, kKnee)];
    sup.stop_knee_plan[side] = PlanKneeTrajectory(from, s->knee_at_rise_start_rad[side],
                                                  period_s, p.knee_ref_speed_max_rad_s);
    sup.stop_hip_from_rad[side] = d.angle_rad[JointIndex(side, kHip)];
    sup.stop_ankle_from_rad[side] = d.angle_rad[JointIndex(side, kAnkle)];
    s->ankle_ref_rad[side] = sup.stop_ankle_from_rad[side];
    s->knee_ref_rad[side] = from;
    s->hip_ref_rad[side] = sup.stop_hip_from_rad[side];
  }
  sup.stop_time_us = 0;
  sup.stop_near_seat =
      HipHeight(p, d.angle_rad) < s->hip_height_at_rise_start_m + p.seat_height_margin_m;
}

/// The references of a stop lowering him during the rise, one period on.
void UpdateStopLoweringRise(uint32_t dt_us, State* s) {
  SupervisorState& sup = s->supervisor;
  if (sup.stop_time_us < 0xF0000000U) sup.stop_time_us += dt_us;
  const float t_s = static_cast<float>(sup.stop_time_us) * kUsToS;
  for (int side = 0; side < kNumSides; ++side) {
    const KneeTrajectory& plan = sup.stop_knee_plan[side];
    const KneeSample k = SampleKneeTrajectory(plan, t_s);
    s->knee_ref_rad[side] = k.angle_rad;
    s->knee_ref_speed_rad_s[side] = k.speed_rad_s;
    const float u = Clamp(t_s / plan.duration_s, 0.0F, 1.0F);
    s->hip_ref_rad[side] =
        sup.stop_hip_from_rad[side] +
        (s->hip_at_rise_start_rad[side] - sup.stop_hip_from_rad[side]) * CogHeightProfile(u);
    s->ankle_ref_rad[side] = sup.stop_ankle_from_rad[side];
    s->hip_ref_saturated[side] = false;
  }
}

/// Lowering under a stop: once the plan has brought the references down to the seat (the
/// rise taken back to its start posture, the descent to its end), the seat reached as the descent
/// judges it, (6) the mean knee within seat_knee_margin_rad of the seated angle (rising:
/// the one he rose from) or (6') the hip back within seat_height_margin_m of its height at
/// the rise start, for seat_debounce_us; then the torques decay to the
/// seated output over seat_decay_us (the landing of phase 4) and stay there: the knee
/// units cancel the spring, his legs are free. No phase transition is taken.
void UpdateStopSettle(const Params& p, const Derived& d, uint32_t dt_us, State* s) {
  SupervisorState& sup = s->supervisor;
  if (ShoesHealthy(d, *s) && d.cop.total_N > sup.stop_frf_max_N) sup.stop_frf_max_N = d.cop.total_N;
  const bool plan_done = s->phase == Phase::kSitToStand
                             ? static_cast<float>(sup.stop_time_us) * kUsToS >=
                                   sup.stop_knee_plan[kLeft].duration_s
                             : static_cast<float>(s->plan_time_us) * kUsToS >=
                                   s->knee_plan[kLeft].duration_s;
  const float seat_knee =
      s->phase == Phase::kSitToStand
          ? 0.5F * (s->knee_at_rise_start_rad[kLeft] + s->knee_at_rise_start_rad[kRight])
          : 0.5F * (s->knee_plan[kLeft].end_rad + s->knee_plan[kRight].end_rad);
  const float knee = 0.5F * (d.angle_rad[JointIndex(kLeft, kKnee)] +
                             d.angle_rad[JointIndex(kRight, kKnee)]);
  const bool low =
      HipHeight(p, d.angle_rad) < s->hip_height_at_rise_start_m + p.seat_height_margin_m;
  // (and, as phase 4, only once the seat carries him: the feet unloaded)
  if (!sup.stop_settling &&
      sup.stop_seat.Update(
          plan_done && (knee > seat_knee - p.seat_knee_margin_rad || low) &&
              (!p.seat_evidence_required || SeatCarries(p, d, *s, sup.stop_frf_max_N)),
          dt_us, p.seat_debounce_us)) {
    sup.stop_settling = true;
    sup.stop_settle_us = 0;
  }
  if (sup.stop_settling && !sup.stop_down) {
    sup.stop_settle_us += dt_us;
    if (sup.stop_settle_us >= p.seat_decay_us) sup.stop_down = true;
  }
}

/// The weight of the control law against the seated output while a stop settles him on the
/// seat: 1 before, a raised cosine to 0 over seat_decay_us (as phase 4), 0 once down.
float StopSettleWeight(const Params& p, const SupervisorState& sup) {
  if (!sup.stop_settling) return 1.0F;
  const float u = Clamp(static_cast<float>(sup.stop_settle_us) /
                            static_cast<float>(p.seat_decay_us), 0.0F, 1.0F);
  return 0.5F * (1.0F + std::cos(kPi * u));
}

/// Forgets a stop's lowering (a hold that ended by a manual restart).
void ResetStopLowering(SupervisorState* sup) {
  sup->stop_lowering = false;
  sup->stop_time_us = 0;
  sup->stop_seat.held_us = 0;
  sup->stop_frf_max_N = 0.0F;
  sup->stop_settling = false;
  sup->stop_settle_us = 0;
  sup->stop_down = false;
}

}  // namespace halemu::fw::step
