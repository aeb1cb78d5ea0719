// SPDX-License-Identifier: MIT
// The supervisor at the devices' real sample rates (docs/conventions.md: power units every
// period, shoes and the accelerometer every second period of the 1 kHz loop) and with the
// frame patterns the bus faults produce (reorder, corruption, bad DLC): every debounce and
// every counter counts time or frames, never "periods with a sample", so the detection
// times of docs/safety.md hold for a 500 Hz node too. These are the gaps the first
// catalogue campaign found (docs/faults.md): each test failed before the fix.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>

#include "halemu/fw/controller.hpp"
#include "rig.hpp"

namespace halemu::fw {
namespace {

using test::LeanScene;
using test::Rig;
using test::Scene;

constexpr int kKneeR = 4;

int Periods(uint32_t us) { return static_cast<int>(us / DefaultParams().control_period_us); }

// The slow nodes as the platform layer presents them: a new sample on every second period,
// and in between fresh = false with the sample one period old.
class SlowNodes {
 public:
  void Apply(Inputs& in) {
    const bool sample = (period_ % 2) == 0;
    ++period_;
    for (ShoeInput& sh : in.shoe) {
      sh.fresh = sample;
      sh.age_us = sample ? 0U : 1000U;
    }
    in.accel.fresh = sample;
    in.accel.age_us = sample ? 0U : 1000U;
  }
  // True on the periods that carry a new shoe / accelerometer frame.
  bool FramePeriod() const { return (period_ % 2) == 1; }  // after Apply

