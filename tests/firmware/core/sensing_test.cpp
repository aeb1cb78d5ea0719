// SPDX-License-Identifier: MIT
// Sensor processing against hand calculations: pot decoding, COP (11)-(12) from pad forces,
// accelerometer pitch, the trunk filter during a rise with the suit's own accelerations,
// filtered derivatives and debouncing.
#include "halemu/fw/sensing.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace halemu::fw {
namespace {

std::array<float, 6> Pads() { return DefaultParams().pad_x_m; }

TEST(DecodePot, NominalCalibrationInvertsTheConventionsFormula) {
  // counts = 2048 + theta / 1.4490e-3
  EXPECT_FLOAT_EQ(DecodePot(2048, 2048.0F, 1.4490e-3F), 0.0F);
  EXPECT_NEAR(DecodePot(3132, 2048.0F, 1.4490e-3F), 1084 * 1.4490e-3, 1e-6);
  EXPECT_NEAR(DecodePot(1000, 2048.0F, 1.4490e-3F), -1048 * 1.4490e-3, 1e-6);
  // 340 deg over 4096 counts
  EXPECT_NEAR((DecodePot(4095, 2048.0F, 1.4490e-3F) - DecodePot(0, 2048.0F, 1.4490e-3F)) *
                  180.0 / M_PI, 340.0, 0.2);
}

TEST(ComputeCop, AllLoadOnOnePadIsThatPad) {
  std::array<float, 6> f{};
  f[kHeel] = 200.0F;
  f[kPadsPerShoe + kHeel] = 200.0F;
  CopEstimate c = ComputeCop(f, Pads(), 30.0F);
  EXPECT_TRUE(c.valid);
  EXPECT_NEAR(c.x_cop_m, -0.05, 1e-6);
  EXPECT_NEAR(c.cop_pct, 0.0, 1e-4);
  f = {};
  f[kToe] = 150.0F;
  f[kPadsPerShoe + kToe] = 150.0F;
  c = ComputeCop(f, Pads(), 30.0F);
  EXPECT_NEAR(c.x_cop_m, 0.18, 1e-6);
  EXPECT_NEAR(c.cop_pct, 100.0, 1e-4);
}

TEST(ComputeCop, HandCaseWithUnequalFeet) {
  // left 300 N on the ball, right 100 N on the heel:
  // C_l = 0.13, C_r = -0.05; x = (300 0.13 - 100 0.05) / 400 = 0.085 m
  std::array<float, 6> f{};
  f[kBall] = 300.0F;
  f[kPadsPerShoe + kHeel] = 100.0F;
  const CopEstimate c = ComputeCop(f, Pads(), 30.0F);
  EXPECT_NEAR(c.foot_cop_m[kLeft], 0.13, 1e-6);
  EXPECT_NEAR(c.foot_cop_m[kRight], -0.05, 1e-6);
  EXPECT_NEAR(c.x_cop_m, 0.085, 1e-6);
  EXPECT_NEAR(c.total_N, 400.0, 1e-4);
  EXPECT_NEAR(c.cop_pct, 100.0 * (0.085 + 0.05) / 0.23, 1e-3);
  // one foot spread over three pads: (50 0.18 + 100 0.13 - 50 0.05) / 200 = 0.0975
  f = {};
  f[kToe] = 50.0F;
  f[kBall] = 100.0F;
  f[kHeel] = 50.0F;
  const CopEstimate one = ComputeCop(f, Pads(), 30.0F);
  EXPECT_NEAR(one.x_cop_m, 0.0975, 1e-6);
  EXPECT_NEAR(one.foot_load_N[kRight], 0.0, 1e-6);
}

TEST(ComputeCop, TooLittleLoadIsNotACop) {
  std::array<float, 6> f{};
  f[kBall] = 10.0F;
  f[kPadsPerShoe + kBall] = 10.0F;
  EXPECT_FALSE(ComputeCop(f, Pads(), 30.0F).valid);
  EXPECT_TRUE(ComputeCop(f, Pads(), 15.0F).valid);
}

TEST(AccelPitch, ReadsTheConventionsRestingVector) {
  for (double phi = -0.6; phi <= 1.2; phi += 0.1) {
    const std::array<float, 3> f{static_cast<float>(-9.81 * std::sin(phi)), 0.0F,
                                 static_cast<float>(9.81 * std::cos(phi))};
    EXPECT_NEAR(AccelPitch(f), phi, 1e-5);
  }
}

TEST(TrunkFilter, IgnoresTheRisesOwnAccelerationAndTracksTheTrunk) {
  // a 3 s rise: the trunk leans to 40 deg and back while the pelvis accelerates forward
  // (1 m/s^2 peak, 0.2 m excursion) and up; the bias keeps learning here (worst case, the
  // controller freezes it during transfers): the fused angle stays near the truth, the raw
  // one does not
  const Params p = DefaultParams();
  TrunkFilter tf;
  const double dt = 1e-3;
  double worst_fused = 0.0;
  double worst_raw = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const double t = i * dt;
    const double s = t < 3.0 ? std::sin(M_PI * t / 3.0) : 0.0;
    const double phi = 0.7 * s;
    const double ax = t < 3.0 ? 1.0 * std::sin(2 * M_PI * t / 3.0) : 0.0;
    const double az = t < 3.0 ? 0.5 * std::sin(2 * M_PI * t / 1.5) : 0.0;
    const double vz = az + 9.81;
    const std::array<float, 3> f{static_cast<float>(std::cos(phi) * ax - std::sin(phi) * vz), 0.0F,
                                 static_cast<float>(std::sin(phi) * ax + std::cos(phi) * vz)};
    const float norm = std::sqrt(f[0] * f[0] + f[2] * f[2]);
    // the pot chain sees the true trunk angle
    tf.Update(static_cast<float>(phi), AccelPitch(f), norm, true, true, static_cast<float>(dt), p);
    worst_fused = std::fmax(worst_fused, std::fabs(tf.trunk_rad - phi));
    worst_raw = std::fmax(worst_raw, std::fabs(AccelPitch(f) - phi));
  }
  EXPECT_GT(worst_raw, 0.08);
  EXPECT_LT(worst_fused, 0.04);
}

