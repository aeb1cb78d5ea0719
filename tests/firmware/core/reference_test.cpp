// SPDX-License-Identifier: MIT
// The knee reference generator: continuity, the speed limit, period and amplitude, and that
// the hip height follows the chosen COG profile.
#include "halemu/fw/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace halemu::fw {
namespace {

struct Sweep {
  double max_step = 0.0;
  double peak_speed = 0.0;
};

Sweep SweepTrajectory(const KneeTrajectory& tr, double dt) {
  Sweep s;
  double prev = SampleKneeTrajectory(tr, 0.0F).angle_rad;
  for (double t = dt; t <= tr.duration_s + 0.5; t += dt) {
    const double q = SampleKneeTrajectory(tr, static_cast<float>(t)).angle_rad;
    s.max_step = std::fmax(s.max_step, std::fabs(q - prev));
    s.peak_speed = std::fmax(s.peak_speed, std::fabs(q - prev) / dt);
    prev = q;
  }
  return s;
}

TEST(KneeTrajectory, StartsAndEndsWhereAskedAndKeepsThePeriodWhenTheLimitIsLoose) {
  const KneeTrajectory tr = PlanKneeTrajectory(1.6F, 0.035F, 3.0F, 5.0F);
  EXPECT_FLOAT_EQ(tr.duration_s, 3.0F);
  EXPECT_NEAR(SampleKneeTrajectory(tr, 0.0F).angle_rad, 1.6, 1e-5);
  EXPECT_NEAR(SampleKneeTrajectory(tr, 3.0F).angle_rad, 0.035, 1e-4);
  EXPECT_NEAR(SampleKneeTrajectory(tr, 10.0F).angle_rad, 0.035, 1e-4);
  EXPECT_EQ(SampleKneeTrajectory(tr, 0.0F).speed_rad_s, 0.0F);
  EXPECT_EQ(SampleKneeTrajectory(tr, 3.0F).speed_rad_s, 0.0F);
}

TEST(KneeTrajectory, IsContinuousAndMonotonic) {
  const KneeTrajectory tr = PlanKneeTrajectory(1.6F, 0.035F, 3.0F, 5.0F);
  double prev = 1.6;
  for (double t = 0.001; t <= 3.0; t += 0.001) {
    const double q = SampleKneeTrajectory(tr, static_cast<float>(t)).angle_rad;
    ASSERT_LE(q, prev + 1e-7) << t;
    ASSERT_LT(prev - q, 0.005) << t;
    prev = q;
  }
}

TEST(KneeTrajectory, SpeedLimitStretchesThePeriodAndIsRespected) {
  for (float limit : {0.6F, 0.8F, 1.0F, 1.5F}) {
    const KneeTrajectory tr = PlanKneeTrajectory(1.6F, 0.035F, 3.0F, limit);
    const Sweep s = SweepTrajectory(tr, 1e-3);
    EXPECT_LE(s.peak_speed, limit * 1.001) << limit;
    if (tr.duration_s > 3.0F) {
      // stretched just enough: the peak is at the limit (within the 3 % planning margin)
      EXPECT_GT(s.peak_speed, limit * 0.95) << limit;
    }
  }
  // a 0.6 rad/s limit stretches a 3 s rise from 92 deg
  EXPECT_GT(PlanKneeTrajectory(1.6F, 0.035F, 3.0F, 0.6F).duration_s, 3.0F);
}

TEST(KneeTrajectory, ReportedSpeedMatchesTheAngleDerivative) {
  const KneeTrajectory tr = PlanKneeTrajectory(0.1F, 1.5F, 7.0F, 1.0F);
  for (double t = 0.5; t < 6.5; t += 0.5) {
    const double h = 1e-3;
    const double fd = (SampleKneeTrajectory(tr, static_cast<float>(t + h)).angle_rad -
                       SampleKneeTrajectory(tr, static_cast<float>(t - h)).angle_rad) / (2 * h);
    EXPECT_NEAR(SampleKneeTrajectory(tr, static_cast<float>(t)).speed_rad_s, fd, 2e-3) << t;
  }
}

TEST(KneeTrajectory, HipHeightFollowsTheMinimumJerkCogProfile) {
  // hip height above the ankle with the shank upright: l1 + l2 cos(knee); normalised, it
  // must follow 10u^3 - 15u^4 + 6u^5 (independent of the code's own profile function)
  const double l2 = 0.35;
  const float q0 = 1.55F;
  const float q1 = 0.035F;
  const KneeTrajectory tr = PlanKneeTrajectory(q0, q1, 4.0F, 10.0F);
  const double z0 = l2 * std::cos(q0);
  const double z1 = l2 * std::cos(q1);
  for (double u = 0.0; u <= 1.0; u += 0.05) {
    const double q = SampleKneeTrajectory(tr, static_cast<float>(u * 4.0)).angle_rad;
    const double h = (l2 * std::cos(q) - z0) / (z1 - z0);
    const double expected = u * u * u * (10 - 15 * u + 6 * u * u);
    EXPECT_NEAR(h, expected, 1e-4) << u;
  }
}

TEST(KneeTrajectory, DescentIsTheRiseReversedInShape) {
  const KneeTrajectory up = PlanKneeTrajectory(1.5F, 0.035F, 7.0F, 10.0F);
  const KneeTrajectory down = PlanKneeTrajectory(0.035F, 1.5F, 7.0F, 10.0F);
  for (double t = 0.0; t <= 7.0; t += 0.25) {
    EXPECT_NEAR(SampleKneeTrajectory(down, static_cast<float>(t)).angle_rad,
                SampleKneeTrajectory(up, static_cast<float>(7.0 - t)).angle_rad, 1e-4);
  }
}

}  // namespace
}  // namespace halemu::fw
