// SPDX-License-Identifier: MIT
// The link to the power units lost and back (bit 24), and partial torque loss (bit 25):
// docs/safety.md, "Link resume" and the faults table. The units here behave as
// docs/devices.md says a unit with timeout_action hold does: no command for 50 ms, it holds
// the torque it was giving (plus its own position loop), reports status 1 and disabled;
// an enable = true command takes it back.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "halemu/fw/controller.hpp"
#include "rig.hpp"

namespace halemu::fw {
namespace {

using test::Rig;

constexpr int kKneeR = 4;
constexpr uint32_t kUnitCommandTimeoutPeriods = 50;  // the units' 50 ms at 1 kHz

int Periods(uint32_t us) { return static_cast<int>(us / DefaultParams().control_period_us); }

/// The most one period's command may change under the firmware's own rate limit, N m.
float RateStepNm(int j) {
  const Params p = DefaultParams();
  return p.torque_rate_limit_Nm_per_s[j] * static_cast<float>(p.control_period_us) * 1e-6F;
}

class StandingLink : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(rig.StandUp());
    ASSERT_EQ(rig.tm().fault_bits, 0U);
    held_Nm = rig.last().torque_cmd_Nm;
  }
  /// Units holding: status 1, disabled, the current of `torque` (N m per joint).
  static void Holding(Inputs& in, const std::array<float, kNumJoints>& torque) {
    const Params p = DefaultParams();
    for (int j = 0; j < kNumJoints; ++j) {
      in.power_unit[j].status.fault_code = kUnitFaultCodeCommandTimeout;
      in.power_unit[j].status.enabled = false;
      in.power_unit[j].current_A = torque[j] / p.torque_per_current_Nm_per_A[j];
    }
  }
  Rig rig;
  std::array<float, kNumJoints> held_Nm{};
};

TEST_F(StandingLink, CommandsLostTheHoldingUnitsAreFollowedThenTakenBackWithoutATorqueStep) {
  // 50 ms: the commands do not arrive, the units keep the last one they had
  const auto last = held_Nm;
  const Params p = DefaultParams();
  for (uint32_t i = 0; i < kUnitCommandTimeoutPeriods; ++i) {
    rig.FollowReferences();
    rig.Step([&](Inputs& in) {
      for (int j = 0; j < kNumJoints; ++j) {
        in.power_unit[j].current_A = last[j] / p.torque_per_current_Nm_per_A[j];
        in.power_unit[j].status.enabled = true;
      }
    });
  }
  // then 150 ms of their watchdog's hold, its position loop adding 5 N m to every joint
  // (the posture sank a little): the firmware must not switch them off, and commands
  // the torque they give
  std::array<float, kNumJoints> hold{};
  for (int j = 0; j < kNumJoints; ++j) hold[j] = last[j] + 5.0F;
  for (int i = 0; i < 150; ++i) {
    rig.FollowReferences();
    rig.Step([&](Inputs& in) { Holding(in, hold); });
    ASSERT_EQ(rig.tm().fault_bits & kFaultUnitReported, 0U) << "period " << i;
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_TRUE(rig.last().enable[j]) << "joint " << j << " period " << i;
      ASSERT_NEAR(rig.last().torque_cmd_Nm[j], hold[j], 0.02) << "joint " << j;
    }
  }
  EXPECT_NE(rig.tm().fault_bits & kFaultLinkLost, 0U);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
  // the link is back: the units take the command (the rig's units follow it exactly)
  std::array<float, kNumJoints> prev = rig.last().torque_cmd_Nm;
  float max_step = 0.0F;
  int periods_to_law = -1;
  const int blend = Periods(p.link_resume_blend_us);
  for (int i = 0; i < 2 * blend; ++i) {
    rig.FollowReferences();
    rig.Step();
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_TRUE(rig.last().enable[j]) << "joint " << j;
      max_step = std::fmax(max_step, std::fabs(rig.last().torque_cmd_Nm[j] - prev[j]));
    }
    prev = rig.last().torque_cmd_Nm;
    bool at_law = true;
    for (int j = 0; j < kNumJoints; ++j) {
      at_law = at_law && std::fabs(rig.last().torque_cmd_Nm[j] - hold[j]) > 4.5F;
    }
    if (at_law && periods_to_law < 0) periods_to_law = i + 1;
  }
  // a raised cosine of 5 N m over the blend: at most pi/2 x 5 N m / blend per period
  // (the step it replaces is the 5 N m at once, or a rate-limited ramp of 0.8 N m/period)
  EXPECT_LE(max_step, 1.6F * 5.0F / static_cast<float>(blend) + 0.01F);
  EXPECT_LT(max_step, RateStepNm(kKneeR));
  // it reaches the law's torques only near the blend's end (cosine past 90 %: 0.8 blend)
  ASSERT_GT(periods_to_law, 0);
  EXPECT_GE(periods_to_law, blend * 7 / 10);
  EXPECT_LE(periods_to_law, blend + 1);
  // held standing, reported, no automatic resume
  EXPECT_EQ(rig.phase(), Phase::kStanding);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
  EXPECT_NE(rig.tm().fault_bits & kFaultLinkLost, 0U);
  EXPECT_EQ(rig.tm().fault_bits & (kFaultUnitReported | kFaultTorqueTracking), 0U);
}

