// SPDX-License-Identifier: MIT
// The safety supervisor: each fault of the catalogue that the core can see is detected within
// its stated time (docs/safety.md) and produces the stated reaction for the phase.
#include <gtest/gtest.h>

#include <array>

#include <cmath>

#include "halemu/fw/controller.hpp"
#include "rig.hpp"

namespace halemu::fw {
namespace {

using test::LeanScene;
using test::Rig;
using test::Scene;
using test::SeatedScene;

constexpr int kKneeR = 4;
constexpr int kAnkleR = 5;
constexpr int kHipL = 0;

// Periods until `bit` is latched (the period it appears counts as 1), or -1.
int PeriodsUntil(Rig& rig, uint32_t bit, int max, const std::function<void(Inputs&)>& tamper,
                 bool follow = true) {
  for (int i = 1; i <= max; ++i) {
    if (follow) rig.FollowReferences();
    rig.Step(tamper);
    if ((rig.tm().fault_bits & bit) != 0) return i;
  }
  return -1;
}

/// A COP 2 cm further back than the sit condition (5) needs: he asks to sit.
double AskToSitCop() {
  const Params p = DefaultParams();
  return p.cop_ref_m - p.sit_cop_back_m - 0.02;
}

int Periods(uint32_t us) { return static_cast<int>(us / DefaultParams().control_period_us); }

/// Periods for the FRF / air-bag comparison to flag a step offset of offset_N on one shoe:
/// the FRF sum passes the air bag's first-order lag (airbag_time_constant_s) first, so the
/// difference reaches the tolerance after tau ln(offset / (offset - tol)), then the debounce.
int AirbagDetectPeriods(double offset_N) {
  const Params p = DefaultParams();
  const double tol_N = p.frf_airbag_tolerance_fraction * p.total_mass_kg * p.gravity_mps2;
  if (offset_N <= tol_N) return -1;
  const double lag_s = p.airbag_time_constant_s * std::log(offset_N / (offset_N - tol_N));
  const double period_s = p.control_period_us * 1e-6;
  return Periods(p.frf_plausibility_debounce_us) + static_cast<int>(std::ceil(lag_s / period_s));
}

void ExpectAllOff(const Outputs& out) {
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_FALSE(out.enable[j]) << j;
    EXPECT_EQ(out.torque_cmd_Nm[j], 0.0F) << j;
  }
}

/// Phase 0's safe state (docs/safety.md, "Phase 0's safe state"): HOLD stated; the joints in
/// off_mask disabled at 0 N m; every other knee enabled cancelling the spring (its command
/// within the seated hold's bound of the spring model's opposite at its angle), the hips and
/// ankles enabled once the seated hold has begun.
void ExpectSeatedHoldWithOnly(Rig& rig, uint8_t off_mask) {
  const Params& p = rig.params();
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
  for (int j = 0; j < kNumJoints; ++j) {
    const bool off = (off_mask & (1U << j)) != 0;
    if (off) {
      EXPECT_FALSE(rig.last().enable[j]) << "joint " << j;
      EXPECT_EQ(rig.last().torque_cmd_Nm[j], 0.0F) << "joint " << j;
    } else if (j % kJointsPerLeg == kKnee) {
      EXPECT_TRUE(rig.last().enable[j]) << "joint " << j;
      const float cancel = -KneeSpringTorque(p, rig.tm().joint_angle_rad[j]);
      EXPECT_NEAR(rig.last().torque_cmd_Nm[j], cancel, p.seated_hold_max_Nm[kKnee] + 0.01F) << j;
    } else {
      EXPECT_EQ(rig.last().enable[j], rig.state().seated_hold.active) << "joint " << j;
    }
  }
}

void ExpectHoldWithOnly(const Rig& rig, uint8_t off_mask, Reaction reaction = Reaction::kHold) {
  EXPECT_EQ(rig.tm().reaction, reaction);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(rig.last().enable[j], (off_mask & (1U << j)) == 0) << "joint " << j;
  }
}

class StandingSupervisor : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(rig.StandUp()); ASSERT_EQ(rig.tm().fault_bits, 0U); }
  Rig rig;
};

TEST(SeatedSupervisor, EmergencyStopHoldsHimSeatedInTheSamePeriod) {
  Rig rig;
  rig.Run(1500);
  ASSERT_TRUE(rig.state().seated_hold.active);
  rig.scene().estop = true;
  rig.Step();
  EXPECT_NE(rig.tm().fault_bits & kFaultEstop, 0U);
  ExpectSeatedHoldWithOnly(rig, 0);
}

TEST(SeatedSupervisor, WithoutTheSeatedFaultHoldAnEmergencyStopTurnsTorqueOff) {
  Params p = DefaultParams();
  p.seated_fault_hold = false;
  Rig rig(p);
  rig.Run(500);
  rig.scene().estop = true;
  rig.Step();
  EXPECT_NE(rig.tm().fault_bits & kFaultEstop, 0U);
  EXPECT_EQ(rig.tm().reaction, Reaction::kTorqueOff);
  ExpectAllOff(rig.last());
}

TEST_F(StandingSupervisor, EmergencyStopHoldsThePostureAndBlocksTheDescent) {
  rig.scene().estop = true;
  rig.FollowReferences();
  rig.Step();
  EXPECT_NE(rig.tm().fault_bits & kFaultEstop, 0U);
  ExpectHoldWithOnly(rig, 0);
  const auto knee_ref = rig.tm().knee_ref_rad;
  // he pushes on the bars: no descent while held; the references do not move
  rig.Run(2000, [](Rig& r) {
    r.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) r.scene().foot_cop_m[s] = AskToSitCop();
  });
  EXPECT_EQ(rig.phase(), Phase::kStanding);
  EXPECT_EQ(rig.tm().knee_ref_rad, knee_ref);
  // a restart while the button is still pressed is refused
  rig.scene().restart = true;
  rig.Step();
  EXPECT_TRUE(rig.tm().restart_refused);
  EXPECT_NE(rig.tm().fault_bits & kFaultEstop, 0U);
  // released, then a restart: cleared, standing, running again
  rig.scene().restart = false;
  rig.scene().estop = false;
  rig.Run(5, [](Rig& r) { r.FollowReferences(); });
  rig.scene().restart = true;
  rig.Step();
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  EXPECT_EQ(rig.tm().reaction, Reaction::kNone);
  EXPECT_EQ(rig.phase(), Phase::kStanding);
}

TEST_F(StandingSupervisor, SilentPowerUnitIsDetectedAndOnlyThatJointIsSwitchedOff) {
  uint32_t age = 0;
  const int n = PeriodsUntil(rig, kFaultUnitTimeout, 100, [&](Inputs& in) {
    age += 1000;
    in.power_unit[kKneeR].fresh = false;
    in.power_unit[kKneeR].age_us = age;
  });
  ASSERT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().unit_timeout_us) + 1);
  ExpectHoldWithOnly(rig, 1U << kKneeR);
  EXPECT_NE(rig.tm().joint_fault_mask & (1U << kKneeR), 0U);
  // the lost knee angle is taken from the other knee
  EXPECT_EQ(rig.tm().joint_angle_rad[kKneeR], rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)]);
}

TEST(SeatedSupervisor, OpenPotIsDetectedWithinTwoPeriodsAndItsKneeHoldsOnTheRebuiltAngle) {
  Rig rig;
  rig.Run(500);
  const auto open = [](Inputs& in) { in.power_unit[kKneeR].pot_counts = 0; };
  const int n = PeriodsUntil(rig, kFaultPotRange, 50, open, false);
  EXPECT_GT(n, 0);
  EXPECT_LE(n, 2);
  // its angle from the pot chains (the test below): its unit goes on cancelling the spring
  rig.Run(200, nullptr, open);
  ExpectSeatedHoldWithOnly(rig, 0);
}

TEST_F(StandingSupervisor, AngleOffsetStepIsRejectedAndTheJointKeepsWorkingOnItsTwin) {
  // 15 deg offset step on the right knee pot
  const int n = PeriodsUntil(rig, kFaultPotJump, 50, [](Inputs& in) {
    in.power_unit[kKneeR].pot_counts = static_cast<uint16_t>(in.power_unit[kKneeR].pot_counts + 181);
  });
  EXPECT_GT(n, 0);
  EXPECT_LE(n, 2);
  // the unit itself is fine: still enabled, angle from the left knee, posture held
  ExpectHoldWithOnly(rig, 0);
  EXPECT_EQ(rig.tm().joint_angle_rad[kKneeR], rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)]);
}