TEST(TrunkFilter, ConvergesToTheAccelerometerWhenThePotChainIsOffset) {
  // the foot pitched 5 deg on a ramp: the pot chain misses it, the accelerometer sees it
  const Params p = DefaultParams();
  TrunkFilter tf;
  const float offset = 0.087F;
  const std::array<float, 3> f{static_cast<float>(-9.81 * std::sin(0.2 + offset)), 0.0F,
                               static_cast<float>(9.81 * std::cos(0.2 + offset))};
  tf.Update(0.2F, 0.2F, 9.81F, true, true, 1e-3F, p);  // primed from a consistent sample
  // frozen: the offset is not learnt
  for (int i = 0; i < 1000; ++i) tf.Update(0.2F, AccelPitch(f), 9.81F, true, false, 1e-3F, p);
  EXPECT_NEAR(tf.trunk_rad, 0.2, 1e-6);
  const int n = static_cast<int>(5.0F * p.trunk_time_constant_s / 1e-3F);
  for (int i = 0; i < n; ++i) tf.Update(0.2F, AccelPitch(f), 9.81F, true, true, 1e-3F, p);
  // five time constants: within 1 % of the offset
  EXPECT_NEAR(tf.trunk_rad, 0.2 + offset, 0.01 * offset);
}

TEST(FilteredDerivative, RampGivesItsSlopeAfterTheFilterSettles) {
  FilteredDerivative d;
  float x = 0.0F;
  for (int i = 0; i < 500; ++i) {
    x += 2.0F * 1e-3F;
    d.Update(x, 1e-3F, TimeConstantFromCutoff(20.0F));
  }
  EXPECT_NEAR(d.derivative, 2.0, 1e-3);
}

TEST(Debouncer, FiresOnlyAfterTheConditionHeldTheWholeTime) {
  Debouncer db;
  int fired_at = -1;
  for (int i = 1; i <= 10 && fired_at < 0; ++i) {
    if (db.Update(true, 1000, 5000)) fired_at = i;
  }
  EXPECT_EQ(fired_at, 5);
  // one false sample restarts the count
  Debouncer db2;
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(db2.Update(true, 1000, 5000));
  EXPECT_FALSE(db2.Update(false, 1000, 5000));
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(db2.Update(true, 1000, 5000));
  EXPECT_TRUE(db2.Update(true, 1000, 5000));
}

TEST(SampleDebouncer, CountsTimeBetweenSamplesAndKeepsTheLastVerdict) {
  // a bad sample every second 1 ms period: 5 ms of debounce are 5 periods, not 10
  SampleDebouncer db;
  int fired_at = -1;
  for (int i = 1; i <= 20 && fired_at < 0; ++i) {
    if (db.Update(i % 2 == 1, true, 1000, 5000)) fired_at = i;
  }
  EXPECT_EQ(fired_at, 5);
  // a good sample clears it, the periods after it stay good without a sample
  EXPECT_FALSE(db.Update(true, false, 1000, 5000));
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(db.Update(false, true, 1000, 5000));
  // forgetting (device timed out) drops a bad verdict
  SampleDebouncer db2;
  EXPECT_FALSE(db2.Update(true, true, 1000, 3000));
  db2.Forget();
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(db2.Update(false, false, 1000, 3000));
}

TEST(FrameWindow, CountsRejectedFramesAmongTheLastOnes) {
  // frames only: periods without a frame neither count as good nor age the window
  FrameWindow w;
  EXPECT_FALSE(w.Update(true, true, 8, 3));
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(w.Update(false, false, 8, 3));
  EXPECT_FALSE(w.Update(true, true, 8, 3));
  EXPECT_EQ(w.Rejected(8), 2U);
  EXPECT_TRUE(w.Update(true, true, 8, 3));
  // two rejections, then six good frames fill a window of 8; each further good frame
  // pushes one rejection out
  FrameWindow v;
  v.Update(true, true, 8, 3);
  v.Update(true, true, 8, 3);
  for (int i = 0; i < 6; ++i) v.Update(true, false, 8, 3);
  EXPECT_EQ(v.Rejected(8), 2U);
  v.Update(true, false, 8, 3);
  EXPECT_EQ(v.Rejected(8), 1U);
  v.Update(true, false, 8, 3);
  EXPECT_EQ(v.Rejected(8), 0U);
  // a window of 3 with a limit of 3 is "three in a row"
  FrameWindow u;
  u.Update(true, true, 3, 3);
  u.Update(true, true, 3, 3);
  EXPECT_FALSE(u.Update(true, false, 3, 3));
  u.Update(true, true, 3, 3);
  EXPECT_FALSE(u.Update(true, true, 3, 3));
  EXPECT_TRUE(u.Update(true, true, 3, 3));
}

}  // namespace
}  // namespace halemu::fw