TEST_F(StandingLink, ABabbledBusSilencesEveryUnitAndNoneIsSwitchedOff) {
  const Params p = DefaultParams();
  uint32_t age = 0;
  // 200 ms: neither way gets through; the firmware hears nothing
  for (int i = 0; i < 200; ++i) {
    age += p.control_period_us;
    rig.FollowReferences();
    rig.Step([&](Inputs& in) {
      // (every node behind the babbler: the units, the shoes, the accelerometer)
      for (int j = 0; j < kNumJoints; ++j) {
        in.power_unit[j].fresh = false;
        in.power_unit[j].age_us = age;
      }
      for (int side = 0; side < kNumSides; ++side) {
        in.shoe[side].fresh = false;
        in.shoe[side].age_us = age;
      }
      in.accel.fresh = false;
      in.accel.age_us = age;
      in.estop = i > 50;  // the e-stop panel's timeout reads as a press
    });
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_TRUE(rig.last().enable[j]) << "joint " << j << " period " << i;
      // what they were last heard giving
      ASSERT_NEAR(rig.last().torque_cmd_Nm[j], held_Nm[j], 0.02) << "joint " << j;
    }
  }
  EXPECT_NE(rig.tm().fault_bits & kFaultUnitTimeout, 0U);
  EXPECT_NE(rig.tm().fault_bits & kFaultLinkLost, 0U);
  EXPECT_EQ(rig.tm().joint_off_mask, 0U);
  // back: the first frame of each node is rejected (its alive counter jumped), then one
  // period of status 1 (holding), then taken back
  age += p.control_period_us;
  rig.FollowReferences();
  rig.Step([&](Inputs& in) {
    // (as the platform reports it: a frame arrived, rejected, the age restarted)
    for (int j = 0; j < kNumJoints; ++j) {
      in.power_unit[j].fresh = true;
      in.power_unit[j].comm_error = true;
      in.power_unit[j].age_us = 0;
    }
    for (int side = 0; side < kNumSides; ++side) {
      in.shoe[side].fresh = false;
      in.shoe[side].comm_error = true;
      in.shoe[side].age_us = age;
    }
    in.estop = true;
  });
  rig.FollowReferences();
  rig.Step([&](Inputs& in) { Holding(in, held_Nm); in.estop = true; });
  for (int j = 0; j < kNumJoints; ++j) EXPECT_TRUE(rig.last().enable[j]) << j;
  rig.scene().estop = true;
  rig.Run(1000, [](Rig& r) { r.FollowReferences(); });
  for (int j = 0; j < kNumJoints; ++j) EXPECT_TRUE(rig.last().enable[j]) << j;
  EXPECT_EQ(rig.tm().fault_bits & kFaultUnitReported, 0U);
  EXPECT_EQ(rig.tm().joint_fault_mask, 0U) << "the pots are trusted again";
  EXPECT_EQ(rig.phase(), Phase::kStanding);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
}

