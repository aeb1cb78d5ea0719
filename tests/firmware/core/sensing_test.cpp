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

// Aligns the trunk filter at rest at 1 kHz: the pot chain at `pots_rad`, the accelerometer
// at `pots_rad + offset_rad` and |f| = g, for one alignment window and one sample more.
void AlignAtRest(TrunkFilter* tf, float pots_rad, float offset_rad, const Params& p) {
  const int n = static_cast<int>(std::ceil(p.trunk_align_window_s / 1e-3F)) + 1;
  for (int i = 0; i < n; ++i) {
    tf->Update(pots_rad, pots_rad + offset_rad, p.gravity_mps2, true, true, 1e-3F, p);
  }
}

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
  AlignAtRest(&tf, 0.0F, 0.0F, p);  // seated still before the rise
  ASSERT_TRUE(tf.primed);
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
  AlignAtRest(&tf, 0.2F, 0.0F, p);  // aligned while the foot was still flat
  ASSERT_TRUE(tf.primed);
  // frozen: the offset is not learnt
  for (int i = 0; i < 1000; ++i) tf.Update(0.2F, AccelPitch(f), 9.81F, true, false, 1e-3F, p);
  EXPECT_NEAR(tf.trunk_rad, 0.2, 1e-6);
  const int n = static_cast<int>(5.0F * p.trunk_time_constant_s / 1e-3F);
  for (int i = 0; i < n; ++i) tf.Update(0.2F, AccelPitch(f), 9.81F, true, true, 1e-3F, p);
  // five time constants: within 1 % of the offset
  EXPECT_NEAR(tf.trunk_rad, 0.2 + offset, 0.01 * offset);
}

// The first 20 ms of the accelerometer after a standing power-up in the emulator
// (worlds/stand-to-sit.yaml, trace.csv accel_x_meas / accel_z_meas, one value per 1 ms):
// |f| in m/s^2 and the pitch atan2(-f_x, f_z) in rad while the pot chain still reads 0.
// The body drops onto its contacts: |f| swings through g on its way from 5.5 to 14.9, and
// the samples at 8.4, 9.4 and 10.5 m/s^2 pass the 1.5 m/s^2 gate at 0.38, 0.33, 0.30 rad.
constexpr int kImpactMs = 20;
constexpr std::array<float, kImpactMs> kImpactNormMps2{
    6.90F, 5.48F, 6.24F, 7.21F, 8.35F, 9.40F, 10.53F, 11.60F, 12.55F, 13.35F,
    14.04F, 14.53F, 14.74F, 14.93F, 14.90F, 14.70F, 14.46F, 14.06F, 13.68F, 13.18F};
constexpr std::array<float, kImpactMs> kImpactPitchRad{
    0.281F, 0.500F, 0.493F, 0.436F, 0.384F, 0.330F, 0.301F, 0.279F, 0.266F, 0.251F,
    0.238F, 0.222F, 0.214F, 0.204F, 0.195F, 0.194F, 0.185F, 0.186F, 0.183F, 0.180F};

// A standing power-up as the emulator shows it, at the real rates (1 kHz loop, a 500 Hz
// accelerometer), learning allowed throughout (phase 2): the impact above, then the trunk
// rotating from 0 to 0.15 rad in 0.5 s and swinging about it (0.02 rad, 0.7 s period,
// decaying with 0.3 s), the accelerometer reading the box's tangential acceleration
// (0.25 m x the angular acceleration) on top of the trunk angle, the mounting offset and a
// 0.02 rad sway; then rest.
struct SettlingRun {
  float offset_rad;          // true accelerometer mounting offset
  float worst_primed_error_rad = 0.0F;  // max |bias - offset| once primed
  float gate_passing_error_rad = 0.0F;  // max |accel - pots - offset| of a gate-passing sample
  float primed_at_s = -1.0F;

