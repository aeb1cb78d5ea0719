// SPDX-License-Identifier: MIT
// The feedback patient (patient.model: feedback) on hand-made perceptions: his sensory
// delay, his per-arm strength, the monitor channel, waiting and retrying when the suit does
// not start, the startle grip, one hand off the bar. Expected values from the model's
// equations (docs/patient.md), not from recorded runs.
#include <gtest/gtest.h>

#include <cmath>

#include "halemu/emu/patient_feedback.hpp"

namespace halemu::emu {
namespace {

constexpr double kDt = 1e-3;

/// A quiet patient: no perceptual noise, no belief error, no muscle lag.
PatientParams Quiet() {
  PatientParams p;
  p.model = PatientModel::kFeedback;
  p.muscle_time_constant_s = 0.0;
  FeedbackPatientParams& f = p.feedback;
  f.trunk_noise_rad = f.trunk_rate_noise_radps = 0.0;
  f.shoulder_noise_m = f.shoulder_speed_noise_mps = f.load_noise_N = f.cop_read_noise_m = 0.0;
  f.feet_belief_sd_m = f.feet_belief_drift_m_per_sqrt_s = 0.0;
  return p;
}

PatientBody Body() {
  PatientBody b;
  b.weight_N = 800.0;
  b.com_height_standing_m = 1.0;
  b.shoulder_height_standing_m = 1.4;
  b.shoulder_height_seated_m = 0.9;
  return b;
}

/// Standing quietly: shoulders at x, at standing height, no seat load.
PatientPerception Standing(double t, double x = 0.04 * 1.4) {
  PatientPerception p;
  p.t_s = t;
  p.shoulder_x_m = x;
  p.shoulder_z_m = 1.4;
  return p;
}

PatientPerception Seated(double t) {
  PatientPerception p;
  p.t_s = t;
  p.shoulder_x_m = -0.30;
  p.shoulder_z_m = 0.9;
  p.seat_force_N = 600.0;
  return p;
}

TEST(FeedbackPatient, StandingHeFeelsADisplacementOnlyAfterHisProprioceptiveDelay) {
  PatientParams p = Quiet();
  p.feedback.proprioceptive_delay_s = 0.10;
  p.feedback.vestibular_weight = 0.0;  // body lean from the arms' sense alone
  FeedbackPatient fp(p, Body());
  fp.Reset(0.0, true, 1);
  const double x0 = 0.04 / 1.0 * 1.4;  // where his lean equals the reference (com 4 cm ahead)
  double t = 0.0;
  for (; t < 0.5; t += kDt) fp.Step(Standing(t, x0), kDt);
  EXPECT_NEAR(fp.Output().force_x_N, 0.0, 1e-9);
  // shoulders 5 cm further forward from now on: nothing for 0.1 s, then a push back of
  // kp (dx / h_sh) / h_sh with kp = share 1.3 m g h
  for (; t < 0.59; t += kDt) fp.Step(Standing(t, x0 + 0.05), kDt);
  EXPECT_NEAR(fp.Output().force_x_N, 0.0, 1e-9);
  for (; t < 0.65; t += kDt) fp.Step(Standing(t, x0 + 0.05), kDt);
  const double kp = 0.25 * 1.3 * 800.0 * 1.0;
  EXPECT_NEAR(fp.Output().force_x_N, -kp * (0.05 / 1.4) / 1.4, 1e-6);
}

TEST(FeedbackPatient, EachArmIsBoundedByItsOwnStrengthAndTheHandsSumToTheWrench) {
  PatientParams p = Quiet();
  p.feedback.max_push_per_arm_N = 40.0;
  FeedbackPatient fp(p, Body());
  fp.Reset(0.0, true, 1);
  for (double t = 0.0; t < 1.0; t += kDt) fp.Step(Standing(t, 2.0), kDt);  // far forward
  EXPECT_NEAR(fp.Hands()[0].force_x_N, -40.0, 1e-9);
  EXPECT_NEAR(fp.Hands()[1].force_x_N, -40.0, 1e-9);
  EXPECT_NEAR(fp.Output().force_x_N, fp.Hands()[0].force_x_N + fp.Hands()[1].force_x_N, 1e-12);
  EXPECT_NEAR(fp.Output().force_z_N, fp.Hands()[0].force_z_N + fp.Hands()[1].force_z_N, 1e-12);
  EXPECT_NEAR(fp.Output().force_z_N, 0.10 * 800.0, 1e-6);  // light hands standing
}

TEST(FeedbackPatient, TheDisplayedCopMovesHisHandsOnlyWithTheMonitorOn) {
  for (const bool monitor : {false, true}) {
    PatientParams p = Quiet();
    p.feedback.monitor = monitor;
    FeedbackPatient fp(p, Body());
    fp.Reset(0.0, true, 1);
    double t = 0.0;
    const double x0 = 0.04 * 1.4;
    for (; t < 2.0; t += kDt) {
      PatientPerception s = Standing(t, x0);
      s.monitor.valid = true;
      s.monitor.phase = 2;
      s.monitor.x_cop_m = 0.12;  // the display says he is well forward (8 cm past his target)
      fp.Step(s, kDt);
    }
    if (monitor) {
      // channels weighted (0.8 arms, 0.2 trunk, 0.6 display): lean = (0.8 x 0.04 + 0.6 x
      // 0.12) / 1.6; push = kp (0.04 - lean) / h_sh, kp = 0.25 x 1.3 x m g h
      const double lean = (0.8 * 0.04 + 0.6 * 0.12) / 1.6;
      EXPECT_NEAR(fp.Output().force_x_N, 0.25 * 1.3 * 800.0 * (0.04 - lean) / 1.4, 1e-6)
          << "watching, he pushes himself back";
    } else {
      // the same without the display's channel: lean = 0.8 x 0.04 / 1.0 (a slight pull)
      EXPECT_NEAR(fp.Output().force_x_N, 0.25 * 1.3 * 800.0 * (0.04 - 0.8 * 0.04) / 1.4, 1e-6)
          << "no monitor: nothing tells him";
    }
  }
}

TEST(FeedbackPatient, IfTheSuitDoesNotStartHeWaitsAndTriesAgainThenGivesUp) {
  PatientParams p = Quiet();
  Intention stand;
  stand.kind = IntentKind::kStandUp;
  stand.time_s = 1.0;
  p.feedback.intentions = {stand};
  p.feedback.rise_patience_s = 2.0;
  p.feedback.retry_wait_s = 1.0;
  p.feedback.max_attempts = 2;
  FeedbackPatient fp(p, Body());
  fp.Reset(0.0, false, 1);
  double t = 0.0;
  for (; t < 1.5; t += kDt) fp.Step(Seated(t), kDt);
  EXPECT_EQ(fp.CurrentMode(), FeedbackPatient::Mode::kConveyStand);
  EXPECT_GT(fp.Output().force_z_N, 0.0);  // weight onto his feet through his arms
  for (; t < 3.5; t += kDt) fp.Step(Seated(t), kDt);  // 2.5 s conveying: past his patience
  EXPECT_EQ(fp.CurrentMode(), FeedbackPatient::Mode::kRetryWait);
  for (; t < 4.2; t += kDt) fp.Step(Seated(t), kDt);
  EXPECT_EQ(fp.CurrentMode(), FeedbackPatient::Mode::kConveyStand);
  EXPECT_EQ(fp.Attempts(), 2);
  for (; t < 8.0; t += kDt) fp.Step(Seated(t), kDt);
  EXPECT_EQ(fp.CurrentMode(), FeedbackPatient::Mode::kSeated);  // gave up
  EXPECT_TRUE(std::isnan(fp.IntentionDone(0)));  // never achieved
  EXPECT_NEAR(fp.Output().force_z_N, 0.0, 1e-9);  // and he lets go of the weight shift
}

TEST(FeedbackPatient, SomethingUnexpectedMakesHimGripAfterHisReactionTime) {
  PatientParams p = Quiet();
  p.reaction_time_s = 0.2;
  FeedbackPatient fp(p, Body());
  fp.Reset(0.0, false, 1);
  double t = 0.0;
  for (; t < 1.0; t += kDt) fp.Step(Seated(t), kDt);
  EXPECT_FALSE(fp.Gripping());
  // his trunk suddenly pitches at 2 rad/s (felt after the delay, gripped 0.2 s later)
  const double onset = t;
  double gripped_at = -1.0;
  for (; t < 2.0; t += kDt) {
    PatientPerception s = Seated(t);
    s.trunk_rate_radps = 2.0;
    fp.Step(s, kDt);
    if (fp.Gripping() && gripped_at < 0.0) gripped_at = t;
  }
  ASSERT_GT(gripped_at, 0.0);
  EXPECT_GE(gripped_at - onset, 0.10 + 0.2 - 1.5e-3);
  EXPECT_LE(gripped_at - onset, 0.15 + 0.2 + 1.5e-3);
}

TEST(FeedbackPatient, ReachingForwardHeTakesOneHandOffHisBar) {
  PatientParams p = Quiet();
  Intention reach;
  reach.kind = IntentKind::kReachForward;
  reach.time_s = 0.5;
  reach.hand = 1;
  reach.duration_s = 2.0;
  reach.distance_m = 0.3;
  p.feedback.intentions = {reach};
  FeedbackPatient fp(p, Body());
  fp.Reset(0.0, false, 1);
  double t = 0.0;
  for (; t < 1.5; t += kDt) fp.Step(Seated(t), kDt);
  EXPECT_FALSE(fp.Hands()[1].on_bar);
  EXPECT_EQ(fp.Hands()[1].force_x_N, 0.0);
  EXPECT_TRUE(fp.Hands()[0].on_bar);
  EXPECT_EQ(fp.CurrentMode(), FeedbackPatient::Mode::kSeated);  // no transfer conveyed
  EXPECT_NEAR(fp.Output().force_x_N, fp.Hands()[0].force_x_N, 1e-12);
  for (; t < 3.0; t += kDt) fp.Step(Seated(t), kDt);
  EXPECT_TRUE(fp.Hands()[1].on_bar);
  EXPECT_FALSE(std::isnan(fp.IntentionDone(0)));
}

TEST(FeedbackPatient, SameSeedSameNoiseOtherSeedOtherBelief) {
  PatientParams p;
  p.model = PatientModel::kFeedback;
  FeedbackPatient a(p, Body()), b(p, Body()), c(p, Body());
  a.Reset(0.0, true, 7);
  b.Reset(0.0, true, 7);
  c.Reset(0.0, true, 8);
  EXPECT_EQ(a.FeetBeliefError(), b.FeetBeliefError());
  EXPECT_NE(a.FeetBeliefError(), c.FeetBeliefError());
  for (double t = 0.0; t < 0.5; t += kDt) {
    a.Step(Standing(t), kDt);
    b.Step(Standing(t), kDt);
  }
  EXPECT_EQ(a.Output().force_x_N, b.Output().force_x_N);
}

}  // namespace
}  // namespace halemu::emu