TEST_F(StandingLink, AJointThatMovedWhileTheLinkWasGoneIsNoRunawayWhenItComesBack) {
  // the units hold on their own while the bus babbles, and his knees still move 0.05 rad
  // in the 200 ms (0.25 rad/s, a slow sag): the first angle back is that motion's, not one
  // period's (as one period's it read 4.7 rad/s, a runaway, and both knees were switched
  // off mid-rise: link-resume.yaml, B9 at rise + 1.0 s)
  const Params p = DefaultParams();
  uint32_t age = 0;
  const std::array<int, 2> knees{JointIndex(kLeft, kKnee), JointIndex(kRight, kKnee)};
  for (int i = 0; i < 200; ++i) {
    age += p.control_period_us;
    for (int k : knees) rig.scene().angle_rad[k] -= 0.05 / 200.0;
    rig.Step([&](Inputs& in) {
      for (int j = 0; j < kNumJoints; ++j) {
        in.power_unit[j].fresh = false;
        in.power_unit[j].age_us = age;
      }
    });
  }
  ASSERT_NE(rig.tm().fault_bits & kFaultLinkLost, 0U);
  rig.Step([&](Inputs& in) { Holding(in, held_Nm); });
  rig.Run(300, nullptr, nullptr);
  EXPECT_EQ(rig.tm().fault_bits & kFaultJointSpeed, 0U);
  for (int k : knees) EXPECT_TRUE(rig.last().enable[k]) << "knee " << k;
  EXPECT_EQ(rig.tm().joint_off_mask, 0U);
}

TEST_F(StandingLink, OneSilentUnitIsStillThatUnitsFaultAndSwitchedOff) {
  uint32_t age = 0;
  rig.Run(20, [](Rig& r) { r.FollowReferences(); }, [&](Inputs& in) {
    age += 1000;
    in.power_unit[kKneeR].fresh = false;
    in.power_unit[kKneeR].age_us = age;
  });
  EXPECT_NE(rig.tm().fault_bits & kFaultUnitTimeout, 0U);
  EXPECT_EQ(rig.tm().fault_bits & kFaultLinkLost, 0U);
  EXPECT_FALSE(rig.last().enable[kKneeR]);
}

TEST_F(StandingLink, UnitsThatRebootedDuringTheSilenceAreNotResumed) {
  uint32_t age = 0;
  rig.Run(200, [](Rig& r) { r.FollowReferences(); }, [&](Inputs& in) {
    age += 1000;
    for (int j = 0; j < kNumJoints; ++j) {
      in.power_unit[j].fresh = false;
      in.power_unit[j].age_us = age;
    }
  });
  // they answer again, rebooted: no fault code, disabled, no current
  const Params p = DefaultParams();
  int n = 0;
  for (; n < 100 && (rig.tm().fault_bits & kFaultUnitReported) == 0; ++n) {
    rig.FollowReferences();
    rig.Step([](Inputs& in) {
      for (int j = 0; j < kNumJoints; ++j) {
        in.power_unit[j].status.enabled = false;
        in.power_unit[j].current_A = 0.0F;
      }
    });
  }
  EXPECT_LE(n, Periods(p.unit_disabled_debounce_us) + 1);
  EXPECT_EQ(rig.tm().joint_off_mask, 0x3F);
  rig.Run(500, [](Rig& r) { r.FollowReferences(); });
  for (int j = 0; j < kNumJoints; ++j) EXPECT_FALSE(rig.last().enable[j]) << j;
}