// Seated, the legs apart in posture (feet flat, one pelvis: both pot chains ankle - knee +
// hip give the same trunk angle), the right knee's pot goes open. The substitute is the
// left knee corrected by the chain (hand calculation below), not the left knee itself.
TEST(SeatedSupervisor, ALostKneeAngleIsRebuiltFromThePotChainOfBothLegs) {
  Rig rig;
  Scene& sc = rig.scene();
  // right ankle 0.06 rad more dorsiflexed and hip 0.04 rad more flexed than the left: the
  // chain then puts the right knee 0.10 rad more flexed (a - k + h equal on both sides)
  sc.angle_rad[JointIndex(kRight, kAnkle)] = sc.angle_rad[JointIndex(kLeft, kAnkle)] + 0.06;
  sc.angle_rad[JointIndex(kRight, kHip)] = sc.angle_rad[JointIndex(kLeft, kHip)] + 0.04;
  sc.angle_rad[kKneeR] = sc.angle_rad[JointIndex(kLeft, kKnee)] + 0.10;
  rig.Run(500);
  ASSERT_EQ(rig.tm().fault_bits, 0U);
  const double true_knee_r = sc.angle_rad[kKneeR];
  const int n = PeriodsUntil(rig, kFaultPotRange, 50,
                             [](Inputs& in) { in.power_unit[kKneeR].pot_counts = 0; }, false);
  ASSERT_GT(n, 0);
  rig.Run(5, [](Rig&) {}, [](Inputs& in) { in.power_unit[kKneeR].pot_counts = 0; });
  // each of the five other pots is quantised to 1.449e-3 rad: the sum within 5 counts
  EXPECT_NEAR(rig.tm().joint_angle_rad[kKneeR], true_knee_r, 5 * 1.449e-3);
  EXPECT_GT(std::fabs(rig.tm().joint_angle_rad[kKneeR] -
                      rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)]),
            0.09);
  // with the right hip's pot lost too the chain is open: the left knee alone stands in
  rig.Run(5, [](Rig&) {}, [](Inputs& in) {
    in.power_unit[kKneeR].pot_counts = 0;
    in.power_unit[JointIndex(kRight, kHip)].pot_counts = 0;
  });
  EXPECT_EQ(rig.tm().joint_angle_rad[kKneeR], rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)]);
}

// A hip pot drifting at 5 deg/s while he stands: the same joint of the other leg would need
// 15 deg (bit 15), the pot chains see the drift itself. Bit 22 when the chains are
// chain_consistency_max_rad apart plus the debounce (hand calculation), before the
// catalogue's 5 deg, and a stop.
TEST_F(StandingSupervisor, ADriftingPotBreaksThePotChainsAndIsFlaggedBeforeFiveDegrees) {
  const Params p = DefaultParams();
  const double rate_rad_s = 5.0 * M_PI / 180.0;
  double t_s = 0.0;
  const int n = PeriodsUntil(rig, kFaultChainConsistency, 3000, [&](Inputs& in) {
    t_s += p.control_period_us * 1e-6;
    in.power_unit[kHipL].pot_counts =
        static_cast<uint16_t>(in.power_unit[kHipL].pot_counts + std::lround(rate_rad_s * t_s / 1.4490e-3));
  });
  ASSERT_GT(n, 0);
  const double expected_s =
      p.chain_consistency_max_rad / rate_rad_s + p.chain_consistency_debounce_us * 1e-6;
  // within two pot counts' time of the hand figure
  EXPECT_NEAR(n * p.control_period_us * 1e-6, expected_s, 2 * 1.449e-3 / rate_rad_s + 0.002);
  EXPECT_LT(n * p.control_period_us * 1e-6, 5.0 * M_PI / 180.0 / rate_rad_s);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
}

// Standing with the legs apart in posture but on one pelvis (the chains agree): no bit 22.
TEST_F(StandingSupervisor, LegsApartInPostureKeepThePotChainsTogether) {
  const double ankle_r_rad = rig.scene().angle_rad[kAnkleR];
  rig.Run(3000, [&](Rig& r) {
    r.FollowReferences();
    // the right shank 3 deg more forward and its knee 3 deg more bent: the same trunk
    r.scene().angle_rad[kAnkleR] = ankle_r_rad + 0.05;
    r.scene().angle_rad[kKneeR] += 0.05;
    // one pelvis: the thighs' angles to the trunk follow from the shanks and knees (the
    // rig's per-leg hip references would make two trunks)
    r.scene().angle_rad[JointIndex(kRight, kHip)] = r.scene().angle_rad[kHipL];
  });
  ASSERT_GT(std::fabs(rig.tm().joint_angle_rad[kKneeR] -
                      rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)]),
            0.04);
  EXPECT_EQ(rig.tm().fault_bits & kFaultChainConsistency, 0U);
}

TEST_F(StandingSupervisor, SinglePotSpikesAreRejectedWithoutAFault) {
  int i = 0;
  rig.Run(3000, [](Rig& r) { r.FollowReferences(); }, [&](Inputs& in) {
    ++i;
    // one bit-flip spike every 100 periods on the left hip
    if (i % 100 == 0) in.power_unit[kHipL].pot_counts ^= 0x400;
  });
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  EXPECT_NEAR(rig.tm().joint_angle_rad[kHipL], rig.shown()[kHipL], 2e-3);
}

TEST_F(StandingSupervisor, RunawayJointIsStoppedWithinTheSpeedDetectionTime) {
  // the left hip's unit drives it away at 5 rad/s (3.45 counts per period: no jump) with
  // its full 70 N m, whatever it is told
  double extra_counts = 0.0;
  const int n = PeriodsUntil(rig, kFaultJointSpeed, 200, [&](Inputs& in) {
    extra_counts += 5.0e-3 / 1.4490e-3;
    in.power_unit[kHipL].pot_counts =
        static_cast<uint16_t>(in.power_unit[kHipL].pot_counts - std::lround(extra_counts));
    in.power_unit[kHipL].current_A = -70.0F / 7.0F;
  });
  ASSERT_GT(n, 0);
  // filter lag (time for the 20 Hz filtered speed to pass 3 rad/s at 5 rad/s) + debounce
  EXPECT_LE(n, 15 + Periods(DefaultParams().speed_debounce_us));
  EXPECT_FALSE(rig.last().enable[kHipL]);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
}

TEST(StandingRunaway, AJointPushedFastAgainstItsUnitIsARunawayOnlyByDefault) {
  // the runaway test's 5 rad/s swing of the left hip, but its unit keeps making the torque
  // it is told (the rig's current: the command), which pushes back: the joint is moved from
  // outside (a spasm, W2). By default any joint that fast is a runaway (bit 5 within the
  // same detection time); with runaway_needs_unit_torque the unit is not blamed and stays
  // on for twice that time
  for (const bool needs_torque : {false, true}) {
    Params p = DefaultParams();
    p.runaway_needs_unit_torque = needs_torque;
    Rig rig(p);
    ASSERT_TRUE(rig.StandUp());
    double extra_counts = 0.0;
    const int n = PeriodsUntil(rig, kFaultJointSpeed, 40, [&](Inputs& in) {
      extra_counts += 5.0e-3 / 1.4490e-3;
      in.power_unit[kHipL].pot_counts =
          static_cast<uint16_t>(in.power_unit[kHipL].pot_counts - std::lround(extra_counts));
    });
    if (needs_torque) {
      EXPECT_EQ(n, -1);
      EXPECT_TRUE(rig.last().enable[kHipL]);
      EXPECT_GT(rig.last().torque_cmd_Nm[kHipL], 0.0) << "its command pushes back";
    } else {
      EXPECT_GT(n, 0);
      EXPECT_LE(n, 15 + Periods(p.speed_debounce_us));
      EXPECT_FALSE(rig.last().enable[kHipL]);
    }
  }
}

/// Seated, the left hip swung forward at 5 rad/s for 60 periods (3.45 counts per period: no
/// jump), as his own trunk swings it through the free hip when he leans to convey a
/// stand-up; `unit_Nm` is what the hip's unit then delivers (its current): NaN for what it
/// was told (the rig's current, the seated hold's 0 on the hip). Returns the periods until
/// bit 5, or -1.
int SeatedHipSwing(Rig& rig, float unit_Nm) {
  double extra_counts = 0.0;
  return PeriodsUntil(rig, kFaultJointSpeed, 60, [&](Inputs& in) {
    extra_counts += 5.0e-3 / 1.4490e-3;
    in.power_unit[kHipL].pot_counts =
        static_cast<uint16_t>(in.power_unit[kHipL].pot_counts + std::lround(extra_counts));
    if (!std::isnan(unit_Nm)) in.power_unit[kHipL].current_A = unit_Nm / 7.0F;
  }, false);
}

