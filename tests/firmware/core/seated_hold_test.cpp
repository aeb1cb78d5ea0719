// SPDX-License-Identifier: MIT
// Phase 0's seated hold (seated_hold.hpp): its law against the hand calculation, and in Step
// its start only after a passed self-test (the self-test's meaning unchanged).
#include <gtest/gtest.h>

#include <cmath>

#include "halemu/fw/controller.hpp"
#include "halemu/fw/model.hpp"
#include "halemu/fw/seated_hold.hpp"

namespace halemu::fw {
namespace {

constexpr float kDeg = 3.14159265F / 180.0F;

std::array<float, kNumJoints> Posture(float hip, float knee, float ankle) {
  std::array<float, kNumJoints> q{};
  for (int side = 0; side < kNumSides; ++side) {
    q[JointIndex(side, kHip)] = hip;
    q[JointIndex(side, kKnee)] = knee;
    q[JointIndex(side, kAnkle)] = ankle;
  }
  return q;
}

TEST(SeatedHold, TorqueIsTheBoundedPdAboutTheAngleItStartedAt) {
  const Params p = DefaultParams();
  SeatedHoldState h;
  const auto q0 = Posture(80.0F * kDeg, 90.0F * kDeg, 5.0F * kDeg);
  UpdateSeatedHold(p, q0, 1000, true, &h);
  ASSERT_TRUE(h.active);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_FLOAT_EQ(h.ref_rad[j], q0[j]);
  // the knee 3 deg extended moving at -0.2 rad/s: 150 x 0.0524 + 6 x 0.2 = 9.05 N m
  auto q = q0;
  std::array<float, kNumJoints> qd{};
  q[JointIndex(kLeft, kKnee)] -= 3.0F * kDeg;
  qd[JointIndex(kLeft, kKnee)] = -0.2F;
  // the ankle 20 deg forward: 60 x 0.349 = 20.9 N m, bounded at 10
  q[JointIndex(kRight, kAnkle)] += 20.0F * kDeg;
  const auto tau = SeatedHoldTorque(p, &h, q, qd);
  EXPECT_NEAR(tau[JointIndex(kLeft, kKnee)], 150.0F * 3.0F * kDeg + 6.0F * 0.2F, 1e-3F);
  EXPECT_NEAR(tau[JointIndex(kRight, kAnkle)], -10.0F, 1e-6F);
  EXPECT_NEAR(tau[JointIndex(kLeft, kAnkle)], 0.0F, 1e-6F);
  EXPECT_EQ(h.last_tau_Nm[JointIndex(kLeft, kKnee)], tau[JointIndex(kLeft, kKnee)]);
  // not allowed: no hold, no torque
  UpdateSeatedHold(p, q, 1000, false, &h);
  EXPECT_FALSE(h.active);
  for (const float t : SeatedHoldTorque(p, &h, q, qd)) EXPECT_EQ(t, 0.0F);
}

TEST(SeatedHold, TheHeldAngleFollowsHisPostureWithItsTimeConstantInsideTheWindow) {
  const Params p = DefaultParams();
  SeatedHoldState h;
  const auto q0 = Posture(80.0F * kDeg, 90.0F * kDeg, 5.0F * kDeg);
  UpdateSeatedHold(p, q0, 1000, true, &h);
  // he moves his knee 10 deg and stays: after one time constant the reference has gone
  // 1 - 1/e of the way (a first-order lag)
  auto q = q0;
  for (int side = 0; side < kNumSides; ++side) q[JointIndex(side, kKnee)] += 10.0F * kDeg;
  const int steps = static_cast<int>(p.seated_hold_follow_s * 1000.0F);
  for (int k = 0; k < steps; ++k) UpdateSeatedHold(p, q, 1000, true, &h);
  const float moved = (h.ref_rad[JointIndex(kLeft, kKnee)] - q0[1]) / (10.0F * kDeg);
  EXPECT_NEAR(moved, 1.0F - std::exp(-1.0F), 2e-3F);
  // a posture outside the seated window: the reference stops at its edge less the margin
  const auto far = Posture(80.0F * kDeg, 10.0F * kDeg, 5.0F * kDeg);
  for (int k = 0; k < 20 * steps; ++k) UpdateSeatedHold(p, far, 1000, true, &h);
  EXPECT_NEAR(h.ref_rad[JointIndex(kLeft, kKnee)],
              p.seated_min_rad[kKnee] + p.seated_hold_window_margin_rad, 1e-3F);
  // (within 1 mrad: a float step of alpha x 0.3 mrad is below the reference's resolution)
}

uint16_t Counts(float theta_rad) {
  return static_cast<uint16_t>(std::lround(2048.0F + theta_rad / 1.4490e-3F));
}

/// Step's outputs over `periods` for a wearer sitting still at `q` (hip, knee, ankle).
struct StillRig {
  Params p = DefaultParams();
  State s{};
  Outputs out{};
  uint32_t faults = 0;
  void Run(const std::array<float, kNumJoints>& q, uint32_t from, uint32_t periods) {
    for (uint32_t k = from; k < from + periods; ++k) {
      Inputs in{};
      in.t_us = uint64_t{k} * p.control_period_us;
      for (int j = 0; j < kNumJoints; ++j) {
        in.power_unit[j].pot_counts = Counts(q[j]);
        in.power_unit[j].fresh = true;
        in.power_unit[j].status.enabled = s.last_enable[j];
        in.power_unit[j].current_A = s.last_cmd_Nm[j] / p.torque_per_current_Nm_per_A[j];
      }
      for (int side = 0; side < kNumSides; ++side) {
        in.shoe[side].frf_N = {20.0F, 10.0F, 5.0F};
        in.shoe[side].airbag_kg = 3.6F;
        in.shoe[side].fresh = true;
      }
      in.accel.fresh = true;
      in.accel.specific_force_mps2 = {0.0F, 0.0F, 9.81F};
      out = Step(p, in, &s);
      faults |= out.telemetry.fault_bits;
    }
  }
};

TEST(SeatedHold, StartsOnlyOnceTheSelfTestHasPassedAndHoldsWhereHeSat) {
  StillRig rig;
  ASSERT_EQ(Init(rig.p, &rig.s).status, ParamStatus::kOk);
  const auto q = Posture(1.34F, 1.58F, 0.24F);
  const uint32_t test_periods = rig.p.self_test_us / rig.p.control_period_us;
  rig.Run(q, 0, test_periods - 10);
  // during the self-test: the knee spring's cancellation alone, hips and ankles off
  EXPECT_FALSE(rig.s.seated_hold.active);
  EXPECT_FALSE(rig.out.enable[JointIndex(kLeft, kHip)]);
  EXPECT_FALSE(rig.out.enable[JointIndex(kLeft, kAnkle)]);
  EXPECT_TRUE(rig.out.enable[JointIndex(kLeft, kKnee)]);
  rig.Run(q, test_periods - 10, 500);
  ASSERT_EQ(rig.faults, 0U);
  EXPECT_TRUE(rig.s.seated_hold.active);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_TRUE(rig.out.enable[j]) << j;
  // he sits still where it started: the knee's command is the spring's cancellation
  const float spring = -KneeSpringTorque(rig.p, q[1]);
  EXPECT_NEAR(rig.out.torque_cmd_Nm[JointIndex(kLeft, kKnee)], spring, 0.3F);
}

TEST(SeatedHold, AFailedSelfTestHoldsNothing) {
  // a knee outside the seated window at the self-test: its fault, torque off, no hold
  StillRig rig;
  ASSERT_EQ(Init(rig.p, &rig.s).status, ParamStatus::kOk);
  const auto q = Posture(1.34F, 0.5F, 0.24F);
  rig.Run(q, 0, rig.p.self_test_us / rig.p.control_period_us + 100);
  EXPECT_NE(rig.faults & kFaultSelfTest, 0U);
  EXPECT_FALSE(rig.s.seated_hold.active);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_FALSE(rig.out.enable[j]) << j;
}

TEST(SeatedHold, SwitchedOffPhaseZeroIsTheSpringsCancellationAlone) {
  StillRig rig;
  rig.p.seated_hold = false;
  ASSERT_EQ(Init(rig.p, &rig.s).status, ParamStatus::kOk);
  rig.Run(Posture(1.34F, 1.58F, 0.24F), 0, rig.p.self_test_us / rig.p.control_period_us + 100);
  EXPECT_FALSE(rig.s.seated_hold.active);
  EXPECT_FALSE(rig.out.enable[JointIndex(kLeft, kHip)]);
  EXPECT_TRUE(rig.out.enable[JointIndex(kLeft, kKnee)]);
}

}  // namespace
}  // namespace halemu::fw