 private:
  int period_ = 0;
};

// Periods until `bit` is latched (the period it appears counts as 1), or -1.
int PeriodsUntil(Rig& rig, uint32_t bit, int max, const std::function<void(Inputs&)>& tamper) {
  for (int i = 1; i <= max; ++i) {
    rig.Step(tamper);
    if ((rig.tm().fault_bits & bit) != 0) return i;
  }
  return -1;
}

// A rig seated quietly for 1.5 s with the slow nodes at 500 Hz: no fault.
class SeatedAtRealRates : public ::testing::Test {
 protected:
  void SetUp() override {
    rig.Run(1500, nullptr, [this](Inputs& in) { nodes.Apply(in); });
    ASSERT_EQ(rig.tm().fault_bits, 0U);
  }
  Rig rig;
  SlowNodes nodes;
};

TEST_F(SeatedAtRealRates, SaturatedPadOfA500HzShoeIsDetectedWithinTheRangeDebounce) {
  // S6: the heel pad reads 1000 N (saturated) in every sample from now on
  const int n = PeriodsUntil(rig, kFaultFrfRange, 100, [this](Inputs& in) {
    nodes.Apply(in);
    in.shoe[kLeft].frf_N[kHeel] = 1000.0F;
  });
  ASSERT_GT(n, 0) << "never detected";
  // 3 ms from the first bad sample, which comes at most one period after the onset
  EXPECT_LE(n, Periods(DefaultParams().frf_range_debounce_us) + 1);
  EXPECT_EQ(rig.tm().shoe_fault_mask, 1U);
  // phase 0's safe state: held seated (docs/safety.md), no unit off for a shoe's fault
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
  EXPECT_EQ(rig.tm().joint_off_mask, 0U);
  // and no transfer starts while he leans forward with it
  rig.scene() = LeanScene();
  rig.Run(3000, nullptr, [this](Inputs& in) {
    nodes.Apply(in);
    in.shoe[kLeft].frf_N[kHeel] = 1000.0F;
  });
  EXPECT_EQ(rig.phase(), Phase::kSitting);
}

TEST_F(SeatedAtRealRates, ASingleSaturatedSampleIsNotAFault) {
  // one saturated sample (a spike), then good ones: the debounce restarts on the good one
  int k = 0;
  rig.Run(200, nullptr, [&](Inputs& in) {
    nodes.Apply(in);
    if (k++ < 2) in.shoe[kRight].frf_N[kToe] = 1000.0F;
  });
  EXPECT_EQ(rig.tm().fault_bits, 0U);
}

TEST_F(SeatedAtRealRates, CorruptedFramesOfA500HzShoeAreACommunicationFault) {
  // B5: every frame of the right shoe fails its E2E check; no valid sample ages the last one
  uint32_t age = 0;
  const int n = PeriodsUntil(rig, kFaultCommIntegrity, 100, [&](Inputs& in) {
    nodes.Apply(in);
    const bool frame = nodes.FramePeriod();
    age += 1000;
    in.shoe[kRight].fresh = false;
    in.shoe[kRight].comm_error = frame;
    in.shoe[kRight].age_us = age;
  });
  ASSERT_GT(n, 0) << "never detected";
  // the third rejected frame: frames on periods 1, 3, 5
  EXPECT_LE(n, 2 * static_cast<int>(DefaultParams().comm_error_limit));
  // before the shoe timeout: the fault is named for what it is
  EXPECT_EQ(rig.tm().fault_bits & kFaultShoeTimeout, 0U);
  EXPECT_EQ(rig.tm().shoe_fault_mask, 2U);
}

TEST_F(SeatedAtRealRates, BadDlcFramesOfA500HzAccelerometerAreACommunicationFault) {
  // B7: every accelerometer frame has the wrong length and is rejected
  uint32_t age = 0;
  const int n = PeriodsUntil(rig, kFaultCommIntegrity, 100, [&](Inputs& in) {
    nodes.Apply(in);
    age += 1000;
    in.accel.comm_error = nodes.FramePeriod();
    in.accel.fresh = false;
    in.accel.age_us = age;
  });
  ASSERT_GT(n, 0) << "never detected";
  EXPECT_LE(n, 2 * static_cast<int>(DefaultParams().comm_error_limit));
  EXPECT_EQ(rig.tm().fault_bits & kFaultAccelTimeout, 0U);
}

TEST_F(SeatedAtRealRates, ReorderedFramesOfAPowerUnitAreACommunicationFault) {
  // B4 reorder as the bus delivers it (n1 n0 n3 n2 ...): every second frame goes back by
  // one in the alive counter and is rejected, the others are accepted, never three
  // rejections in a row; frames 2, 4, 6 of the fault are the rejected ones
  int k = 0;
  const int n = PeriodsUntil(rig, kFaultCommIntegrity, 100, [&](Inputs& in) {
    nodes.Apply(in);
    ++k;
    const bool rejected = (k % 2) == 0;
    in.power_unit[kKneeR].comm_error = rejected;
    in.power_unit[kKneeR].fresh = !rejected;
    in.power_unit[kKneeR].age_us = rejected ? 1000U : 0U;
  });
  ASSERT_GT(n, 0) << "never detected";
  EXPECT_EQ(n, 2 * static_cast<int>(DefaultParams().comm_error_limit));
  // the unit is the one at fault
  EXPECT_EQ(rig.tm().joint_fault_mask, 1U << kKneeR);
}

TEST_F(SeatedAtRealRates, IsolatedRejectedFramesAreTolerated) {
  // one rejected frame in every four (a pattern far worse than a healthy bus): at most two
  // in any window of eight frames, below comm_error_limit = 3
  int k = 0;
  rig.Run(2000, nullptr, [&](Inputs& in) {
    nodes.Apply(in);
    const bool rejected = (k++ % 4) == 0;
    in.power_unit[1].comm_error = rejected;
    in.power_unit[1].fresh = !rejected;
  });
  EXPECT_EQ(rig.tm().fault_bits, 0U);
}

TEST_F(SeatedAtRealRates, NonFiniteAccelerometerSamplesAreDetectedWithinTheMagnitudeDebounce) {
  // a 500 Hz accelerometer whose every sample is NaN
  const int n = PeriodsUntil(rig, kFaultAccelMagnitude, 1000, [this](Inputs& in) {
    nodes.Apply(in);
    in.accel.specific_force_mps2[2] = std::nanf("");
  });
  ASSERT_GT(n, 0) << "never detected";
  EXPECT_LE(n, Periods(DefaultParams().accel_magnitude_debounce_us) + 1);
}

TEST_F(SeatedAtRealRates, UnitThatStaysDisabledIsDetectedEvenWhenFramesAreLost) {
  // A5: the knee unit reports disabled although commanded enabled (seated: the knees are
  // enabled for the spring cancellation), and every second frame of it is lost
  ASSERT_TRUE(rig.last().enable[1]);
  int k = 0;
  uint32_t age = 0;
  const int n = PeriodsUntil(rig, kFaultUnitReported, 100, [&](Inputs& in) {
    nodes.Apply(in);
    const bool lost = (k++ % 2) == 1;
    age = lost ? age + 1000 : 0;
    in.power_unit[1].status.enabled = false;
    in.power_unit[1].current_A = 0.0F;
    in.power_unit[1].fresh = !lost;
    in.power_unit[1].age_us = age;
  });
  ASSERT_GT(n, 0) << "never detected";
  // 20 ms of "disabled" (the current check may see the missing torque first)
  EXPECT_LE(n, Periods(DefaultParams().unit_disabled_debounce_us) + 1);
}

TEST_F(SeatedAtRealRates, AccelerometerBiasIsFlaggedInTheStatedTimeAt500Hz) {
  // S9: 0.3 g forward bias on a 500 Hz accelerometer: a false 16.7 deg lean, the hip upright
  Scene s = rig.scene();
  s.accel_bias_mps2 = {-0.3 * 9.81, 0.0, 0.0};
  rig.scene() = s;
  const int n =
      PeriodsUntil(rig, kFaultTrunkConsistency, 8000, [this](Inputs& in) { nodes.Apply(in); });
  ASSERT_GT(n, 0);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  // the bias estimate (time constant tau in seconds, whatever the sample rate) reaches
  // 12 deg of atan(0.3) after -tau ln(1 - 12 deg / atan(0.3)), then the 500 ms debounce
  const Params p = DefaultParams();
  const double tau = p.trunk_time_constant_s;
  const double reach_s = -tau * std::log(1.0 - p.trunk_consistency_max_rad / std::atan(0.3));
  const double expected_s = reach_s + p.trunk_consistency_debounce_us * 1e-6;
  EXPECT_NEAR(n * 1e-3, expected_s, 0.05) << "analytic " << expected_s << " s";
}

TEST(TrunkFilterRate, TimeConstantIsInSecondsWhateverTheSampleRate) {
  // a sample every second 1 ms period: after tau the bias has covered 1 - 1/e of a step
  const Params p = DefaultParams();
  TrunkFilter tf;
  // aligned at rest with no offset (an alignment window of 1 kHz samples)
  const int align = static_cast<int>(std::ceil(p.trunk_align_window_s / 1e-3F)) + 1;
  for (int i = 0; i < align; ++i) tf.Update(0.0F, 0.0F, 9.81F, true, true, 1e-3F, p);
  ASSERT_TRUE(tf.primed);
  ASSERT_NEAR(tf.bias_rad, 0.0F, 1e-7F);
  const float step = 0.2F;
  const int periods = static_cast<int>(p.trunk_time_constant_s / 1e-3F);
  for (int i = 1; i <= periods; ++i) {
    tf.Update(0.0F, step, 9.81F, (i % 2) == 0, true, 1e-3F, p);
  }
  EXPECT_NEAR(tf.bias_rad, step * (1.0 - std::exp(-1.0)), 0.005 * step);
}

}  // namespace
}  // namespace halemu::fw