TEST(SeatedRunaway, HisTrunkSwingingTheFreeHipIsNoRunaway) {
  // the unit gives what it is told (0 N m on the hip): the motion is his, not the unit's;
  // no fault for three times the detection time of a runaway at that speed
  Rig rig;
  rig.Run(1500);
  ASSERT_TRUE(rig.state().seated_hold.active);
  EXPECT_EQ(SeatedHipSwing(rig, std::nanf("")), -1);
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  EXPECT_GT(rig.tm().joint_speed_rad_s[kHipL], DefaultParams().joint_speed_limit_rad_s);
}

TEST(SeatedRunaway, TheHipsUnitDrivingTheSameSwingIsARunawayInTheStandingTime) {
  // the same swing with the unit's full 70 N m behind it (its current: A1): bit 5 within the
  // standing runaway's detection time, that unit off, the others holding him seated
  Rig rig;
  rig.Run(1500);
  const int n = SeatedHipSwing(rig, 70.0F);
  ASSERT_GT(n, 0);
  EXPECT_LE(n, 15 + Periods(DefaultParams().speed_debounce_us));
  rig.Step();
  ExpectSeatedHoldWithOnly(rig, 1U << kHipL);
}

TEST(SeatedRunaway, WithoutTheUnitTorqueRuleHisSwingTripsTheSpeedCheck) {
  // seated_runaway_needs_unit_torque off: the check of every phase (any joint faster than
  // 3 rad/s), which latched bit 5 in 22 of 50 population wearers' leans
  Params p = DefaultParams();
  p.seated_runaway_needs_unit_torque = false;
  Rig rig(p);
  rig.Run(1500);
  const int n = SeatedHipSwing(rig, std::nanf(""));
  ASSERT_GT(n, 0);
  EXPECT_LE(n, 15 + Periods(p.speed_debounce_us));
}

TEST_F(StandingSupervisor, UnitIgnoringItsCommandIsDetectedByTheCurrent) {
  // the right ankle drives 40 N m whatever it is told (motor runaway)
  const int n = PeriodsUntil(rig, kFaultTorqueTracking | kFaultOvercurrent, 100, [](Inputs& in) {
    in.power_unit[kAnkleR].current_A = 40.0F / 4.0F;
  });
  ASSERT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().torque_tracking_debounce_us) + 1);
  ExpectHoldWithOnly(rig, 1U << kAnkleR);
}

/// A unit at its limit while its command asks much less: standing, the right knee's unit
/// delivers its rating; the tracking threshold is opened wide (2 x the rating) so only the
/// saturation rule can see it, and with that rule off (fraction above any current) the same
/// unit goes unseen: the rule, not the threshold, detects it.
TEST(SaturatedUnit, AUnitAtItsLimitWhileAskedForLessIsATrackingFault) {
  for (const bool rule_on : {true, false}) {
    SCOPED_TRACE(rule_on ? "saturation rule on" : "saturation rule off");
    Params p = DefaultParams();
    p.torque_tracking_fraction = 2.0F;
    if (!rule_on) p.torque_saturation_fraction = 1.2F;
    Rig rig(p);
    ASSERT_TRUE(rig.StandUp());
    ASSERT_EQ(rig.tm().fault_bits, 0U);
    const float rating = kPowerUnitRatingNm[kKnee];
    ASSERT_LE(std::fabs(rig.last().torque_cmd_Nm[kKneeR]),
              p.torque_saturation_command_fraction * rating);
    const int n = PeriodsUntil(rig, kFaultTorqueTracking, 100, [&](Inputs& in) {
      in.power_unit[kKneeR].current_A = rating / p.torque_per_current_Nm_per_A[kKnee];
    });
    if (rule_on) {
      ASSERT_GT(n, 0);
      EXPECT_LE(n, Periods(p.torque_tracking_debounce_us) + 1);
      ExpectHoldWithOnly(rig, 1U << kKneeR);
    } else {
      EXPECT_EQ(n, -1);
    }
  }
}

TEST_F(StandingSupervisor, LossOfKneeTorqueIsDetectedByTheCurrent) {
  // the right knee unit stops producing torque; force a demanding command by leaning
  // (his right knee sags 0.08 rad below its reference: the knee must push)
  rig.Run(50, [](Rig& r) {
    r.FollowReferences();
    r.scene().angle_rad[kKneeR] += 0.08;
  });
  const float cmd = rig.last().torque_cmd_Nm[kKneeR];
  const float tol = DefaultParams().torque_tracking_fraction * kPowerUnitRatingNm[kKnee];
  // (standing in this rig needs more than the tolerance at the knee; a command inside the
  // tolerance could not reveal a lost unit: documented limitation in docs/safety.md)
  ASSERT_GT(std::fabs(cmd), tol);
  // (the sag stays: the scene is not moved back to the references)
  const int n = PeriodsUntil(
      rig, kFaultTorqueTracking, 100,
      [](Inputs& in) { in.power_unit[kKneeR].current_A = 0.0F; }, /*follow=*/false);
  ASSERT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().torque_tracking_debounce_us) + 1);
  ExpectHoldWithOnly(rig, 1U << kKneeR);
}

TEST_F(StandingSupervisor, OvercurrentSwitchesTheUnitOff) {
  const int n = PeriodsUntil(rig, kFaultOvercurrent, 100, [](Inputs& in) {
    in.power_unit[kHipL].current_A = 1.3F * 70.0F / 7.0F;
  });
  ASSERT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().overcurrent_debounce_us) + 1);
  EXPECT_FALSE(rig.last().enable[kHipL]);
}

TEST_F(StandingSupervisor, UnitFaultCodeIsActedOnImmediately) {
  const int n = PeriodsUntil(rig, kFaultUnitReported, 10,
                             [](Inputs& in) { in.power_unit[kAnkleR].status.fault_code = 7; });
  EXPECT_EQ(n, 1);
  ExpectHoldWithOnly(rig, 1U << kAnkleR);
}

TEST_F(StandingSupervisor, RebootedUnitIsTreatedAsLostAndNeverResumesByItself) {
  // the unit reboots: it answers, but disabled
  int i = 0;
  const int n = PeriodsUntil(rig, kFaultUnitReported, 100, [&](Inputs& in) {
    ++i;
    in.power_unit[kKneeR].status.enabled = false;
    in.power_unit[kKneeR].current_A = 0.0F;
  });
  ASSERT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().unit_disabled_debounce_us) + 1);
  // the unit behaves again: the fault stays latched, the joint stays off
  rig.Run(3000, [](Rig& r) { r.FollowReferences(); });
  EXPECT_NE(rig.tm().fault_bits & kFaultUnitReported, 0U);
  EXPECT_FALSE(rig.last().enable[kKneeR]);
}

TEST_F(StandingSupervisor, LostShoeHoldsWithTheAnklesOnTheirAngles) {
  uint32_t age = 0;
  const int n = PeriodsUntil(rig, kFaultShoeTimeout, 100, [&](Inputs& in) {
    age += 1000;
    in.shoe[kRight].fresh = false;
    in.shoe[kRight].age_us = age;
  });
  ASSERT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().shoe_timeout_us) + 1);
  ExpectHoldWithOnly(rig, 0);
  EXPECT_FALSE(rig.tm().cop_valid);
  // no phase change follows, whatever the remaining shoe says
  rig.Run(2000, [](Rig& r) {
    r.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) r.scene().foot_cop_m[s] = 0.02;
  }, [&](Inputs& in) {
    age += 1000;
    in.shoe[kRight].fresh = false;
    in.shoe[kRight].age_us = age;
  });
  EXPECT_EQ(rig.phase(), Phase::kStanding);
}

TEST(TransferSupervisor, ALostShoeMidRiseHoldsTheAnklesWithoutTheModelWeight) {
  // rising, the seat and his arms carry an unknown part of him: with the COP lost the ankles
  // hold their angle on the PD alone. The rig keeps the ankles where they were, so the hold's
  // error and speed are 0 and the command is 0 (within the slew from the last COP-law
  // command); fed forward, the model weight about the ankles (his CoM behind them in this
  // posture) would command tens of N m
  Rig rig;
  rig.SitThenStart();
  rig.Run(600, [](Rig& r) { r.FollowReferences(); });
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  uint32_t age = 0;
  const auto lost = [&](Inputs& in) {
    age += 1000;
    in.shoe[kRight].fresh = false;
    in.shoe[kRight].age_us = age;
  };
  const int n = PeriodsUntil(rig, kFaultShoeTimeout, 100, lost);
  ASSERT_GT(n, 0);
  rig.Run(500, [](Rig& r) { r.FollowReferences(); }, lost);
  for (int side = 0; side < kNumSides; ++side) {
    const int a = JointIndex(side, kAnkle);
    EXPECT_TRUE(rig.last().enable[a]) << side;
    EXPECT_NEAR(rig.last().torque_cmd_Nm[a], 0.0, 0.5) << side;
  }
}

