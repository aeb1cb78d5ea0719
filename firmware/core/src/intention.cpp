// SPDX-License-Identifier: MIT
#include "halemu/fw/intention.hpp"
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
  const float knee_max = knee_l > knee_r ? knee_l : knee_r;
  c.standing = s->standing.Update(s->phase == Phase::kSitToStand && knee_max < p.stand_knee_rad,
                                  dt_us, p.stand_debounce_us);
  // (5) the COP leaves the reference region (after the standing posture settled)
  const bool out = d.cop_ok && (s->cop_ref_m - d.cop.x_cop_m > p.sit_cop_back_m ||
                                d.cop.x_cop_m - s->cop_ref_m > p.sit_cop_forth_m);
  const bool settled = s->time_in_phase_us >= p.stand_settle_us;
  // (a latched fault that only inhibits starts does not stop him from sitting down)
  c.sit_intent = s->sit.Update(s->phase == Phase::kStanding && settled && out, dt_us,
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
