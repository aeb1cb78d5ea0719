// SPDX-License-Identifier: MIT
#include "halemu/fw/reference.hpp"

#include <cmath>

namespace halemu::fw {
namespace {

// samples used to find the peak knee speed of a profile
constexpr int kSpeedSamples = 256;
// planning margin so that the sampled peak is not an underestimate
constexpr float kSpeedMargin = 1.03F;

float Clamp01(float u) { return u < 0.0F ? 0.0F : (u > 1.0F ? 1.0F : u); }

// The quintic 10u^3 - 15u^4 + 6u^5 for u in [0, 0.5] (no cancellation there).
float QuinticLowerHalf(float u) {
  const float u3 = u * u * u;
  return u3 * (10.0F + u * (-15.0F + 6.0F * u));
}

// 1 - h(u), using the profile's symmetry h(u) + h(1 - u) = 1 for precision near the end.
float CogHeightRemaining(float u) {
  u = Clamp01(u);
  return u <= 0.5F ? 1.0F - QuinticLowerHalf(u) : QuinticLowerHalf(1.0F - u);
}

}  // namespace

float CogHeightProfile(float u) {
  u = Clamp01(u);
  return u <= 0.5F ? QuinticLowerHalf(u) : 1.0F - QuinticLowerHalf(1.0F - u);
}

float KneeAtProgress(float start_rad, float end_rad, float u) {
  // the hip height l1 + l2 cos(q) moves from its start to its end value along the COG
  // profile; cos(q) = 1 - 2 sin^2(q/2) is affine in y = sin^2(q/2), and y keeps its float
  // precision near a straight knee, where cos(q) would not
  const float s0 = std::sin(0.5F * start_rad);
  const float s1 = std::sin(0.5F * end_rad);
  const float y0 = s0 * s0;
  const float y1 = s1 * s1;
  // interpolate from the nearer end so rounding cannot break monotonicity
  const float h = CogHeightProfile(u);
  float y = h <= 0.5F ? y0 + (y1 - y0) * h : y1 + (y0 - y1) * CogHeightRemaining(u);
  y = y < 0.0F ? 0.0F : (y > 1.0F ? 1.0F : y);
  return 2.0F * std::asin(std::sqrt(y));
}

KneeTrajectory PlanKneeTrajectory(float start_rad, float end_rad, float nominal_period_s,
                                  float speed_max_rad_s) {
  KneeTrajectory tr;
  tr.start_rad = start_rad;
  tr.end_rad = end_rad;
  // peak |d theta / d u| by sampling the profile
  float peak_per_u = 0.0F;
  float prev = start_rad;
  for (int i = 1; i <= kSpeedSamples; ++i) {
    const float u = static_cast<float>(i) / static_cast<float>(kSpeedSamples);
    const float q = KneeAtProgress(start_rad, end_rad, u);
    const float d = std::fabs(q - prev) * static_cast<float>(kSpeedSamples);
    peak_per_u = d > peak_per_u ? d : peak_per_u;
    prev = q;
  }
  // stretch the period so the peak speed respects the limit
  float duration = nominal_period_s > 0.0F ? nominal_period_s : 1.0F;
  if (speed_max_rad_s > 0.0F) {
    const float needed = kSpeedMargin * peak_per_u / speed_max_rad_s;
    duration = needed > duration ? needed : duration;
  }
  tr.duration_s = duration;
  return tr;
}

KneeSample SampleKneeTrajectory(const KneeTrajectory& tr, float t_s) {
  KneeSample s;
  const float u = Clamp01(t_s / tr.duration_s);
  s.angle_rad = KneeAtProgress(tr.start_rad, tr.end_rad, u);
  // speed by a central difference in progress (the closed form is singular at 0 rad)
  constexpr float kDu = 1.0e-3F;
  if (t_s > 0.0F && t_s < tr.duration_s) {
    const float ua = Clamp01(u - kDu);
    const float ub = Clamp01(u + kDu);
    const float qa = KneeAtProgress(tr.start_rad, tr.end_rad, ua);
    const float qb = KneeAtProgress(tr.start_rad, tr.end_rad, ub);
    s.speed_rad_s = (qb - qa) / ((ub - ua) * tr.duration_s);
  }
  return s;
}

}  // namespace halemu::fw