  void Run(const Params& p, float duration_s, TrunkFilter* tf) {
    const double dt = 1e-3;
    const double r_m = 0.25;
    const int periods = static_cast<int>(duration_s / dt);
    for (int i = 0; i < periods; ++i) {
      const double t = i * dt;
      // trunk angle (the pot chain sees it exactly) and its angular acceleration
      double phi = 0.0;
      double phi_dd = 0.0;
      if (t < 0.5) {
        phi = 0.075 * (1.0 - std::cos(M_PI * t / 0.5));
        phi_dd = 0.075 * (M_PI / 0.5) * (M_PI / 0.5) * std::cos(M_PI * t / 0.5);
      } else {
        const double u = t - 0.5;
        const double w = 2.0 * M_PI / 0.7;
        const double a = 1.0 / 0.3;
        const double e = 0.02 * std::exp(-a * u);
        phi = 0.15 + e * std::sin(w * u);
        phi_dd = e * ((a * a - w * w) * std::sin(w * u) - 2.0 * a * w * std::cos(w * u));
      }
      const bool sample = (i % 2) == 0;
      float pots = static_cast<float>(phi);
      float pitch = static_cast<float>(phi + offset_rad - r_m * phi_dd / 9.81 +
                                       0.02 * std::sin(2.0 * M_PI * 11.0 * t));
      float norm = p.gravity_mps2;
      if (i < kImpactMs) {
        // the impact: the pots still at 0, the accelerometer as measured
        pots = 0.0F;
        pitch = kImpactPitchRad[i] + offset_rad;
        norm = kImpactNormMps2[i];
      }
      if (sample && std::fabs(norm - p.gravity_mps2) <= p.trunk_accel_gate_mps2) {
        gate_passing_error_rad =
            std::fmax(gate_passing_error_rad, std::fabs(pitch - pots - offset_rad));
      }
      tf->Update(pots, pitch, norm, sample, true, static_cast<float>(dt), p);
      if (tf->primed) {
        if (primed_at_s < 0.0F) primed_at_s = static_cast<float>(t);
        worst_primed_error_rad =
            std::fmax(worst_primed_error_rad, std::fabs(tf->bias_rad - offset_rad));
      }
    }
  }
};

TEST(TrunkFilter, ASettlingTransientAtPowerUpDoesNotSetTheInitialBias) {
  const Params p = DefaultParams();
  for (const float offset : {0.0F, 0.03F, -0.05F}) {
    SCOPED_TRACE(offset);
    TrunkFilter tf;
    SettlingRun run{offset};
    run.Run(p, 6.0F, &tf);
    // the transient is one a first-sample prime fails on: a gate-passing sample disagrees
    // with the pots by more than the consistency limit (it would latch bit 13 at 0.5 s)
    EXPECT_GT(run.gate_passing_error_rad, p.trunk_consistency_max_rad);
    // aligned once he rests: not before the rotation ends (0.5 s), and within 2 s
    ASSERT_TRUE(tf.primed);
    EXPECT_GT(run.primed_at_s, 0.5F);
    EXPECT_LT(run.primed_at_s, 2.0F);
    // how far off a window at rest can prime: at a turning point the pot chain is still
    // while the box reads r alpha / g; over a window T the chain moves by >= alpha T^2 / 8,
    // so a pot spread <= Q bounds alpha by 8 Q / T^2 (1.8 rad/s^2, 0.045 rad at 0.25 m);
    // the 11 Hz sway adds at most 2 a / (2 pi f T) to a window's mean
    const double window_s = p.trunk_align_window_s;
    const double bound_rad =
        0.25 * 8.0 * p.trunk_align_pots_spread_max_rad / (9.81 * window_s * window_s) +
        2.0 * 0.02 / (2.0 * M_PI * 11.0 * window_s);
    EXPECT_LT(run.worst_primed_error_rad, bound_rad) << "primed at " << run.primed_at_s;
    EXPECT_LT(bound_rad, 0.5 * p.trunk_consistency_max_rad);
    // then learnt to within 0.3 deg
    EXPECT_NEAR(tf.bias_rad, offset, 0.005F);
  }
}