TEST(SeatedLink, AUnitWhoseWatchdogRanSeatedIsTakenBackIntoTheSeatedHold) {
  // seated, as standing: the unit its watchdog has is not switched off (that would end its
  // hold and let the knee spring straighten that knee), it is commanded with the torque it
  // gives; the other units hold him seated (phase 0's safe state)
  Rig rig;
  rig.Run(1500);
  const float given_Nm = rig.last().torque_cmd_Nm[1];
  rig.Step([](Inputs& in) {
    in.power_unit[1].status.fault_code = kUnitFaultCodeCommandTimeout;
    in.power_unit[1].status.enabled = false;
  });
  EXPECT_NE(rig.tm().fault_bits & kFaultLinkLost, 0U);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
  EXPECT_EQ(rig.tm().joint_off_mask, 0U);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_TRUE(rig.last().enable[j]) << j;
  EXPECT_NEAR(rig.last().torque_cmd_Nm[1], given_Nm, 0.01F);
}

TEST(SeatedLink, WithoutTheSeatedFaultHoldAUnitWhoseWatchdogRanIsSwitchedOffWithTheRest) {
  Params p = DefaultParams();
  p.seated_fault_hold = false;
  Rig rig(p);
  rig.Run(1500);
  rig.Step([](Inputs& in) {
    in.power_unit[1].status.fault_code = kUnitFaultCodeCommandTimeout;
    in.power_unit[1].status.enabled = false;
  });
  EXPECT_NE(rig.tm().fault_bits & kFaultLinkLost, 0U);
  EXPECT_EQ(rig.tm().reaction, Reaction::kTorqueOff);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_FALSE(rig.last().enable[j]) << j;
}

TEST(TransferLink, LinkLostMidRiseLowersHimWithTheUnitsTakenBackNotOff) {
  Rig rig;
  rig.SitThenStart();
  rig.Run(600, [](Rig& r) { r.FollowReferences(); });
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  const auto hold = rig.last().torque_cmd_Nm;
  const Params p = DefaultParams();
  rig.Run(150, [](Rig& r) { r.FollowReferences(); }, [&](Inputs& in) {
    for (int j = 0; j < kNumJoints; ++j) {
      in.power_unit[j].status.fault_code = kUnitFaultCodeCommandTimeout;
      in.power_unit[j].status.enabled = false;
      in.power_unit[j].current_A = hold[j] / p.torque_per_current_Nm_per_A[j];
    }
  });
  // (session 11: while the units hold on their own nothing is decided, a hold; decided when
  // they are back: 0.6 s into the rise, the short way is down, lowered)
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_TRUE(rig.last().enable[j]) << j;
  rig.Run(1000, [](Rig& r) { r.FollowReferences(); });
  EXPECT_EQ(rig.phase(), Phase::kSitToStand) << "no phase transition under the stop";
  EXPECT_EQ(rig.tm().reaction, Reaction::kLower);
  EXPECT_EQ(rig.tm().fault_bits & kFaultUnitReported, 0U);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_TRUE(rig.last().enable[j]) << j;
}

// --- partial torque loss -------------------------------------------------------------------

/// Standing, the right knee sagging 0.08 rad below its reference so that it must push.
float SagKnee(Rig* rig) {
  rig->Run(50, [](Rig& r) {
    r.FollowReferences();
    r.scene().angle_rad[kKneeR] += 0.08;
  });
  return rig->last().torque_cmd_Nm[kKneeR];
}

TEST(PartialTorque, AKneeAtHalfItsCommandIsFlaggedWithinTheDebounceAndKeptWorking) {
  Rig rig;
  ASSERT_TRUE(rig.StandUp());
  const Params p = DefaultParams();
  const float cmd = SagKnee(&rig);
  ASSERT_GE(std::fabs(cmd), p.partial_torque_min_Nm);
  int n = 0;
  for (; n < 500 && (rig.tm().fault_bits & kFaultPartialTorque) == 0; ++n) {
    rig.Step([&](Inputs& in) {
      const auto& last = rig.last();
      in.power_unit[kKneeR].current_A =
          0.5F * last.torque_cmd_Nm[kKneeR] / p.torque_per_current_Nm_per_A[kKneeR];
    });
  }
  EXPECT_GE(n, Periods(p.partial_torque_debounce_us));
  EXPECT_LE(n, Periods(p.partial_torque_debounce_us) + 1);
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
  EXPECT_TRUE(rig.last().enable[kKneeR]) << "a weak unit still helps: kept on";
  EXPECT_EQ(rig.tm().joint_off_mask, 0U);
}