TEST(SeatedSupervisor, SaturatedPadIsDetectedAndNoTransferCanStart) {
  Rig rig;
  rig.Run(1500);
  const auto stuck = [](Inputs& in) { in.shoe[kLeft].frf_N[kToe] = 1000.0F; };
  const int n = PeriodsUntil(rig, kFaultFrfRange, 50, stuck, false);
  ASSERT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().frf_range_debounce_us) + 1);
  ExpectSeatedHoldWithOnly(rig, 0);
  rig.scene() = LeanScene();
  rig.Run(5000, nullptr, stuck);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
}

TEST_F(StandingSupervisor, PadStuckAtZeroUnderLoadDisagreesWithTheAirBag) {
  const double ball_N =
      test::PadForces(rig.scene().foot_load_N[kLeft], rig.scene().foot_cop_m[kLeft])[kBall];
  const int bound = AirbagDetectPeriods(ball_N);
  ASSERT_GT(bound, 0) << "the ball pad carries " << ball_N << " N, within the tolerance";
  const int n = PeriodsUntil(rig, kFaultFrfPlausibility, bound + 10,
                             [](Inputs& in) { in.shoe[kLeft].frf_N[kBall] = 0.0F; });
  ASSERT_GT(n, 0);
  EXPECT_LE(n, bound + 2);
  ExpectHoldWithOnly(rig, 0);
}

TEST(SeatedSupervisor, FrfOffsetOfTenPercentBodyWeightBlocksTheStart) {
  Rig rig;
  rig.Run(1500);
  // +10 % of the weight on the left shoe, spread over its pads; the air bag disagrees
  const auto offset = [](Inputs& in) {
    for (float& f : in.shoe[kLeft].frf_N) f += 0.1F * 81.0F * 9.81F / 3.0F;
  };
  const int bound = AirbagDetectPeriods(0.1 * 81.0 * 9.81);
  const int n = PeriodsUntil(rig, kFaultFrfPlausibility, bound + 10, offset, false);
  ASSERT_GT(n, 0);
  EXPECT_LE(n, bound + 2);
  rig.scene() = LeanScene();
  rig.Run(3000, nullptr, offset);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
}

TEST(SeatedSupervisor, AccelerometerBiasCannotStartATransferAndIsFlagged) {
  Rig rig;
  rig.Run(1500);
  // 0.3 g forward bias: a false 17 deg lean; COP and load forward too, but the hip upright
  Scene s = LeanScene();
  for (int side = 0; side < kNumSides; ++side) s.angle_rad[JointIndex(side, kHip)] = M_PI / 2;
  s.accel_bias_mps2 = {-0.3 * 9.81, 0.0, 0.0};
  rig.scene() = s;
  const int n = PeriodsUntil(rig, kFaultTrunkConsistency, 6000, nullptr, false);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  ASSERT_GT(n, 0);
  // the bias estimate reaches 12 deg of 17 after -tau ln(1 - 12/17.2), then the debounce
  const double tau = DefaultParams().trunk_time_constant_s;
  const double reach_s = -tau * std::log(1.0 - 0.21 / std::atan(0.3));
  EXPECT_LE(n, static_cast<int>((reach_s + 0.5 + 0.2) * 1000.0));
  ExpectSeatedHoldWithOnly(rig, 0);
}

TEST_F(StandingSupervisor, LostAccelerometerOnlyBlocksTheNextStart) {
  uint32_t age = 0;
  const auto lost = [&](Inputs& in) {
    age += 1000;
    in.accel.fresh = false;
    in.accel.age_us = age;
  };
  const int n = PeriodsUntil(rig, kFaultAccelTimeout, 100, lost);
  ASSERT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().accel_timeout_us) + 1);
  // not used by the standing control law: no hold, the descent still works
  EXPECT_EQ(rig.tm().reaction, Reaction::kInhibitStart);
  rig.Run(800, [](Rig& r) {
    r.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) r.scene().foot_cop_m[s] = AskToSitCop();
  }, lost);
  EXPECT_EQ(rig.phase(), Phase::kStandToSit);
}

TEST(SeatedSupervisor, RepeatedRejectedFramesAreACommunicationFault) {
  Rig rig;
  rig.Run(500);
  // two rejected frames in a row are tolerated while no more than two fall within the
  // window of frames; then eight good ones, so the window is clean again
  const int window = static_cast<int>(DefaultParams().comm_error_window_frames);
  int i = 0;
  rig.Run(6 * window + window, nullptr, [&](Inputs& in) {
    const bool bad = i < 6 * window && (i % window) < 2;  // 2 bad, window - 2 good
    ++i;
    in.shoe[kLeft].comm_error = bad;
    in.shoe[kLeft].fresh = !bad;
  });
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  const int n = PeriodsUntil(rig, kFaultCommIntegrity, 20, [](Inputs& in) {
    in.shoe[kLeft].comm_error = true;
    in.shoe[kLeft].fresh = false;
  }, false);
  EXPECT_EQ(n, static_cast<int>(DefaultParams().comm_error_limit));
}

TEST_F(StandingSupervisor, ControllerOverrunIsDetectedInThePeriodItHappens) {
  // the platform delivers a period 5 ms late
  rig.FollowReferences();
  rig.Step([](Inputs& in) { in.t_us += 5000; });
  EXPECT_NE(rig.tm().fault_bits & kFaultDeadline, 0U);
  ExpectHoldWithOnly(rig, 0);
}

TEST_F(StandingSupervisor, LeftRightMismatchIsDetected) {
  // the left knee pot reads 0.33 rad at once: the first samples are a jump (rejected, then a
  // jump fault); either way the mismatch is caught and the posture is held
  const int n = PeriodsUntil(rig, kFaultAsymmetry | kFaultPotJump, 2000, [](Inputs& in) {
    in.power_unit[JointIndex(kLeft, kKnee)].pot_counts = test::PotCounts(0.33);
  });
  EXPECT_GT(n, 0);
  EXPECT_LE(n, Periods(DefaultParams().asymmetry_debounce_us) + 1);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
}

TEST_F(StandingSupervisor, SlowDriftOfOneKneeIsCaughtAsAsymmetry) {
  // 5 deg/s drift of the left knee pot (S3): flagged as asymmetry before 15 deg + debounce
  double drift = 0.0;
  const int n = PeriodsUntil(rig, kFaultAsymmetry, 6000, [&](Inputs& in) {
    drift += 0.0873e-3;
    in.power_unit[JointIndex(kLeft, kKnee)].pot_counts = static_cast<uint16_t>(
        in.power_unit[JointIndex(kLeft, kKnee)].pot_counts + std::lround(drift / 1.4490e-3));
  });
  ASSERT_GT(n, 0);
  const double asym = DefaultParams().asymmetry_max_rad;
  EXPECT_LE(n, static_cast<int>((asym / 0.0873 + 0.2) * 1000.0) + 20);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
}

TEST(TransferSupervisor, AStuckKneePotMidRiseIsFlaggedOnceTheOtherKneeMovesAndIsRebuilt) {
  // S1 mid-rise: the left knee's counts freeze while both knees follow the rise. Bit 23 in
  // the first period the right knee is more than pot_stuck_twin_motion_rad (3 deg) from
  // where it was when the left one last moved: the hand figure from the right knee's own
  // telemetry, not from the detector. Which pot lies is known: it is rebuilt from the pot
  // chains (legs in step: the right knee's angle), its unit stays on, the stop lowers him.
  const Params p = DefaultParams();
  Rig rig;
  rig.SitThenStart();
  rig.Run(600, [](Rig& r) { r.FollowReferences(); });
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  ASSERT_EQ(rig.tm().fault_bits, 0U);
  const int kl = JointIndex(kLeft, kKnee);
  const int kr = JointIndex(kRight, kKnee);
  const double right_at_freeze = rig.tm().joint_angle_rad[kr];
  uint16_t frozen = 0;
  bool have = false;
  const auto freeze = [&](Inputs& in) {
    if (!have) frozen = in.power_unit[kl].pot_counts;
    have = true;
    in.power_unit[kl].pot_counts = frozen;
  };
  double right_before = right_at_freeze;
  int n = 0;
  for (int i = 1; i <= 2000 && (rig.tm().fault_bits & kFaultPotStuck) == 0; ++i) {
    right_before = rig.tm().joint_angle_rad[kr];
    rig.FollowReferences();
    rig.Step(freeze);
    n = i;
  }
  ASSERT_NE(rig.tm().fault_bits & kFaultPotStuck, 0U) << "never flagged";
  // the window began when the left knee last moved past the 0.5 deg band, at most that
  // much of the legs' common motion before the freeze: the right knee has moved between
  // 3 - 0.5 and 3 deg from where it was at the freeze when flagged, not before
  const double band = p.pot_stuck_band_rad;
  EXPECT_LE(std::fabs(right_before - right_at_freeze), p.pot_stuck_twin_motion_rad + 0.002);
  EXPECT_GT(std::fabs(rig.tm().joint_angle_rad[kr] - right_at_freeze),
            p.pot_stuck_twin_motion_rad - band - 0.002);
  EXPECT_LT(n, 500) << "a rise moves the knee 3 deg well within half a second";
  EXPECT_NE(rig.tm().joint_fault_mask & (1U << kl), 0U) << "the lying pot is named";
  EXPECT_EQ(rig.tm().reaction, Reaction::kLower);
  EXPECT_TRUE(rig.last().enable[kl]) << "its unit keeps working on the rebuilt angle";
  rig.FollowReferences();
  rig.Step(freeze);
  EXPECT_NEAR(rig.tm().joint_angle_rad[kl], rig.tm().joint_angle_rad[kr], 2e-3)
      << "rebuilt from the pot chains, not the frozen reading";
  EXPECT_GT(std::fabs(rig.tm().joint_angle_rad[kl] - DecodePot(frozen, p.pot_offset_counts[kl],
                                                                p.pot_scale_rad_per_count[kl])),
            p.pot_stuck_twin_motion_rad - band - 0.002);
}