TEST(TrunkFilter, BeforeTheAlignmentTheTrunkIsThePotChain) {
  // fewer consistent samples than one window: not primed, bias 0, trunk = pots
  const Params p = DefaultParams();
  TrunkFilter tf;
  const int window = static_cast<int>(std::lround(p.trunk_align_window_s / 1e-3F));
  for (int i = 0; i < window - 10; ++i) tf.Update(0.3F, 0.4F, 9.81F, true, true, 1e-3F, p);
  EXPECT_FALSE(tf.primed);
  EXPECT_FLOAT_EQ(tf.bias_rad, 0.0F);
  EXPECT_FLOAT_EQ(tf.trunk_rad, 0.3F);
  // a transfer phase (no learning) empties the window: a full window is needed again
  tf.Update(0.3F, 0.4F, 9.81F, true, false, 1e-3F, p);
  for (int i = 0; i < window - 10; ++i) tf.Update(0.3F, 0.4F, 9.81F, true, true, 1e-3F, p);
  EXPECT_FALSE(tf.primed);
  // the window completes when its samples span trunk_align_window_s: sample window + 1
  for (int i = 0; i < 10; ++i) tf.Update(0.3F, 0.4F, 9.81F, true, true, 1e-3F, p);
  EXPECT_FALSE(tf.primed);
  tf.Update(0.3F, 0.4F, 9.81F, true, true, 1e-3F, p);
  EXPECT_TRUE(tf.primed);
  EXPECT_NEAR(tf.bias_rad, 0.1F, 1e-6F);
  EXPECT_NEAR(tf.trunk_rad, 0.4F, 1e-6F);
}

TEST(TrunkFilter, ASampleBreakingTheRestCriteriaStartsANewWindowFromItself) {
  const Params p = DefaultParams();
  const int window = static_cast<int>(std::lround(p.trunk_align_window_s / 1e-3F));
  const float jump_rad = 1.5F * p.trunk_align_spread_max_rad;
  const float pots_jump_rad = 1.5F * p.trunk_align_pots_spread_max_rad;
  struct Breaker {
    const char* what;
    float pots_rad;
    float pitch_rad;
    float norm_mps2;
  };
  // each breaker comes after 200 ms of consistent samples (pots 0.1, accel 0.1); the
  // samples after it read (pots 0.1 + dp, accel 0.1 + dp + da) for the breaker's dp, da
  for (const Breaker& b : {Breaker{"difference jumps", 0.1F, 0.1F + jump_rad, 9.81F},
                           Breaker{"pot chain moves", 0.1F + pots_jump_rad,
                                   0.1F + pots_jump_rad, 9.81F},
                           Breaker{"not quiet", 0.1F, 0.3F, 9.81F + 2.0F * 1.5F}}) {
    SCOPED_TRACE(b.what);
    TrunkFilter tf;
    for (int i = 0; i < 200; ++i) tf.Update(0.1F, 0.1F, 9.81F, true, true, 1e-3F, p);
    tf.Update(b.pots_rad, b.pitch_rad, b.norm_mps2, true, true, 1e-3F, p);
    // continue at the breaker's pots and difference (quiet): the old window would have
    // completed after window + 1 samples in all; the new one needs window more after it
    const float pots = b.pots_rad;
    const float pitch = b.norm_mps2 > 10.0F ? 0.1F : b.pitch_rad;
    int n = 0;
    while (!tf.primed && n < 2 * window) {
      tf.Update(pots, pitch, 9.81F, true, true, 1e-3F, p);
      ++n;
    }
    ASSERT_TRUE(tf.primed);
    // a breaker that is a sample of the new window: window samples after it; a quiet-gate
    // failure is no sample of any window: window + 1 after it
    EXPECT_EQ(n, b.norm_mps2 > 10.0F ? window + 1 : window);
    EXPECT_NEAR(tf.bias_rad, pitch - pots, 1e-6F);
  }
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
