// SPDX-License-Identifier: MIT
// The patient's behaviour: triggers, reaction time, bounded arms, trunk feedback.
#include <gtest/gtest.h>

#include <cmath>

#include "halemu/emu/patient.hpp"

namespace halemu::emu {
namespace {

constexpr double kDt = 1e-3;

PatientPerception At(double t, double trunk = 0.0, int phase = -1) {
  PatientPerception p;
  p.t_s = t;
  p.trunk_angle_rad = trunk;
  p.monitor.valid = phase >= 0;
  p.monitor.phase = phase;
  return p;
}

BehaviourStep Step(PatientTrigger trigger, PatientAction action) {
  BehaviourStep s;
  s.trigger = trigger;
  s.action = action;
  return s;
}

TEST(PlantPatient, PhaseTriggerActsAfterHisReactionTime) {
  PatientParams p;
  p.reaction_time_s = 0.2;
  BehaviourStep s = Step(PatientTrigger::kOnPhase, PatientAction::kUnload);
  s.phase = 2;
  s.fraction = 0.5;
  p.script = {s};
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  // the monitor shows phase 2 from t = 1.0 s
  double t = 0.0;
  for (; t < 1.0 - 1e-9; t += kDt) patient.Step(At(t, 0.0, 0), kDt);
  for (; t < 1.199 - 1e-9; t += kDt) patient.Step(At(t, 0.0, 2), kDt);
  EXPECT_EQ(patient.StartedSteps(), 0);
  for (; t < 1.2005; t += kDt) patient.Step(At(t, 0.0, 2), kDt);
  ASSERT_EQ(patient.StartedSteps(), 1);
  EXPECT_NEAR(patient.StepStartTime(0), 1.2, 1e-6);
}

TEST(PlantPatient, TimedStepsStartOnTimeAndInOrder) {
  PatientParams p;
  BehaviourStep a = Step(PatientTrigger::kAtTime, PatientAction::kHold);
  a.time_s = 0.5;
  BehaviourStep b = Step(PatientTrigger::kAfterPrevious, PatientAction::kRelax);
  b.time_s = 0.25;
  p.script = {a, b};
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  for (int k = 0; k <= 1000; ++k) patient.Step(At(k * kDt), kDt);
  EXPECT_NEAR(patient.StepStartTime(0), 0.5, 1e-9);
  EXPECT_NEAR(patient.StepStartTime(1), 0.75, 1e-9);
}

TEST(PlantPatient, ArmForcesAreBoundedPerArm) {
  PatientParams p;
  p.max_vertical_per_arm_N = 300.0;
  p.max_horizontal_per_arm_N = 150.0;
  BehaviourStep u = Step(PatientTrigger::kAtTime, PatientAction::kUnload);
  u.fraction = 1.0;
  u.duration_s = 0.1;
  BehaviourStep push = Step(PatientTrigger::kAtTime, PatientAction::kPushCopBack);
  push.force_N = 1000.0;
  p.script = {u, push};
  Patient patient(p, 2000.0, 100.0);
  patient.Reset(0.0);
  for (int k = 0; k <= 3000; ++k) patient.Step(At(k * kDt), kDt);
  EXPECT_NEAR(patient.Output().force_z_N, 600.0, 1e-6);
  EXPECT_NEAR(patient.Output().force_x_N, -300.0, 1e-6);
}

TEST(PlantPatient, UnloadRampsToTheFractionOfHisWeight) {
  PatientParams p;
  BehaviourStep u = Step(PatientTrigger::kAtTime, PatientAction::kUnload);
  u.fraction = 0.25;
  u.duration_s = 0.5;
  p.script = {u};
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  for (int k = 0; k <= 2000; ++k) patient.Step(At(k * kDt), kDt);
  EXPECT_NEAR(patient.Output().force_z_N, 200.0, 1e-6);
}

TEST(PlantPatient, TrunkFeedbackPushesTowardTheTargetAndCompensatesGravity) {
  PatientParams p;
  p.feedback_delay_s = 0.0;
  p.muscle_time_constant_s = 0.0;
  BehaviourStep lean = Step(PatientTrigger::kAtTime, PatientAction::kLeanForward);
  lean.angle_rad = 0.5;
  lean.duration_s = 1.0;
  p.script = {lean};
  Patient patient(p, 800.0, 120.0);
  patient.Reset(0.0);
  // after the ramp, trunk still at 0: kp * 0.5 - 120 sin 0.5 = 150 - 57.53 = 92.47 N m
  for (int k = 0; k <= 1500; ++k) patient.Step(At(k * kDt, 0.0), kDt);
  const double m = 300.0 * 0.5 - 120.0 * std::sin(0.5);
  EXPECT_NEAR(patient.TrunkMoment(), m, 1e-6);
  // upright, the arms realise it as a horizontal force at the shoulder 0.45 m above the hip
  EXPECT_NEAR(patient.Output().force_x_N, m / 0.45, 1e-6);
  EXPECT_NEAR(patient.Output().force_z_N, 0.0, 1e-9);
  EXPECT_EQ(patient.Output().moment_y_Nm, 0.0);
  // at the target, only the gravity feedforward (holding the leaning trunk back)
  patient.Step(At(1.501, 0.5), kDt);
  EXPECT_NEAR(patient.TrunkMoment(), -120.0 * std::sin(0.5), 1e-6);
}

TEST(PlantPatient, ReachForwardLeansButReleasesTheBars) {
  PatientParams p;
  p.muscle_time_constant_s = 0.0;
  BehaviourStep u = Step(PatientTrigger::kAtTime, PatientAction::kUnload);
  u.fraction = 0.3;
  BehaviourStep r = Step(PatientTrigger::kAtTime, PatientAction::kReachForward);
  r.time_s = 1.0;
  r.angle_rad = 0.6;
  r.duration_s = 1.0;
  p.script = {u, r};
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  for (int k = 0; k <= 900; ++k) patient.Step(At(k * kDt), kDt);
  EXPECT_NEAR(patient.Output().force_z_N, 240.0, 1e-6);
  for (int k = 901; k <= 3000; ++k) patient.Step(At(k * kDt), kDt);
  EXPECT_NEAR(patient.Output().force_z_N, 0.0, 1e-9);
  EXPECT_GT(patient.TrunkMoment(), 0.0);  // still leaning him forward
}

TEST(PlantPatient, FollowOnlyDampsTheTrunk) {
  PatientParams p;
  p.feedback_delay_s = 0.0;
  p.muscle_time_constant_s = 0.0;
  p.script = {Step(PatientTrigger::kAtTime, PatientAction::kFollow)};
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  PatientPerception moving = At(0.0, 0.3);
  moving.trunk_rate_radps = -0.5;
  patient.Step(moving, kDt);
  EXPECT_NEAR(patient.TrunkMoment(), 20.0 * 0.5, 1e-9);
  // leaning 0.3 rad, the force is perpendicular to the trunk: (cos, -sin) x M / 0.45
  EXPECT_NEAR(patient.Output().force_x_N, 10.0 * std::cos(0.3) / 0.45, 1e-9);
  EXPECT_NEAR(patient.Output().force_z_N, -10.0 * std::sin(0.3) / 0.45, 1e-9);
}

TEST(PlantPatient, HoldingALeanPushesUpAndBackOnTheBars) {
  PatientParams p;
  p.feedback_delay_s = 0.0;
  p.muscle_time_constant_s = 0.0;
  p.trunk_kd_Nms_per_rad = 0.0;
  BehaviourStep lean = Step(PatientTrigger::kAtTime, PatientAction::kLeanForward);
  lean.angle_rad = 0.6;
  lean.duration_s = 0.0;
  p.script = {lean};
  Patient patient(p, 800.0, 120.0);
  patient.Reset(0.6);
  patient.Step(At(0.0, 0.6), kDt);
  // at the target: M = -120 sin 0.6 = -67.76 N m, F = M / 0.45 (cos 0.6, -sin 0.6):
  // backward -124.2 N and upward +84.1 N (he leans on his arms)
  const double m = -120.0 * std::sin(0.6);
  EXPECT_NEAR(patient.Output().force_x_N, m * std::cos(0.6) / 0.45, 1e-9);
  EXPECT_NEAR(patient.Output().force_z_N, -m * std::sin(0.6) / 0.45, 1e-9);
  EXPECT_LT(patient.Output().force_x_N, 0.0);
  EXPECT_GT(patient.Output().force_z_N, 0.0);
}

TEST(PlantPatient, TrunkEventTriggersAfterReactionTime) {
  PatientParams p;
  p.reaction_time_s = 0.15;
  BehaviourStep s = Step(PatientTrigger::kTrunkAbove, PatientAction::kHold);
  s.trigger_angle_rad = 0.3;
  p.script = {s};
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  for (int k = 0; k <= 1000; ++k) patient.Step(At(k * kDt, k * kDt), kDt);  // 1 rad/s lean
  // crosses 0.3 at t = 0.301 (strictly above), acts 0.15 s later
  EXPECT_NEAR(patient.StepStartTime(0), 0.451, 1.5e-3);
}

TEST(PlantPatient, TrunkLoopSeesHisTrunkWithItsFeedbackDelay) {
  PatientParams p;
  p.feedback_delay_s = 0.05;
  p.muscle_time_constant_s = 0.0;
  p.trunk_kd_Nms_per_rad = 0.0;
  p.trunk_gravity_comp = 0.0;
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  // his trunk tips to 0.1 rad at t = 0.1 s; he holds 0 (kp 300)
  for (int k = 0; k <= 149; ++k) patient.Step(At(k * kDt, k >= 100 ? 0.1 : 0.0), kDt);
  EXPECT_NEAR(patient.TrunkMoment(), 0.0, 1e-12);
  patient.Step(At(0.150, 0.1), kDt);
  EXPECT_NEAR(patient.TrunkMoment(), -30.0, 1e-9);
}

TEST(PlantPatient, TrunkDampingIsIntrinsicWithoutDelayOrLag) {
  PatientParams p;
  p.feedback_delay_s = 0.2;
  p.muscle_time_constant_s = 0.5;
  p.trunk_kp_Nm_per_rad = 0.0;
  p.trunk_gravity_comp = 0.0;
  p.trunk_kd_Nms_per_rad = 40.0;
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  PatientPerception moving = At(0.0);
  moving.trunk_rate_radps = 0.5;
  patient.Step(moving, kDt);
  // -kd * rate at once, although his active loop is delayed and lagged
  EXPECT_NEAR(patient.TrunkMoment(), -20.0, 1e-9);
}

TEST(PlantPatient, BracedArmsResistSwayAroundWhereHeGrippedAndLetGoOnRelease) {
  // GIVEN a patient with a trunk left free (follow) who grips the bars at t = 0
  PatientParams p;
  p.reaction_time_s = 0.0;
  p.feedback_delay_s = 0.0;
  p.muscle_time_constant_s = 0.0;
  p.follow_kd_Nms_per_rad = 0.0;
  p.grip_stiffness_N_per_m = 2000.0;
  p.grip_damping_Ns_per_m = 300.0;
  p.grip_follow_time_constant_s = 0.0;  // fixed grip point first
  p.grip_brace_back_only = false;       // a symmetric spring first
  p.script = {Step(PatientTrigger::kAtTime, PatientAction::kFollow),
              Step(PatientTrigger::kAtTime, PatientAction::kHoldBars)};
  auto at = [](double t, double x, double vx) {
    PatientPerception q = At(t);
    q.shoulder_x_m = x;
    q.shoulder_vx_mps = vx;
    return q;
  };
  {
    Patient patient(p, 800.0, 100.0);
    patient.Reset(0.0);
    patient.Step(at(0.0, 0.10, 0.0), kDt);  // grips with his shoulders at x = 0.10 m
    // THEN his shoulders 2 cm behind, moving back at 0.1 m/s: k dx - d v = 40 + 30 N forward
    const ArmWrench& w = patient.Step(at(kDt, 0.08, -0.1), kDt);
    EXPECT_NEAR(w.force_x_N, 2000.0 * 0.02 + 300.0 * 0.1, 1e-9);
    // and bounded by what two arms can do
    EXPECT_NEAR(patient.Step(at(2 * kDt, -0.5, 0.0), kDt).force_x_N, 2.0 * p.max_horizontal_per_arm_N,
                1e-9);
  }
  {
    // WHEN the grip point follows his shoulders (tau 2 s): a held offset decays as exp(-t/tau)
    p.grip_follow_time_constant_s = 2.0;
    Patient patient(p, 800.0, 100.0);
    patient.Reset(0.0);
    patient.Step(at(0.0, 0.10, 0.0), kDt);
    double t = kDt, fx = 0.0;
    for (; t < 2.0 + 1e-9; t += kDt) fx = patient.Step(at(t, 0.08, 0.0), kDt).force_x_N;
    EXPECT_NEAR(fx, 2000.0 * 0.02 * std::exp(-2.0 / 2.0), 0.2);
    // release_bars ends the bracing: no force from the offset any more
    p.script.push_back(Step(PatientTrigger::kAtTime, PatientAction::kReleaseBars));
    p.script.back().time_s = 0.5;
    Patient released(p, 800.0, 100.0);
    released.Reset(0.0);
    released.Step(at(0.0, 0.10, 0.0), kDt);
    for (t = kDt; t < 0.6; t += kDt) fx = released.Step(at(t, 0.08, 0.0), kDt).force_x_N;
    EXPECT_DOUBLE_EQ(fx, 0.0);
  }
}

TEST(PlantPatient, BracingBackOnlyGoesWithTheSuitForwardAndHoldsHimBack) {
  // GIVEN braced arms that resist falling back only (the default)
  PatientParams p;
  p.reaction_time_s = 0.0;
  p.feedback_delay_s = 0.0;
  p.muscle_time_constant_s = 0.0;
  p.follow_kd_Nms_per_rad = 0.0;
  p.grip_follow_time_constant_s = 0.0;
  ASSERT_TRUE(p.grip_brace_back_only);
  p.script = {Step(PatientTrigger::kAtTime, PatientAction::kFollow),
              Step(PatientTrigger::kAtTime, PatientAction::kHoldBars)};
  Patient patient(p, 800.0, 100.0);
  patient.Reset(0.0);
  auto at = [](double t, double x) {
    PatientPerception q = At(t);
    q.shoulder_x_m = x;
    return q;
  };
  patient.Step(at(0.0, 0.10), kDt);
  // WHEN the suit carries his shoulders 3 cm forward THEN the bars do not hold him back
  EXPECT_DOUBLE_EQ(patient.Step(at(kDt, 0.13), kDt).force_x_N, 0.0);
  // and the grip point went with him: 1 cm back from there is resisted by k x 1 cm
  EXPECT_NEAR(patient.Step(at(2 * kDt, 0.12), kDt).force_x_N, p.grip_stiffness_N_per_m * 0.01,
              1e-9);
}

}  // namespace
}  // namespace halemu::emu