TEST(TransferSupervisor, HeldStillAPotDriftingOnOneLegDoesNotMakeTheOtherLookStuck) {
  // under a stop the legs no longer move together: the left hip's pot drifting 5 deg/s
  // (S3) past 3 deg must not name the held right hip's pot stuck
  Rig rig;
  rig.SitThenStart();
  rig.Run(600, [](Rig& r) { r.FollowReferences(); });
  rig.scene().estop = true;
  rig.Run(5, [](Rig& r) { r.FollowReferences(); });
  ASSERT_NE(rig.tm().reaction, Reaction::kNone);
  rig.scene().estop = false;
  double drift = 0.0;
  const int hl = JointIndex(kLeft, kHip);
  rig.Run(1500, nullptr, [&](Inputs& in) {
    drift += 0.0873e-3;
    in.power_unit[hl].pot_counts = static_cast<uint16_t>(
        in.power_unit[hl].pot_counts + std::lround(drift / 1.4490e-3));
  });
  EXPECT_GT(drift, 0.1) << "drifted ~7 deg";
  EXPECT_EQ(rig.tm().fault_bits & kFaultPotStuck, 0U);
}

TEST(TransferSupervisor, LockedKneeDuringTheRiseStopsTheTransferWithoutWindUp) {
  // the hold variant (stop_lowers_rise off); the default, lowering him back:
  // ProtectiveStop.LoweringFromALockedKneeUnwindsItsReference
  Params hold = DefaultParams();
  hold.stop_lowers_rise = false;
  Rig rig(hold);
  rig.SitThenStart();
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  // the knees do not move; the hips follow
  const int n = PeriodsUntil(rig, kFaultTrackingError, 5000, nullptr, false);
  ASSERT_GT(n, 0);
  ExpectHoldWithOnly(rig, 0);
  // held: the knee reference and the torques stop changing
  const auto ref = rig.tm().knee_ref_rad;
  const auto cmd = rig.last().torque_cmd_Nm;
  rig.Run(1000);
  EXPECT_EQ(rig.tm().knee_ref_rad, ref);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(rig.last().torque_cmd_Nm[j], cmd[j], 1.0) << j;
  EXPECT_EQ(rig.phase(), Phase::kSitToStand);
}

TEST(TransferSupervisor, RestartAfterAStopMidRiseSitsHimDown) {
  Rig rig;
  rig.SitThenStart();
  rig.Run(800, [](Rig& r) { r.FollowReferences(); });
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  rig.scene().estop = true;
  rig.Run(100, [](Rig& r) { r.FollowReferences(); });
  EXPECT_EQ(rig.tm().reaction, Reaction::kLower);
  rig.scene().estop = false;
  rig.Run(10, [](Rig& r) { r.FollowReferences(); });
  EXPECT_EQ(rig.tm().reaction, Reaction::kLower) << "no automatic resume";
  rig.scene().restart = true;
  rig.FollowReferences();
  rig.Step();
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  EXPECT_EQ(rig.phase(), Phase::kStandToSit);
}

TEST(TransferSupervisor, DescentPastTheSeatHolds) {
  Rig rig;
  ASSERT_TRUE(rig.StandUp());
  rig.Run(700, [](Rig& r) {
    r.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) r.scene().foot_cop_m[s] = AskToSitCop();
  });
  ASSERT_EQ(rig.phase(), Phase::kStandToSit);
  // the chair is gone: the knees lag 0.2 rad behind their references while he descends,
  // and once the torques begin to decay (phase 4: the firmware believes the seat has him)
  // nothing catches him and they buckle at 0.5 rad/s
  Rig* r = &rig;
  std::array<double, kNumSides> knee{};
  for (int i = 0; i < 20000 && (r->tm().fault_bits & kFaultDescentOverrun) == 0; ++i) {
    r->FollowReferences(3.0);
    for (int s = 0; s < kNumSides; ++s) {
      const int k = JointIndex(s, kKnee);
      knee[s] = r->phase() == Phase::kStandToSit ? r->tm().knee_ref_rad[s] + 0.2
                                                 : knee[s] + 0.5e-3;
      r->scene().angle_rad[k] = knee[s];
    }
    r->Step();
  }
  EXPECT_NE(rig.tm().fault_bits & kFaultDescentOverrun, 0U);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
}

TEST(SeatedSupervisor, StartUpSelfTestRefusesAnUnseatedPosture) {
  // legs stretched out at power-up (or a pot calibrated in the wrong direction)
  Rig rig;
  Scene s = SeatedScene();
  for (int side = 0; side < kNumSides; ++side) s.angle_rad[JointIndex(side, kKnee)] = 0.2;
  rig.scene() = s;
  rig.Run(5000);  // the synthetic legs straighten at 1.5 rad/s
  EXPECT_NE(rig.tm().fault_bits & kFaultSelfTest, 0U);
  ExpectAllOff(rig.last());
  rig.scene() = LeanScene();
  rig.Run(3000);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
}

TEST(StartStanding, SwitchedOnStandingStartsInPhaseTwoAndTestsTheStandingWindow) {
  // the suit switched on with him standing in the bars (start_standing): phase 2 at once,
  // the self-test passes on a standing posture and refuses a seated one
  Params p = DefaultParams();
  p.start_standing = true;
  {
    Rig rig(p);
    Scene s = rig.scene();
    for (int j = 0; j < kNumJoints; ++j) s.angle_rad[j] = 0.02;
    for (int side = 0; side < kNumSides; ++side) s.foot_load_N[side] = 0.5 * 9.81 * 81.0;
    rig.scene() = s;
    rig.Teleport();
    rig.Run(1000, [](Rig& r) { r.FollowReferences(); });
    EXPECT_EQ(rig.phase(), Phase::kStanding);
    EXPECT_EQ(rig.tm().fault_bits & kFaultSelfTest, 0U);
  }
  {
    // seated pots while the firmware believes he stands: the self-test fault latches and
    // blocks any new rise; the suit is not switched off (that could drop a man who does
    // stand) and he can still be sat down, as for every start-inhibiting fault
    Rig rig(p);
    rig.Run(1000);
    EXPECT_NE(rig.tm().fault_bits & kFaultSelfTest, 0U);
    EXPECT_EQ(rig.tm().reaction, Reaction::kInhibitStart);
  }
  // the default starts seated
  Rig seated;
  seated.Step();
  EXPECT_EQ(seated.phase(), Phase::kSitting);
}

// A rig switched on with him standing still in the bars (start_standing): pots at 0.02 rad,
// his weight on the feet.
Rig StandingStartRig() {
  Params p = DefaultParams();
  p.start_standing = true;
  Rig rig(p);
  Scene s = rig.scene();
  for (int j = 0; j < kNumJoints; ++j) s.angle_rad[j] = 0.02;
  for (int side = 0; side < kNumSides; ++side) s.foot_load_N[side] = 0.5 * 9.81 * 81.0;
  rig.scene() = s;
  rig.Teleport();
  rig.SettleAirBags();
  return rig;
}

// Specific force of a sample of magnitude `norm_mps2` reading the pitch `pitch_rad`.
void SetAccel(Inputs& in, double pitch_rad, double norm_mps2) {
  in.accel.specific_force_mps2 = {static_cast<float>(-norm_mps2 * std::sin(pitch_rad)), 0.0F,
                                  static_cast<float>(norm_mps2 * std::cos(pitch_rad))};
}

