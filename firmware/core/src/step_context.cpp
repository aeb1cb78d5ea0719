// SPDX-License-Identifier: MIT
#include "halemu/fw/step_context.hpp"

#include <cmath>

namespace halemu::fw::step {

// Model hip height above the ankle axis, mean of the legs: l1 cos(phi1) + l2 cos(phi2).
float HipHeight(const Params& p, const std::array<float, kNumJoints>& angle_rad) {
  float sum = 0.0F;
  for (int side = 0; side < kNumSides; ++side) {
    const float ankle = angle_rad[JointIndex(side, kAnkle)];
    const float knee = angle_rad[JointIndex(side, kKnee)];
    sum += p.shank_length_m * std::cos(ankle) + p.thigh_length_m * std::cos(ankle - knee);
  }
  return 0.5F * sum;
}

// (6) the mean knee at the descent target's seated angle, or (6') the model hip height back
// within seat_height_margin_m of its height when the seat was learnt: where the seat should be
bool NearSeat(const Params& p, const Derived& d, const State& s) {
  const float th4 = 0.5F * (s.knee_plan[kLeft].end_rad + s.knee_plan[kRight].end_rad) -
                    p.seat_knee_margin_rad;
  const float knee = 0.5F * (d.angle_rad[JointIndex(kLeft, kKnee)] +
                             d.angle_rad[JointIndex(kRight, kKnee)]);
  const bool low =
      HipHeight(p, d.angle_rad) < s.hip_height_at_rise_start_m + p.seat_height_margin_m;
  return knee > th4 || low;
}

// Both shoes give a load this period.
bool ShoesHealthy(const Derived& d, const State& s) {
  return s.shoe[kLeft].has_sample && s.shoe[kRight].has_sample && d.active_shoe_mask == 0 &&
         s.supervisor.shoe_fault_mask == 0;
}

// The seat carries him: both shoes healthy and their pads' sum seat_frf_drop_fraction of his
// weight below `most_N`, the most they carried since the seat was looked for. A posture alone
// is no evidence: without a chair the descent reaches the seat's height too
bool SeatCarries(const Params& p, const Derived& d, const State& s, float most_N) {
  return ShoesHealthy(d, s) &&
         d.cop.total_N < most_N - p.seat_frf_drop_fraction * p.total_mass_kg * p.gravity_mps2;
}

/// The model CoM (13) of the current posture (mean of the legs), from the ankle axis, m.
float MeanModelCom(const Params& p, const Derived& d) {
  LegAngles q;
  q.hip_rad = 0.5F * (d.angle_rad[JointIndex(kLeft, kHip)] + d.angle_rad[JointIndex(kRight, kHip)]);
  q.knee_rad =
      0.5F * (d.angle_rad[JointIndex(kLeft, kKnee)] + d.angle_rad[JointIndex(kRight, kKnee)]);
  q.ankle_rad =
      0.5F * (d.angle_rad[JointIndex(kLeft, kAnkle)] + d.angle_rad[JointIndex(kRight, kAnkle)]);
  return ModelCop(WholeBodyModel(p), q);
}

float ArrivalX(const Params& p, const Derived& d) {
  const bool measured = d.cop_ok && d.cop.total_N >= p.rise_cop_min_load_fraction *
                                                         p.total_mass_kg * p.gravity_mps2;
  return measured ? d.cop.x_cop_m : MeanModelCom(p, d);
}

}  // namespace halemu::fw::step