TEST(PartialTorque, AUnitAtEightyPercentIsWithinTheToleranceAndNotFlagged) {
  Rig rig;
  ASSERT_TRUE(rig.StandUp());
  const Params p = DefaultParams();
  SagKnee(&rig);
  rig.Run(1000, nullptr, [&](Inputs& in) {
    in.power_unit[kKneeR].current_A =
        0.8F * rig.last().torque_cmd_Nm[kKneeR] / p.torque_per_current_Nm_per_A[kKneeR];
  });
  EXPECT_EQ(rig.tm().fault_bits & kFaultPartialTorque, 0U);
}

TEST(PartialTorque, ASmallCommandIsNotJudged) {
  // below partial_torque_min_Nm nothing is judged: with the floor raised above the hip's
  // standing command in this rig (15 N m), a hip delivering nothing is not bit 25
  Params p = DefaultParams();
  p.partial_torque_min_Nm = 20.0F;
  Rig rig(p);
  ASSERT_TRUE(rig.StandUp());
  const int hip = 0;
  ASSERT_LT(std::fabs(rig.last().torque_cmd_Nm[hip]), p.partial_torque_min_Nm);
  ASSERT_GT(std::fabs(rig.last().torque_cmd_Nm[hip]), DefaultParams().partial_torque_min_Nm);
  rig.Run(500, [](Rig& r) { r.FollowReferences(); },
          [](Inputs& in) { in.power_unit[hip].current_A = 0.0F; });
  EXPECT_EQ(rig.tm().fault_bits & kFaultPartialTorque, 0U);
}

/// Sitting down (phase 3, 1.5 s in), then the right knee's current at half its command until
/// bit 25: returns the reaction then, after 200 more periods.
Reaction WeakKneeInTheDescent(const Params& p) {
  Rig rig(p);
  if (!rig.StandUp()) return Reaction::kNone;
  const double sit_cop = p.cop_ref_m - p.sit_cop_back_m - 0.02;
  rig.Run(700, [&](Rig& r) {
    r.FollowReferences();
    for (int side = 0; side < kNumSides; ++side) r.scene().foot_cop_m[side] = sit_cop;
  });
  if (rig.phase() != Phase::kStandToSit) return Reaction::kNone;
  rig.Run(800, [](Rig& r) { r.FollowReferences(); });
  const auto weak = [&](Inputs& in) {
    in.power_unit[kKneeR].current_A =
        0.5F * rig.last().torque_cmd_Nm[kKneeR] / p.torque_per_current_Nm_per_A[kKneeR];
  };
  for (int i = 0; i < 3000 && (rig.tm().fault_bits & kFaultPartialTorque) == 0; ++i) {
    rig.FollowReferences();
    rig.Step(weak);
  }
  if ((rig.tm().fault_bits & kFaultPartialTorque) == 0) return Reaction::kNone;
  rig.Run(200, [](Rig& r) { r.FollowReferences(); }, weak);
  EXPECT_TRUE(rig.last().enable[kKneeR]);
  EXPECT_EQ(rig.phase(), Phase::kStandToSit);
  return rig.tm().reaction;
}

TEST(PartialTorque, AWeakKneeSittingDownLetsTheDescentGoOnSlowlyInsteadOfHoldingHalfWay) {
  EXPECT_EQ(WeakKneeInTheDescent(DefaultParams()), Reaction::kLower);
  Params hold = DefaultParams();
  hold.partial_torque_lowers_descent = false;
  EXPECT_EQ(WeakKneeInTheDescent(hold), Reaction::kHold);
}

}  // namespace
}  // namespace halemu::fw