TEST(StartStanding, TheSettlingAfterAStandingPowerUpRaisesNoTrunkFault) {
  // the emulator's standing power-up (worlds/stand-to-sit.yaml, trace.csv): for 20 ms the
  // accelerometer swings through g as the body drops onto its contacts, reading 0.3-0.5
  // rad while the pots read 0; samples at 8.4, 9.4 and 10.5 m/s^2 pass the magnitude gate
  // at 0.38, 0.33, 0.30 rad. A filter primed from the first of them latched bit 13 at 0.5 s
  const std::array<double, 10> norm{5.48, 7.21, 8.35, 9.40, 10.53, 12.55, 14.04, 14.74, 14.90,
                                    13.68};
  const std::array<double, 10> pitch{0.50, 0.44, 0.38, 0.33, 0.30, 0.27, 0.24, 0.21, 0.20,
                                     0.18};
  Rig rig = StandingStartRig();
  int period = 0;
  uint32_t bits = 0;
  for (int i = 0; i < 3000; ++i) {
    rig.FollowReferences(9.81);
    rig.Step([&](Inputs& in) {
      if (period < 20) SetAccel(in, pitch[period / 2] + 0.02, norm[period / 2]);
      ++period;
    });
    bits |= rig.tm().fault_bits;
  }
  EXPECT_EQ(bits & kFaultTrunkConsistency, 0U);
  EXPECT_EQ(bits, 0U);
  EXPECT_EQ(rig.phase(), Phase::kStanding);
  // aligned on the rest that followed: the rig's accelerometer agrees with its pots
  EXPECT_TRUE(rig.state().trunk.primed);
  EXPECT_NEAR(rig.state().trunk.bias_rad, 0.0, 0.002);
}

TEST(TrunkConsistency, AMountingOffsetOf20DegIsFlaggedAfterTheAlignmentAndTheDebounce) {
  // the accelerometer mounted 20 deg pitched (every sample rotated by 0.349 rad), at rest
  // from power-up, seated and standing: the alignment takes trunk_align_window_s of 1 kHz
  // samples (its first sample at period 1, complete when they span the window: period
  // window + 1), the bias is then 20 deg > 12 deg at once and the debounce counts that
  // period as its first: latched at period window + debounce
  const Params p = DefaultParams();
  const double offset_rad = 20.0 * M_PI / 180.0;
  const int expected = static_cast<int>(std::lround(p.trunk_align_window_s * 1e3)) +
                       Periods(p.trunk_consistency_debounce_us);
  for (const bool standing : {false, true}) {
    SCOPED_TRACE(standing ? "standing" : "seated");
    Rig rig = standing ? StandingStartRig() : Rig();
    const auto rotated = [&](Inputs& in) {
      const auto f = in.accel.specific_force_mps2;
      const double c = std::cos(offset_rad);
      const double sn = std::sin(offset_rad);
      // a pitch-forward rotation of the box by the offset: atan2(-f_x, f_z) grows by it
      in.accel.specific_force_mps2[0] = static_cast<float>(c * f[0] - sn * f[2]);
      in.accel.specific_force_mps2[2] = static_cast<float>(sn * f[0] + c * f[2]);
    };
    // (the rig's body stays where it is: at rest)
    const int n = PeriodsUntil(rig, kFaultTrunkConsistency, 3000, rotated, false);
    ASSERT_GT(n, 0);
    EXPECT_NEAR(n, expected, 1);
    EXPECT_NEAR(rig.state().trunk.bias_rad, offset_rad, 0.01);
    // a start-only fault: seated nothing may start (he is held), standing he is not stopped
    EXPECT_EQ(rig.tm().reaction, standing ? Reaction::kInhibitStart : Reaction::kHold);
  }
}

TEST(TrunkConsistency, AnAlignmentThatNeverCompletesIsAFaultAfterTheTimeout) {
  // seated, the accelerometer never at rest: its pitch alternates by twice the allowed
  // spread from sample to sample (within the magnitude gate), so no window can complete;
  // he leans to stand meanwhile: no start without an aligned trunk (1'), and after
  // trunk_align_timeout_s of sitting the trunk check fails (bit 13), start inhibited. (All
  // the time seated counts here, moving or not: trunk_align_timeout_at_rest off; the
  // default's rule in the two tests below)
  Params p = DefaultParams();
  p.trunk_align_timeout_at_rest = false;
  Rig rig(p);
  int period = 0;
  const auto shaking = [&](Inputs& in) {
    const double pitch = (period % 2 == 0 ? 1.0 : -1.0) * p.trunk_align_spread_max_rad;
    SetAccel(in, pitch, 9.81);
    ++period;
  };
  rig.Run(1500, nullptr, shaking);
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  EXPECT_FALSE(rig.state().trunk.primed);
  rig.scene() = LeanScene();
  const int n = PeriodsUntil(rig, kFaultTrunkConsistency, 6000, shaking, false);
  ASSERT_GT(n, 0);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  // counted from power-up (the first 1500 periods), to within the float sum of the periods
  const int expected = static_cast<int>(std::lround(p.trunk_align_timeout_s * 1e3));
  EXPECT_NEAR(1500 + n, expected, 2);
  ExpectSeatedHoldWithOnly(rig, 0);
}

TEST(TrunkConsistency, TheAlignmentTimeoutCountsTheTimeThePotsAreAtRest) {
  // the same shaking accelerometer, the body still from power-up: the pots are at rest once
  // their chain has stayed within trunk_align_pots_spread_max_rad for trunk_align_window_s,
  // and from then on the time counts: bit 13 at window + timeout from power-up
  const Params p = DefaultParams();
  ASSERT_TRUE(p.trunk_align_timeout_at_rest);
  Rig rig;
  int period = 0;
  const auto shaking = [&](Inputs& in) {
    const double pitch = (period % 2 == 0 ? 1.0 : -1.0) * p.trunk_align_spread_max_rad;
    SetAccel(in, pitch, 9.81);
    ++period;
  };
  const int n = PeriodsUntil(rig, kFaultTrunkConsistency, 7000, shaking, false);
  ASSERT_GT(n, 0);
  const int expected =
      static_cast<int>(std::lround((p.trunk_align_window_s + p.trunk_align_timeout_s) * 1e3));
  EXPECT_NEAR(n, expected, 2);
  ExpectSeatedHoldWithOnly(rig, 0);
}

/// Seated, his trunk swaying from power-up: the hips' target alternates by 0.12 rad every
/// 100 ms, so the body (1.5 rad/s) is never still for the 0.3 s an alignment needs.
void Sway(Rig& r, int* period) {
  const double base = SeatedScene().angle_rad[kHipL];
  const double hip = base + ((*period / 100) % 2 == 0 ? 0.06 : -0.06);
  for (int side = 0; side < kNumSides; ++side) r.scene().angle_rad[JointIndex(side, kHip)] = hip;
  ++*period;
}

TEST(TrunkConsistency, AWearerWhoKeepsSwayingIsNoFaultAndAlignsOnceHeRests) {
  // a healthy accelerometer: 10 s of sway (twice the timeout) raise no fault; the trunk is
  // not aligned (no start: (1')); sitting still, it aligns within a window
  const Params p = DefaultParams();
  Rig rig;
  int period = 0;
  rig.Run(10000, [&](Rig& r) { Sway(r, &period); });
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  EXPECT_FALSE(rig.state().trunk.primed);
  rig.scene() = SeatedScene();
  rig.Run(static_cast<int>(p.trunk_align_window_s * 1e3) + 200);
  EXPECT_TRUE(rig.state().trunk.primed);
  EXPECT_EQ(rig.tm().fault_bits, 0U);
}

TEST(TrunkConsistency, WithoutTheRestRuleHisSwayIsAFaultAtTheTimeout) {
  Params p = DefaultParams();
  p.trunk_align_timeout_at_rest = false;
  Rig rig(p);
  int period = 0;
  const int n = PeriodsUntil(rig, kFaultTrunkConsistency, 7000, nullptr, false);
  (void)n;
  Rig swaying(p);
  const int m = [&] {
    for (int i = 1; i <= 7000; ++i) {
      Sway(swaying, &period);
      swaying.Step();
      if ((swaying.tm().fault_bits & kFaultTrunkConsistency) != 0) return i;
    }
    return -1;
  }();
  EXPECT_EQ(n, -1) << "still and healthy: aligned, no fault";
  ASSERT_GT(m, 0);
  EXPECT_NEAR(m, static_cast<int>(std::lround(p.trunk_align_timeout_s * 1e3)), 2);
}

TEST(SeatedSupervisor, WrongPotDirectionIsRefusedBeforeAnyMotion) {
  Params p = DefaultParams();
  p.pot_scale_rad_per_count[JointIndex(kRight, kKnee)] *= -1.0F;
  Rig rig(p);
  rig.Run(600);
  EXPECT_NE(rig.tm().fault_bits & (kFaultPotRange | kFaultSelfTest), 0U);
  ExpectAllOff(rig.last());
}

