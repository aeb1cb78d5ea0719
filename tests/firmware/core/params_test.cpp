// SPDX-License-Identifier: MIT
// Parameter validation: the defaults pass; unsafe or inconsistent sets are rejected with the
// field, element and allowed range named.
#include "halemu/fw/params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "halemu/fw/controller.hpp"

namespace halemu::fw {
namespace {

TEST(ValidateParams, DefaultsAreAccepted) {
  const ParamCheck c = ValidateParams(DefaultParams());
  EXPECT_EQ(c.status, ParamStatus::kOk) << c.field << "[" << c.index << "] = " << c.value;
}

TEST(ValidateParams, TorqueLimitAboveTheRatingNamesFieldElementAndRange) {
  Params p = DefaultParams();
  p.torque_limit_Nm[4] = 65.0F;  // right knee, rated 60 N m
  const ParamCheck c = ValidateParams(p);
  EXPECT_EQ(c.status, ParamStatus::kOutOfRange);
  EXPECT_STREQ(c.field, "torque_limit_Nm");
  EXPECT_EQ(c.index, 4);
  EXPECT_FLOAT_EQ(c.value, 65.0F);
  EXPECT_FLOAT_EQ(c.max, 60.0F);
  EXPECT_GT(c.field_number, 0U);
}

TEST(ValidateParams, IntegerFieldsAreComparedExactlyBeyondFloatPrecision) {
  // 30000001 us is one above the 30 s limit; as a float it would be 30000000 and pass
  Params p = DefaultParams();
  p.transfer_timeout_margin_us = 30000001;
  const ParamCheck c = ValidateParams(p);
  EXPECT_EQ(c.status, ParamStatus::kOutOfRange);
  EXPECT_STREQ(c.field, "transfer_timeout_margin_us");
  p.transfer_timeout_margin_us = 30000000;
  EXPECT_EQ(ValidateParams(p).status, ParamStatus::kOk);
  // 1.5 periods of an odd period, 1001 us: 1501.5, so 1501 is too short and 1502 enough
  p = DefaultParams();
  p.control_period_us = 1001;
  p.deadline_max_us = 1501;
  EXPECT_STREQ(ValidateParams(p).field, "deadline_max_us");
  p.deadline_max_us = 1502;
  EXPECT_EQ(ValidateParams(p).status, ParamStatus::kOk) << ValidateParams(p).field;
}

TEST(ValidateParams, NotANumberIsRejected) {
  Params p = DefaultParams();
  p.knee_kp_Nm_per_rad[0] = std::nanf("");
  const ParamCheck c = ValidateParams(p);
  EXPECT_EQ(c.status, ParamStatus::kOutOfRange);
  EXPECT_STREQ(c.field, "knee_kp_Nm_per_rad");
  EXPECT_EQ(c.index, 0);
}

TEST(ValidateParams, InconsistentSetsAreRejectedWithTheRangeGivenTheOtherFields) {
  struct Case {
    const char* field;
    void (*mutate)(Params&);
    ParamStatus status;
  };
  const Case cases[] = {
      // standing threshold below the standing reference: phase 2 could never be reached
      {"stand_knee_rad", [](Params& p) { p.stand_knee_rad = p.stand_knee_ref_rad + 0.02F; }, ParamStatus::kInconsistent},
      // COP reference behind the heel pad
      {"cop_ref_m", [](Params& p) { p.cop_ref_m = -0.06F; }, ParamStatus::kInconsistent},
      // the sit region reaching past the toe (reference 0.035 m, toe pads 0.18 m)
      {"sit_cop_forth_m", [](Params& p) { p.sit_cop_forth_m = 0.148F; }, ParamStatus::kInconsistent},
      // a start COP threshold at the heel: trivially true
      {"start_cop_m", [](Params& p) { p.start_cop_m = -0.04F; }, ParamStatus::kInconsistent},
      // knee reference faster than half the supervisor's speed limit
      {"knee_ref_speed_max_rad_s", [](Params& p) { p.knee_ref_speed_max_rad_s = 2.0F; },
       ParamStatus::kInconsistent},
      // pads out of order
      {"pad_x_m", [](Params& p) { p.pad_x_m[2] = 0.14F; }, ParamStatus::kInconsistent},
      // unit timeout shorter than two periods
      {"unit_timeout_us", [](Params& p) { p.unit_timeout_us = 1000; }, ParamStatus::kOutOfRange},
      {"start_frf_N_per_kg", [](Params& p) { p.start_frf_N_per_kg = 0.5F; },
       ParamStatus::kOutOfRange},
      {"start_debounce_us", [](Params& p) { p.start_debounce_us = 10000; }, ParamStatus::kOutOfRange},
      {"pot_scale_rad_per_count", [](Params& p) { p.pot_scale_rad_per_count[1] = 0.0F; },
       ParamStatus::kOutOfRange},
      {"gravity_compensation_fraction", [](Params& p) { p.gravity_compensation_fraction = 2.0F; },
       ParamStatus::kOutOfRange},
      // trunk alignment: a window too short to see rest, or longer than a second
      {"trunk_align_window_s", [](Params& p) { p.trunk_align_window_s = 0.01F; },
       ParamStatus::kOutOfRange},
      {"trunk_align_window_s", [](Params& p) { p.trunk_align_window_s = 1.5F; },
       ParamStatus::kOutOfRange},
      // a spread at rest wider than the consistency limit: "at rest" would admit a wrong prime
      {"trunk_align_spread_max_rad",
       [](Params& p) { p.trunk_align_spread_max_rad = p.trunk_consistency_max_rad + 0.01F; },
       ParamStatus::kInconsistent},
      {"trunk_align_pots_spread_max_rad", [](Params& p) { p.trunk_align_pots_spread_max_rad = 0.5F; },
       ParamStatus::kOutOfRange},
      // a timeout that leaves no time for a window after the start
      {"trunk_align_timeout_s",
       [](Params& p) { p.trunk_align_timeout_s = p.trunk_align_window_s + 0.4F; },
       ParamStatus::kInconsistent},
      {"trunk_align_timeout_s", [](Params& p) { p.trunk_align_timeout_s = 61.0F; },
       ParamStatus::kInconsistent},
  };
  for (const Case& k : cases) {
    Params p = DefaultParams();
    k.mutate(p);
    const ParamCheck c = ValidateParams(p);
    EXPECT_EQ(c.status, k.status) << k.field;
    EXPECT_STREQ(c.field, k.field);
    // the offending value lies outside the reported range
    EXPECT_TRUE(!(c.value >= c.min && c.value <= c.max)) << k.field;
  }
}

TEST(ValidateParams, InvalidSetNeverEnablesAPowerUnit) {
  Params p = DefaultParams();
  p.hip_kp_Nm_per_rad[1] = -5.0F;
  State s;
  const ParamCheck c = Init(p, &s);
  ASSERT_EQ(c.status, ParamStatus::kOutOfRange);
  EXPECT_STREQ(c.field, "hip_kp_Nm_per_rad");
  Inputs in;
  for (int i = 0; i < 100; ++i) {
    in.t_us = 1000ULL * static_cast<uint64_t>(i + 1);
    const Outputs out = Step(p, in, &s);
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_FALSE(out.enable[j]);
      EXPECT_EQ(out.torque_cmd_Nm[j], 0.0F);
    }
    EXPECT_NE(out.telemetry.fault_bits & kFaultParams, 0U);
    EXPECT_EQ(out.telemetry.params_invalid_field, c.field_number);
  }
}

TEST(ValidateParams, RandomPerturbationsNeverPassWithALimitAboveTheHardware) {
  // fuzz the limits and gains: whatever is accepted respects the ratings and the ordering
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> scale(0.0F, 3.0F);
  int accepted = 0;
  for (int i = 0; i < 2000; ++i) {
    Params p = DefaultParams();
    for (auto& t : p.torque_limit_Nm) t *= scale(rng);
    const float rate_scale = scale(rng);
    for (auto& r : p.torque_rate_limit_Nm_per_s) r *= rate_scale;
    p.knee_ref_speed_max_rad_s *= scale(rng);
    p.stand_knee_rad *= scale(rng);
    p.cop_ref_m *= scale(rng);
    if (ValidateParams(p).status != ParamStatus::kOk) continue;
    ++accepted;
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_LE(p.torque_limit_Nm[j], kPowerUnitRatingNm[j % 3]);
    }
    for (float r : p.torque_rate_limit_Nm_per_s) ASSERT_LE(r, 1000.0F);
    ASSERT_LE(p.knee_ref_speed_max_rad_s, 0.5F * p.joint_speed_limit_rad_s);
    ASSERT_GT(p.stand_knee_rad, p.stand_knee_ref_rad);
  }
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace halemu::fw
