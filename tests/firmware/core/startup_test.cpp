// SPDX-License-Identifier: MIT
// Start-up on a real bus: the first period can pass before any node has answered.
#include <gtest/gtest.h>

#include <cmath>

#include "halemu/fw/controller.hpp"

namespace halemu::fw {
namespace {

uint16_t Counts(float theta_rad) {
  return static_cast<uint16_t>(std::lround(2048.0F + theta_rad / 1.4490e-3F));
}

TEST(Startup, FirstSamplesAfterAnEmptyPeriodAreNotReadAsASpeed) {
  // GIVEN a seated wearer whose nodes answer only from the second period on
  const Params p = DefaultParams();
  State s{};
  ASSERT_EQ(Init(p, &s).status, ParamStatus::kOk);
  const float seated[3] = {1.34F, 1.58F, 0.24F};  // hip, knee, ankle (rad)
  uint32_t faults = 0;
  for (uint32_t k = 0; k < 50; ++k) {
    Inputs in{};
    in.t_us = uint64_t{k} * p.control_period_us;
    in.estop = false;
    for (int j = 0; j < kNumJoints; ++j) {
      in.power_unit[j].pot_counts = Counts(seated[j % 3]);
      in.power_unit[j].fresh = k > 0;
      in.power_unit[j].age_us = k > 0 ? 0 : p.control_period_us;
      in.power_unit[j].status.enabled = false;
    }
    for (int side = 0; side < kNumSides; ++side) {
      in.shoe[side].frf_N = {20.0F, 10.0F, 5.0F};
      in.shoe[side].airbag_kg = 3.6F;
      in.shoe[side].fresh = k > 0;
      in.shoe[side].age_us = k > 0 ? 0 : p.control_period_us;
    }
    in.accel.fresh = k > 0;
    in.accel.age_us = k > 0 ? 0 : p.control_period_us;
    faults |= Step(p, in, &s).telemetry.fault_bits;
  }
  // THEN the jump from "no angle yet" to the first real angle is not a joint speed
  EXPECT_EQ(faults & kFaultJointSpeed, 0U);
}

}  // namespace
}  // namespace halemu::fw