TEST_F(StandingSupervisor, APotFaultDoesNotSwitchOffItsUnitWhenAnotherUnitIsLost) {
  // left knee pot jumps (unit alive), right ankle unit falls silent: only the ankle is off
  uint32_t age = 0;
  rig.Run(50, [](Rig& r) { r.FollowReferences(); }, [&](Inputs& in) {
    in.power_unit[JointIndex(kLeft, kKnee)].pot_counts =
        static_cast<uint16_t>(in.power_unit[JointIndex(kLeft, kKnee)].pot_counts + 300);
    age += 1000;
    in.power_unit[kAnkleR].fresh = false;
    in.power_unit[kAnkleR].age_us = age;
  });
  EXPECT_NE(rig.tm().fault_bits & kFaultPotJump, 0U);
  EXPECT_NE(rig.tm().fault_bits & kFaultUnitTimeout, 0U);
  ExpectHoldWithOnly(rig, 1U << kAnkleR);
}

TEST_F(StandingSupervisor, AnkleCommandNeverImpliesACopOutsideTheFoot) {
  // COP far behind the reference: the ankle law asks for dorsiflexion, which presses the
  // heel; the command is clipped so that -tau / F stays cop_limit_margin_m inside the pads
  const double load = 0.5 * 7.0 * 81.0;
  const double margin = DefaultParams().cop_limit_margin_m;
  const double heel_limit = -(-0.05 + margin) * load;
  const double toe_limit = -(0.18 - margin) * load;
  for (int i = 0; i < 1000; ++i) {
    rig.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) rig.scene().foot_cop_m[s] = i < 500 ? -0.04 : 0.175;
    rig.Step();
    for (int s = 0; s < kNumSides; ++s) {
      const float a = rig.last().torque_cmd_Nm[JointIndex(s, kAnkle)];
      ASSERT_LE(a, heel_limit + 1e-3) << i;
      ASSERT_GE(a, toe_limit - 1e-3) << i;
    }
  }
}

TEST(SeatedSupervisor, RestartWhileLeaningDoesNotStartARiseWithoutReArming) {
  Rig rig;
  rig.Run(1500);
  rig.scene().estop = true;
  rig.Step();
  rig.scene().estop = false;
  // he leans while the therapist restarts: no start until the lean has been absent 1 s
  rig.scene() = LeanScene();
  rig.Run(20);
  rig.scene().restart = true;
  rig.Step();
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  rig.Run(3000);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  // sitting back, then leaning again: starts
  EXPECT_EQ(rig.SitThenStart() < 5000, true);
  EXPECT_EQ(rig.phase(), Phase::kSitToStand);
}

TEST(SeatedSupervisor, NonFiniteInputsAreFaults) {
  Rig rig;
  rig.Run(500);
  const int n = PeriodsUntil(rig, kFaultFrfRange, 50,
                             [](Inputs& in) { in.shoe[kRight].frf_N[kBall] = std::nanf(""); }, false);
  EXPECT_GT(n, 0);
  Rig rig2;
  rig2.Run(500);
  const int m = PeriodsUntil(rig2, kFaultAccelMagnitude, 1000, [](Inputs& in) {
    in.accel.specific_force_mps2[0] = std::nanf("");
  }, false);
  EXPECT_GT(m, 0);
  EXPECT_LE(m, Periods(DefaultParams().accel_magnitude_debounce_us) + 1);
  Rig rig3;
  rig3.Run(500);
  const int k = PeriodsUntil(rig3, kFaultUnitReported, 10, [](Inputs& in) {
    in.power_unit[1].current_A = std::nanf("");
  }, false);
  EXPECT_EQ(k, 1);
}

// --- protective stop in phases 1 and 3: lowered onto the seat (docs/safety.md) ----------

// The angle a pot of the default calibration reports for a true angle (the rig's body).
double Measured(double angle_rad) { return (test::PotCounts(angle_rad) - 2048) * 1.4490e-3; }

// The plan's hip height above the ankle with the shank upright, l1 + l2 cos(knee), minus
// the constant l1: the profile the knee plans are made in (docs/controller.md).
double ThighHeight(double knee_rad) {
  return DefaultParams().thigh_length_m * std::cos(knee_rad);
}

Params Lowering() {
  Params p = DefaultParams();
  p.stop_lowers_rise = true;
  p.stop_lowers_descent = true;
  return p;
}

/// Seated after a stop's lowering: the hips hold his trunk where the lowering left it. Tilted
/// 0.05 rad forward or back (held there 300 periods, seat loaded), each hip pushes back by at
/// least its PD share, 0.8 x kp x 0.05 rad (the model gravity term adds to it in the same
/// direction: more lean, more moment); 0 N m (a free trunk) fails both.
void ExpectSeatedHipsHoldTheTrunk(Rig* rig, const Params& p) {
  std::array<double, kNumSides> hip{};
  std::array<double, kNumSides> tau0{};
  for (int side = 0; side < kNumSides; ++side) {
    hip[side] = rig->scene().angle_rad[JointIndex(side, kHip)];
    tau0[side] = rig->last().torque_cmd_Nm[JointIndex(side, kHip)];
    EXPECT_TRUE(rig->last().enable[JointIndex(side, kHip)]) << side;
  }
  for (const double tilt : {0.05, -0.05}) {
    for (int i = 0; i < 300; ++i) {
      for (int side = 0; side < kNumSides; ++side) {
        rig->scene().angle_rad[JointIndex(side, kHip)] = hip[side] + tilt;
        rig->scene().foot_load_N[side] = 0.75 * p.total_mass_kg;
      }
      rig->Step();
    }
    for (int side = 0; side < kNumSides; ++side) {
      const double push = rig->last().torque_cmd_Nm[JointIndex(side, kHip)] - tau0[side];
      EXPECT_LT(push * (tilt > 0 ? 1.0 : -1.0), -0.8 * p.hip_kp_Nm_per_rad[side] * 0.05)
          << "tilt " << tilt << " side " << side;
    }
  }
  for (int side = 0; side < kNumSides; ++side) {
    rig->scene().angle_rad[JointIndex(side, kHip)] = hip[side];
  }
}

