// SPDX-License-Identifier: MIT
#include "halemu/fw/intention.hpp"

#include "halemu/fw/rise_fault.hpp"
#include "halemu/fw/transfer_reference.hpp"

#include <cmath>

namespace halemu::fw::step {

void EnterPhase(const Params& p, Phase next, const Derived& d, State* s) {
  s->phase = next;
  s->time_in_phase_us = 0;
  s->standing.held_us = 0;
  s->sit.held_us = 0;
  s->seat.held_us = 0;
  s->seat_near.held_us = 0;
  s->seat_search = false;
  s->seat_search_end.held_us = 0;
  s->start.held_us = 0;
  switch (next) {
    case Phase::kSitting:
      s->armed = false;
      s->rearm.held_us = 0;
      s->decay = 1.0F;
      break;
    case Phase::kSitToStand:
      // plan the rise from where the knees are; references start at the measured posture
      s->plan_time_us = 0;
      s->rise_lag_held_us = 0;
      s->rise_not_arrived.held_us = 0;
      s->rise_seat_off = false;
      s->rise_reversing = false;
      s->rise_com_start_m = MeanModelCom(p, d);
      for (int side = 0; side < kNumSides; ++side) {
        const float knee = d.angle_rad[JointIndex(side, kKnee)];
        // the seat the descents return to: the posture of the first rise after start-up
        // (he sat where he chose); later rises start where the suit's own descent put him,
        // and aiming at that would add each landing's error to the next (the soak's drift)
        if (!s->rise_seen) {
          s->knee_at_rise_start_rad[side] = knee;
          s->ankle_at_rise_start_rad[side] = d.angle_rad[JointIndex(side, kAnkle)];
        }
        s->hip_at_rise_start_rad[side] = d.angle_rad[JointIndex(side, kHip)];
        s->knee_plan[side] =
            PlanKneeTrajectory(knee, p.stand_knee_ref_rad, p.rise_period_s,
                               p.knee_ref_speed_max_rad_s);
        s->knee_ref_rad[side] = knee;
        s->hip_ref_rad[side] = d.angle_rad[JointIndex(side, kHip)];
      }
      // bumpless COP reference: from the model CoM of the posture he chose (kept 3 cm
      // inside the heels, at most the reference) to the standing reference along the
      // rise's progress, so (7) starts at no error and (14) at his posture
      s->cop_ref_start_m = BumplessCopStart(p, d);
      s->cop_ref_m = s->cop_ref_start_m;
      if (!s->rise_seen) s->hip_height_at_rise_start_m = HipHeight(p, d.angle_rad);
      s->rise_seen = true;
      break;
    case Phase::kStanding:
      break;
    case Phase::kStandToSit:
      s->plan_time_us = 0;
      PlanDescent(p, d, s);
      // bumpless again: he has just pushed his COP back to ask; (14) starts from the
      // posture he stands in and returns to the reference along the descent's progress
      // (a step to the reference leans his trunk forward at full hip speed, and the
      // reaction on his legs tips the shanks back against the chair)
      s->cop_ref_start_m = BumplessCopStart(p, d);
      s->cop_ref_m = s->cop_ref_start_m;
      break;
    case Phase::kSeating:
      s->decay = 1.0F;
      if (s->rise_reversing) {
        // a failed rise back on the seat: the knees stay where the return put them (the
        // phase samples its plan on, and this plan is the rise's)
        for (int side = 0; side < kNumSides; ++side) {
          const float knee = s->knee_ref_rad[side];
          s->knee_plan[side] = PlanKneeTrajectory(knee, knee, 1.0F, p.knee_ref_speed_max_rad_s);
        }
        s->plan_time_us = 0;
        s->rise_reversing = false;
      }
      break;
  }
}

PhaseConditions EvaluateConditions(const Params& p, const Derived& d, const ReactionPlan& r,
                                   uint32_t dt_us, State* s, uint8_t* start_bits) {
  PhaseConditions c;
  c.hold = r.hold;
  // (1)-(3) with the accelerometer lean as a cross-check of (1)
  const float hip_l = d.angle_rad[JointIndex(kLeft, kHip)];
  const float hip_r = d.angle_rad[JointIndex(kRight, kHip)];
  const bool c1 = hip_l > p.start_hip_rad && hip_r > p.start_hip_rad;
  const bool c2 = d.cop_ok && d.cop.x_cop_m > p.start_cop_m;
  const float f_per_kg = d.cop.total_N / p.total_mass_kg;
  const bool c3 = d.cop_ok && f_per_kg > p.start_frf_N_per_kg;
  const bool c1b = s->trunk.primed && s->trunk.trunk_rad > p.start_trunk_rad;
  const bool all = c1 && c2 && c3 && c1b;
  // arming: in phase 0 the start conditions must first be absent for a while
  if (s->phase == Phase::kSitting && !s->armed && s->rearm.Update(!all, dt_us, p.rearm_us)) {
    s->armed = true;
  }
  *start_bits = static_cast<uint8_t>((c1 ? 1U : 0U) | (c2 ? 2U : 0U) | (c3 ? 4U : 0U) |
                                     (c1b ? 8U : 0U) | (s->armed ? 16U : 0U));
  const bool may_start = s->phase == Phase::kSitting && s->armed && !r.inhibit_start;
  c.start = s->start.Update(may_start && all, dt_us, p.start_debounce_us);
  // (4) both knees almost straight
  const float knee_l = d.angle_rad[JointIndex(kLeft, kKnee)];
  const float knee_r = d.angle_rad[JointIndex(kRight, kKnee)];
  const float knee_max = StandingKneeRad(d, *s, knee_l > knee_r ? knee_l : knee_r);
  // (4'') and the feet carrying him (stand_min_frf_N_per_kg): never standing on the seat
  const bool feet_carry = p.stand_min_frf_N_per_kg <= 0.0F ||
                          (d.cop_ok && f_per_kg >= p.stand_min_frf_N_per_kg);
  c.standing = s->standing.Update(
      s->phase == Phase::kSitToStand && !s->rise_reversing && knee_max < p.stand_knee_rad &&
          feet_carry,
      dt_us, p.stand_debounce_us);
  // the return to the seat (rise_return_plan_speed_fraction): once the reversed plan is back
  // at its start and the seat carries him (the feet unloaded by seat_frf_drop_fraction of
  // m g from the most they carried in the return), for seat_debounce_us: the decay (phase 4)
  // (the plan's clock has already run this period's dt when the conditions are evaluated)
  if (s->phase == Phase::kSitToStand && s->rise_reversing) {
    if (ShoesHealthy(d, *s) && d.cop.total_N > s->seat_frf_max_N) s->seat_frf_max_N = d.cop.total_N;
    c.returned = s->rise_returned.Update(
        s->plan_time_us <= dt_us && (!p.seat_evidence_required ||
                                 SeatCarries(p, d, *s, s->seat_frf_max_N)),
        dt_us, p.seat_debounce_us);
  }
  // arrival: past rise_arrival_check_fraction of the rise plan's time (or with the plan held
  // as long as it may be), he must be over his feet: the feet carrying
  // rise_arrival_min_frf_N_per_kg and the measured COP in front of the heel pads by
  // rise_arrival_cop_margin_m (the COP lost: the model CoM); otherwise the supervisor
  // returns him to the seat (Reaction::kReturnToSeat), before any fault trips. The toe side
  // is not judged: a nominal rise carries the COP to 95 % of the polygon after seat-off
  // (docs/controller.md section 4 item 4), and going over the toes is not a sinking back
  if (s->phase == Phase::kSitToStand && p.rise_arrival_check_fraction > 0.0F && !r.hold &&
      !s->supervisor.rise_return && !s->rise_reversing) {
    const float u = static_cast<float>(s->plan_time_us) * kUsToS / s->knee_plan[kLeft].duration_s;
    const bool held_out =
        (p.rise_lag_margin_m > 0.0F || p.rise_seat_off_min_frf_N_per_kg > 0.0F) &&
        s->rise_lag_held_us >= p.rise_lag_hold_max_us;
    const float heel = (p.pad_x_m[kHeel] > p.pad_x_m[kPadsPerShoe + kHeel]
                            ? p.pad_x_m[kHeel]
                            : p.pad_x_m[kPadsPerShoe + kHeel]) +
                       p.rise_arrival_cop_margin_m;
    const float x = d.cop_ok ? d.cop.x_cop_m : MeanModelCom(p, d);
    const bool over = (!d.cop_ok || f_per_kg >= p.rise_arrival_min_frf_N_per_kg) && x >= heel;
    // (judged over a window of the plan from the stated point, not to its end: at the end of
    // the rise, braced on the bars, his COP comes back to 1 cm before the heel pads)
    const bool judged = (u >= p.rise_arrival_check_fraction &&
                         u <= p.rise_arrival_check_fraction + p.rise_arrival_window_fraction) ||
                        held_out;
    if (s->rise_not_arrived.Update(judged && !over,
                                   dt_us, p.rise_arrival_debounce_us)) {
      if (p.rise_return_plan_speed_fraction > 0.0F) {
        // the rise's own plan backwards (UpdateReferences); the supervisor states it
        s->rise_reversing = true;
        s->rise_returned.held_us = 0;
        s->seat_frf_max_N = d.cop.total_N;
      } else {
        s->supervisor.rise_return = true;
      }
    }
  }
  // (5) the COP leaves the reference region (after the standing posture settled)
  const bool out = d.cop_ok && (s->cop_ref_m - d.cop.x_cop_m > p.sit_cop_back_m ||
                                d.cop.x_cop_m - s->cop_ref_m > p.sit_cop_forth_m);
  const bool settled = s->time_in_phase_us >= p.stand_settle_us;
  // (5') a deliberate push: beyond sit_cop_variation_factor times the standing COP's own
  // variation, learnt while he stands inside the region once the standing posture has
  // settled (not from the settling after the rise or a standing start, nor from the push)
  bool deliberate = true;
  if (p.sit_cop_variation_factor > 0.0F) {
    if (s->phase != Phase::kStanding || !d.cop_ok || !settled) {
      if (s->phase != Phase::kStanding) s->stand_cop_primed = false;
    } else if (!s->stand_cop_primed) {
      // (primed from a sample inside the region only)
      if (!out) {
        s->stand_cop_mean_m = d.cop.x_cop_m;
        s->stand_cop_dev_m = p.sit_cop_variation_min_m;
        s->stand_cop_primed = true;
      }
    } else if (!out) {
      const float a = LowPassAlpha(static_cast<float>(dt_us) * kUsToS,
                                   p.sit_cop_variation_time_constant_s);
      const float e = d.cop.x_cop_m - s->stand_cop_mean_m;
      s->stand_cop_mean_m += a * e;
      s->stand_cop_dev_m += a * (Abs(e) - s->stand_cop_dev_m);
    }
    const float dev = s->stand_cop_dev_m > p.sit_cop_variation_min_m ? s->stand_cop_dev_m
                                                                      : p.sit_cop_variation_min_m;
    const float moved = Abs(d.cop.x_cop_m - s->stand_cop_mean_m);
    deliberate = s->stand_cop_primed && moved > p.sit_cop_variation_factor * dev;
  }
  // (a latched fault that only inhibits starts does not stop him from sitting down)
  c.sit_intent = s->sit.Update(s->phase == Phase::kStanding && settled && out && deliberate, dt_us,
                               p.sit_debounce_us);
  // (6) the mean knee close to the seated angle of the rise start, or (6') the hip back
  // near the height it had then (a shank tilted back reaches the seat at a smaller knee):
  // where the seat should be; the seat search lowers him on from there (UpdateReferences).
  // The torques decay (phase 4) only once the seat carries him, the feet unloaded: without
  // a chair the posture alone is reached too (W5), and the search ends in a hold (bit 20)
  const bool descending = s->phase == Phase::kStandToSit;
  const bool near_seat = descending && NearSeat(p, d, *s);
  if (!p.seat_evidence_required) {
    // (the posture alone: the W5 hazard, docs/faults.md)
    c.seat_reached = s->seat.Update(near_seat, dt_us, p.seat_debounce_us);
  } else {
    if (!s->seat_search && s->seat_near.Update(near_seat, dt_us, p.seat_debounce_us)) {
      s->seat_search = true;
      s->seat_frf_max_N = d.cop.total_N;
    }
    c.seat_reached = s->seat.Update(
        near_seat && s->seat_search && SeatCarries(p, d, *s, s->seat_frf_max_N), dt_us,
        p.seat_debounce_us);
  }
  c.decay_done = s->phase == Phase::kSeating && s->time_in_phase_us >= p.seat_decay_us;
  return c;
}

}  // namespace halemu::fw::step
