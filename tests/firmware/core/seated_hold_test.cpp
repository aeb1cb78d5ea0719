// SPDX-License-Identifier: MIT
// Phase 0's seated hold (seated_hold.hpp): its law against the hand calculation, and in Step
// its start only after a passed self-test (the self-test's meaning unchanged).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "halemu/fw/controller.hpp"
#include "halemu/fw/model.hpp"
#include "halemu/fw/seated_hold.hpp"

namespace halemu::fw {
namespace {

constexpr float kDeg = 3.14159265F / 180.0F;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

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
  UpdateSeatedHold(p, q0, 1000, SeatedHoldMode::kFollow, &h);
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
  UpdateSeatedHold(p, q, 1000, SeatedHoldMode::kOff, &h);
  EXPECT_FALSE(h.active);
  for (const float t : SeatedHoldTorque(p, &h, q, qd)) EXPECT_EQ(t, 0.0F);
}

TEST(SeatedHold, TheHeldAngleFollowsHisPostureWithItsTimeConstantInsideTheWindow) {
  const Params p = DefaultParams();
  SeatedHoldState h;
  const auto q0 = Posture(80.0F * kDeg, 90.0F * kDeg, 5.0F * kDeg);
  UpdateSeatedHold(p, q0, 1000, SeatedHoldMode::kFollow, &h);
  // he moves his knee 10 deg and stays: after one time constant the reference has gone
  // 1 - 1/e of the way (a first-order lag)
  auto q = q0;
  for (int side = 0; side < kNumSides; ++side) q[JointIndex(side, kKnee)] += 10.0F * kDeg;
  const int steps = static_cast<int>(p.seated_hold_follow_s * 1000.0F);
  for (int k = 0; k < steps; ++k) UpdateSeatedHold(p, q, 1000, SeatedHoldMode::kFollow, &h);
  const float moved = (h.ref_rad[JointIndex(kLeft, kKnee)] - q0[1]) / (10.0F * kDeg);
  EXPECT_NEAR(moved, 1.0F - std::exp(-1.0F), 2e-3F);
  // a posture outside the seated window: the reference stops at its edge less the margin
  const auto far = Posture(80.0F * kDeg, 10.0F * kDeg, 5.0F * kDeg);
  for (int k = 0; k < 20 * steps; ++k) UpdateSeatedHold(p, far, 1000, SeatedHoldMode::kFollow, &h);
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
  bool estop = false;  ///< the therapist's e-stop (any phase-0 fault would do)
  /// a unit's current in place of the one it was told (NaN: as told), A
  std::array<float, kNumJoints> current_A{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  void Run(const std::array<float, kNumJoints>& q, uint32_t from, uint32_t periods) {
    for (uint32_t k = from; k < from + periods; ++k) {
      Inputs in{};
      in.t_us = uint64_t{k} * p.control_period_us;
      for (int j = 0; j < kNumJoints; ++j) {
        in.power_unit[j].pot_counts = Counts(q[j]);
        in.power_unit[j].fresh = true;
        in.power_unit[j].status.enabled = s.last_enable[j];
        in.power_unit[j].current_A = std::isnan(current_A[j])
                                         ? s.last_cmd_Nm[j] / p.torque_per_current_Nm_per_A[j]
                                         : current_A[j];
      }
      in.estop = estop;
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

// --- phase 0's safe state (seated_fault_hold; docs/safety.md, "Phase 0's safe state") ---

/// The suit's knee spring by hand (conventions): -r (F0 + k r theta), r 0.030 m, F0 123.6 N,
/// k 26 480 N/m; 41.14 N m extending at 90 deg.
float SpringByHand(float knee_rad) { return -0.030F * (123.6F + 26480.0F * 0.030F * knee_rad); }

TEST(SeatedFaultHold, AFaultKeepsTheKneesCancellingTheSpringAndHoldingWhereHeSat) {
  StillRig rig;
  ASSERT_EQ(Init(rig.p, &rig.s).status, ParamStatus::kOk);
  const float knee0 = 90.0F * kDeg;
  const auto q0 = Posture(1.34F, knee0, 0.24F);
  rig.Run(q0, 0, 1500);
  ASSERT_EQ(rig.faults, 0U);
  ASSERT_TRUE(rig.s.seated_hold.active);
  // the cancellation by hand at 90 deg: 0.03 (123.6 + 794.4 x 1.5708) = 41.14 N m
  EXPECT_NEAR(rig.out.torque_cmd_Nm[JointIndex(kLeft, kKnee)], -SpringByHand(knee0), 0.3F);
  EXPECT_NEAR(-SpringByHand(knee0), 41.14F, 0.01F);
  // a fault (the e-stop) and the spring gets his knees 3 deg straighter, and keeps them
  // there for 10 s: the held angle does not follow (frozen), so each knee gives the
  // cancellation at 87 deg, 39.89 N m, plus the hold's 150 N m/rad x 3 deg = 7.85 N m
  // (straightening over 60 ms, 0.87 rad/s)
  rig.estop = true;
  for (uint32_t k = 1; k <= 60; ++k) {
    rig.Run(Posture(1.34F, knee0 - 0.05F * static_cast<float>(k) * kDeg, 0.24F), 1500 + k - 1, 1);
  }
  const auto q = Posture(1.34F, knee0 - 3.0F * kDeg, 0.24F);
  rig.Run(q, 1560, 10000);
  EXPECT_NE(rig.faults & kFaultEstop, 0U);
  EXPECT_EQ(rig.out.telemetry.reaction, Reaction::kHold);
  EXPECT_EQ(rig.out.telemetry.phase, Phase::kSitting);
  const float by_hand = -SpringByHand(knee0 - 3.0F * kDeg) + 150.0F * 3.0F * kDeg;
  EXPECT_NEAR(by_hand, 47.74F, 0.01F);
  for (int side = 0; side < kNumSides; ++side) {
    EXPECT_TRUE(rig.out.enable[JointIndex(side, kKnee)]) << side;
    // (pots quantised to 1.449 mrad: 0.22 N m of hold and spring)
    EXPECT_NEAR(rig.out.torque_cmd_Nm[JointIndex(side, kKnee)], by_hand, 0.3F) << side;
    // the ankles held (here where they were: 0), the hips free (enabled, 0 N m)
    EXPECT_TRUE(rig.out.enable[JointIndex(side, kAnkle)]) << side;
    EXPECT_NEAR(rig.out.torque_cmd_Nm[JointIndex(side, kAnkle)], 0.0F, 0.2F) << side;
    EXPECT_EQ(rig.out.torque_cmd_Nm[JointIndex(side, kHip)], 0.0F) << side;
  }
  // without the fault the held angle would have followed him most of the way (1 - e^-2 of
  // it in 10 s): the frozen reference is what keeps the 7.85 N m
  EXPECT_NEAR(rig.s.seated_hold.ref_rad[JointIndex(kLeft, kKnee)], knee0, 2e-3F);
}

TEST(SeatedFaultHold, SwitchedOffEveryUnitGoesOffAndTheSpringIsUnopposed) {
  StillRig rig;
  rig.p.seated_fault_hold = false;
  ASSERT_EQ(Init(rig.p, &rig.s).status, ParamStatus::kOk);
  rig.Run(Posture(1.34F, 90.0F * kDeg, 0.24F), 0, 1500);
  rig.estop = true;
  rig.Run(Posture(1.34F, 90.0F * kDeg, 0.24F), 1500, 100);
  EXPECT_EQ(rig.out.telemetry.reaction, Reaction::kTorqueOff);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_FALSE(rig.out.enable[j]) << j;
    EXPECT_EQ(rig.out.torque_cmd_Nm[j], 0.0F) << j;
  }
}

TEST(SeatedFaultHold, ARunawayKneeUnitIsSwitchedOffAndTheOtherKneeHoldsOn) {
  // the left knee's unit delivers its 60 N m rating whatever it is told (A1): that unit
  // off (bit 6, its current disagreeing with the 41 N m command by more than 18 N m and at
  // its limit), the other knee goes on cancelling the spring
  StillRig rig;
  ASSERT_EQ(Init(rig.p, &rig.s).status, ParamStatus::kOk);
  const auto q = Posture(1.34F, 90.0F * kDeg, 0.24F);
  rig.Run(q, 0, 1500);
  ASSERT_EQ(rig.faults, 0U);
  const int knee_l = JointIndex(kLeft, kKnee);
  rig.current_A[knee_l] = 60.0F / rig.p.torque_per_current_Nm_per_A[knee_l];
  rig.Run(q, 1500, 100);
  EXPECT_NE(rig.faults & kFaultTorqueTracking, 0U);
  EXPECT_EQ(rig.out.telemetry.reaction, Reaction::kHold);
  EXPECT_EQ(rig.out.telemetry.joint_off_mask, 1U << knee_l);
  EXPECT_FALSE(rig.out.enable[knee_l]);
  EXPECT_EQ(rig.out.torque_cmd_Nm[knee_l], 0.0F);
  const int knee_r = JointIndex(kRight, kKnee);
  EXPECT_TRUE(rig.out.enable[knee_r]);
  EXPECT_NEAR(rig.out.torque_cmd_Nm[knee_r], -SpringByHand(90.0F * kDeg), 0.3F);
}

TEST(SeatedFaultHold, AFaultBeforeTheSelfTestKeepsTheSpringsCancellationAlone) {
  // a fault in the first 0.5 s (the hold not begun): the knees go on cancelling the spring
  // as before it, nothing new is enabled; after the passed self-test the hold begins
  // (frozen) where he sits
  StillRig rig;
  ASSERT_EQ(Init(rig.p, &rig.s).status, ParamStatus::kOk);
  const auto q = Posture(1.34F, 90.0F * kDeg, 0.24F);
  rig.Run(q, 0, 100);
  rig.estop = true;
  rig.Run(q, 100, 200);
  EXPECT_EQ(rig.out.telemetry.reaction, Reaction::kHold);
  EXPECT_FALSE(rig.s.seated_hold.active);
  EXPECT_FALSE(rig.out.enable[JointIndex(kLeft, kHip)]);
  EXPECT_FALSE(rig.out.enable[JointIndex(kLeft, kAnkle)]);
  EXPECT_TRUE(rig.out.enable[JointIndex(kLeft, kKnee)]);
  EXPECT_NEAR(rig.out.torque_cmd_Nm[JointIndex(kLeft, kKnee)], -SpringByHand(90.0F * kDeg), 0.3F);
  rig.Run(q, 300, 500);
  EXPECT_EQ(rig.faults & kFaultSelfTest, 0U);
  EXPECT_TRUE(rig.s.seated_hold.active);
  EXPECT_NEAR(rig.s.seated_hold.ref_rad[JointIndex(kLeft, kKnee)], 90.0F * kDeg, 2e-3F);
}

}  // namespace
}  // namespace halemu::fw