TEST(ProtectiveStop, EstopMidRiseLowersHimBackToTheStartPostureAlongABoundedPlan) {
  const Params p = Lowering();
  Rig rig(p);
  rig.SitThenStart();
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  rig.Run(1400, [](Rig& r) { r.FollowReferences(); });
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  // the rise began from LeanScene: knee 90 deg, hip 90 + 0.38 rad, as the pots read them
  const double knee_start = Measured(M_PI / 2);
  const double hip_start = Measured(M_PI / 2 + 0.38);
  rig.scene().estop = true;
  rig.FollowReferences();
  rig.Step();
  ASSERT_EQ(rig.tm().fault_bits, static_cast<uint32_t>(kFaultEstop));
  EXPECT_EQ(rig.tm().reaction, Reaction::kLower) << "a controlled sit, not a hold";
  // the lowering starts at the measured posture: no pull towards the plan
  const double knee0 = rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)];
  const double hip0 = rig.tm().joint_angle_rad[JointIndex(kLeft, kHip)];
  ASSERT_LT(knee0, knee_start - 0.2) << "the knees had extended";
  EXPECT_NEAR(rig.tm().knee_ref_rad[kLeft], knee0, 1e-4);
  EXPECT_NEAR(rig.tm().hip_ref_rad[kLeft], hip0, 1e-4);
  // minimum jerk in the hip height over T = 1.875 dh / v (peak speed v), at least 1 s
  const double dh = std::fabs(ThighHeight(knee_start) - ThighHeight(knee0));
  const double period_s = std::fmax(1.0, 1.875 * dh / p.stop_lowering_speed_mps);
  const int half = static_cast<int>(std::lround(0.5 * period_s * 1000.0));
  double peak_mps = 0.0;
  double prev_h = ThighHeight(rig.tm().knee_ref_rad[kLeft]);
  const auto lower = [&](int periods, bool on_seat = false) {
    for (int i = 0; i < periods; ++i) {
      rig.FollowReferences();
      // back on the seat: it takes his weight, his feet carry only his legs
      if (on_seat) {
        for (int s = 0; s < kNumSides; ++s) rig.scene().foot_load_N[s] = 0.75 * p.total_mass_kg;
      }
      rig.Step();
      const double h = ThighHeight(rig.tm().knee_ref_rad[kLeft]);
      peak_mps = std::fmax(peak_mps, (prev_h - h) / 1e-3);
      EXPECT_LE(h, prev_h + 1e-6) << "only down";
      prev_h = h;
      EXPECT_EQ(rig.phase(), Phase::kSitToStand) << "no phase taken while stopped";
    }
  };
  // half-way in time, half-way in height (h(0.5) = 0.5) and in hip angle
  lower(half - 1);
  EXPECT_NEAR(ThighHeight(rig.tm().knee_ref_rad[kLeft]),
              0.5 * (ThighHeight(knee0) + ThighHeight(knee_start)), 2e-3);
  EXPECT_NEAR(rig.tm().hip_ref_rad[kLeft], 0.5 * (hip0 + hip_start), 5e-3);
  // at the end the posture he rose from
  lower(half + 10);
  EXPECT_NEAR(rig.tm().knee_ref_rad[kLeft], knee_start, 2e-3);
  EXPECT_NEAR(rig.tm().knee_ref_rad[kRight], knee_start, 2e-3);
  EXPECT_NEAR(rig.tm().hip_ref_rad[kLeft], hip_start, 2e-3);
  EXPECT_GT(peak_mps, 0.9 * p.stop_lowering_speed_mps) << "the bound is what sets T";
  EXPECT_LE(peak_mps, 1.01 * p.stop_lowering_speed_mps);
  // on the seat: the knees and ankles hand over to the seated output over seat_decay_us (as
  // phase 4) and stay there: ankles 0, the knees cancelling the spring, r (F0 + k r theta)
  // (41 N m at 90 deg); the hips go on holding his trunk (stop_seated_hip_hold)
  // (only once the seat carries him: the feet unloaded)
  lower(Periods(p.seat_debounce_us) + Periods(p.seat_decay_us) + 100, true);
  const double knee = rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)];
  const double spring = p.knee_spring_arm_m *
                        (p.knee_spring_preload_N + p.knee_spring_stiffness_N_per_m *
                                                       p.knee_spring_arm_m * knee);
  for (int side = 0; side < kNumSides; ++side) {
    EXPECT_NEAR(rig.last().torque_cmd_Nm[JointIndex(side, kAnkle)], 0.0, 1e-3) << side;
    EXPECT_NEAR(rig.last().torque_cmd_Nm[JointIndex(side, kKnee)], spring, 0.05) << side;
  }
  ExpectSeatedHipsHoldTheTrunk(&rig, p);
  EXPECT_EQ(rig.tm().reaction, Reaction::kLower);
  EXPECT_EQ(rig.tm().fault_bits, static_cast<uint32_t>(kFaultEstop)) << "still latched";
  // released and restarted: he is seated (phase 0), the start must re-arm, and he is still
  // leaning (the rig's scene): no new rise
  rig.scene().estop = false;
  rig.Run(10);
  EXPECT_EQ(rig.phase(), Phase::kSitToStand) << "no automatic resume";
  rig.scene().restart = true;
  rig.Step();
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  rig.scene().restart = false;
  rig.scene() = LeanScene(p.total_mass_kg);
  rig.Run(3000);
  EXPECT_EQ(rig.phase(), Phase::kSitting) << "no start without re-arming";
}

TEST(ProtectiveStop, EstopMidDescentContinuesTheDescentNoFasterThanTheBound) {
  const Params p = Lowering();
  Rig rig(p);
  ASSERT_TRUE(rig.StandUp());
  const auto ask = [](Rig& r) {
    r.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) r.scene().foot_cop_m[s] = AskToSitCop();
  };
  rig.Run(700, ask);
  ASSERT_EQ(rig.phase(), Phase::kStandToSit);
  // the lean first, then 1 s of knee plan
  rig.Run(3000, [](Rig& r) { r.FollowReferences(); });
  ASSERT_EQ(rig.phase(), Phase::kStandToSit);
  const double knee_at_stop = rig.tm().knee_ref_rad[kLeft];
  rig.scene().estop = true;
  double peak_mps = 0.0;
  double prev_h = ThighHeight(knee_at_stop);
  for (int i = 0; i < 20000; ++i) {
    rig.FollowReferences();
    // on the seat (the knee at the angle he rose from): it takes his weight
    if (rig.shown()[JointIndex(kLeft, kKnee)] > Measured(M_PI / 2)) {
      for (int s = 0; s < kNumSides; ++s) rig.scene().foot_load_N[s] = 0.75 * p.total_mass_kg;
    }
    rig.Step();
    ASSERT_EQ(rig.phase(), Phase::kStandToSit) << "no phase taken while stopped";
    const double h = ThighHeight(rig.tm().knee_ref_rad[kLeft]);
    // (in the period the E-stop is seen the plan has already run that period at its own pace)
    if (i > 0) peak_mps = std::fmax(peak_mps, (prev_h - h) / 1e-3);
    prev_h = h;
  }
  EXPECT_EQ(rig.tm().reaction, Reaction::kLower);
  // the descent went on, to the knee angle the rise began from (LeanScene's 90 deg)
  EXPECT_GT(rig.tm().knee_ref_rad[kLeft], knee_at_stop + 0.3);
  EXPECT_NEAR(rig.tm().knee_ref_rad[kLeft], Measured(M_PI / 2) + p.descent_knee_extra_rad, 2e-3);
  EXPECT_LE(peak_mps, 1.01 * p.stop_lowering_speed_mps);
  EXPECT_GT(peak_mps, 0.9 * p.stop_lowering_speed_mps) << "the 9 s plan's peak is above it";
  // and handed over to the seated output, the hips holding his trunk
  for (int side = 0; side < kNumSides; ++side) {
    EXPECT_NEAR(rig.last().torque_cmd_Nm[JointIndex(side, kAnkle)], 0.0, 1e-3) << side;
  }
  ExpectSeatedHipsHoldTheTrunk(&rig, p);
}

TEST(ProtectiveStop, ChairMissingFreezesTheDescentInsteadOfLowering) {
  Rig rig(Lowering());
  ASSERT_TRUE(rig.StandUp());
  rig.Run(700, [](Rig& r) {
    r.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) r.scene().foot_cop_m[s] = AskToSitCop();
  });
  ASSERT_EQ(rig.phase(), Phase::kStandToSit);
  // the knees 0.2 rad past their references while he descends: beyond the seat
  std::array<double, kNumSides> knee{};
  for (int i = 0; i < 20000 && (rig.tm().fault_bits & kFaultDescentOverrun) == 0; ++i) {
    rig.FollowReferences(3.0);
    for (int s = 0; s < kNumSides; ++s) {
      const int k = JointIndex(s, kKnee);
      knee[s] = rig.phase() == Phase::kStandToSit ? rig.tm().knee_ref_rad[s] + 0.2
                                                  : knee[s] + 0.5e-3;
      rig.scene().angle_rad[k] = knee[s];
    }
    rig.Step();
  }
  ASSERT_NE(rig.tm().fault_bits & kFaultDescentOverrun, 0U);
  const auto ref = rig.tm().knee_ref_rad;
  rig.Run(2000);
  EXPECT_EQ(rig.tm().knee_ref_rad, ref) << "held, not lowered further";
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
}

TEST(ProtectiveStop, LoweringFromALockedKneeUnwindsItsReference) {
  Params lowering = DefaultParams();
  lowering.stop_lowers_rise = true;
  Rig rig(lowering);
  rig.SitThenStart();
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  // the knees do not move; the hips follow
  const int n = PeriodsUntil(rig, kFaultTrackingError, 5000, nullptr, false);
  ASSERT_GT(n, 0);
  ExpectHoldWithOnly(rig, 0, Reaction::kLower);
  // the knee PD had wound up against the locked joint: the reference ran > 20 deg ahead,
  // 400 N m/rad x 0.35 rad, so the command sits at the knee's 60 N m limit
  const auto wound = rig.last().torque_cmd_Nm;
  for (int side = 0; side < kNumSides; ++side) {
    EXPECT_NEAR(wound[JointIndex(side, kKnee)], -DefaultParams().torque_limit_Nm[kKnee], 1.0);
  }
  // the stop lowers him back to the posture the rise began from, starting at the measured
  // one: the knees never left it, so their reference is the measured angle from then on
  // and stays there, the wind-up is gone (the command falls to the gravity and spring terms)
  rig.Run(1000);
  for (int side = 0; side < kNumSides; ++side) {
    const int k = JointIndex(side, kKnee);
    EXPECT_NEAR(rig.tm().knee_ref_rad[side], rig.tm().joint_angle_rad[k], 2e-3) << side;
    EXPECT_LT(std::fabs(rig.last().torque_cmd_Nm[k]), std::fabs(wound[k]) - 20.0) << side;
  }
  const auto ref = rig.tm().knee_ref_rad;
  rig.Run(1000);
  EXPECT_EQ(rig.tm().knee_ref_rad, ref);
  EXPECT_EQ(rig.phase(), Phase::kSitToStand) << "no phase change";
  EXPECT_EQ(rig.tm().reaction, Reaction::kLower);
}

}  // namespace
}  // namespace halemu::fw
