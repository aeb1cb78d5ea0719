// SPDX-License-Identifier: MIT
// The phase machine driven through Step by recorded-style synthetic sequences: each
// transition fires when and only when its condition has held for its debounce time; a
// forward lean without a weight shift, coughs and single noisy samples do not start a
// transfer; the cycle repeats.
#include "halemu/fw/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rig.hpp"

namespace halemu::fw {
namespace {

using test::LeanScene;
using test::Rig;
using test::Scene;
using test::SeatedScene;

int Periods(uint32_t us) { return static_cast<int>(us / DefaultParams().control_period_us); }

TEST(PhaseSequence, StartFiresExactlyAfterTheDebounceTime) {
  Rig rig;
  rig.Run(1500);  // seated, arming
  ASSERT_EQ(rig.phase(), Phase::kSitting);
  ASSERT_EQ(rig.tm().fault_bits, 0U);
  ASSERT_TRUE(rig.tm().start_conditions & 16U) << "armed";
  // the lean holds; the trunk filter needs a moment, so find the first period where all
  // four conditions are true, then count the debounce from there
  rig.scene() = LeanScene();
  int all_true_at = -1;
  int started_at = -1;
  for (int i = 0; i < 3000 && started_at < 0; ++i) {
    rig.Step();
    if (all_true_at < 0 && (rig.tm().start_conditions & 15U) == 15U) all_true_at = i;
    if (rig.phase() == Phase::kSitToStand) started_at = i;
  }
  ASSERT_GE(all_true_at, 0);
  ASSERT_GE(started_at, 0);
  const int debounce = Periods(DefaultParams().start_debounce_us);
  EXPECT_EQ(started_at - all_true_at, debounce - 1);
}

TEST(PhaseSequence, ForwardLeanWithoutWeightShiftDoesNotStart) {
  Rig rig;
  rig.Run(1500);
  // reaching forward: trunk and hip lean, feet loaded as when seated, COP near the ankle
  Scene reach = SeatedScene();
  for (int side = 0; side < kNumSides; ++side) reach.angle_rad[JointIndex(side, kHip)] = M_PI / 2 + 0.6;
  rig.scene() = reach;
  rig.Run(10000);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  // lean plus a COP shift without the load rising (weight on the bars): still no start
  for (int side = 0; side < kNumSides; ++side) reach.foot_cop_m[side] = 0.12;
  rig.scene() = reach;
  rig.Run(5000);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  // lean plus load without the COP moving forward (2 cm short of the start threshold): no
  // start
  for (int side = 0; side < kNumSides; ++side) {
    reach.foot_cop_m[side] = DefaultParams().start_cop_m - 0.02;
    reach.foot_load_N[side] = 0.5 * 5.0 * 81.0;
  }
  rig.scene() = reach;
  rig.Run(5000);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  EXPECT_EQ(rig.tm().fault_bits, 0U);
}

TEST(PhaseSequence, WeightShiftWithoutLeanDoesNotStart) {
  // a spasm pushing the feet into the floor: COP and load up, trunk upright
  Rig rig;
  rig.Run(1500);
  Scene push = LeanScene();
  for (int side = 0; side < kNumSides; ++side) push.angle_rad[JointIndex(side, kHip)] = M_PI / 2;
  rig.scene() = push;
  rig.Run(5000);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
}

TEST(PhaseSequence, BurstsShorterThanTheDebounceDoNotStart) {
  Rig rig;
  rig.Run(3000);
  // a cough or a spasm: the full pattern for 80 % of the debounce, then seated 1 s, repeated;
  // and single noisy samples of the full pattern at random
  const int burst = Periods(DefaultParams().start_debounce_us) * 8 / 10;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coin(0, 19);
  for (int k = 0; k < 8; ++k) {
    rig.scene() = LeanScene();
    rig.Run(burst);
    rig.scene() = SeatedScene();
    rig.Run(1000, [&](Rig& r) { r.scene() = coin(rng) == 0 ? LeanScene() : SeatedScene(); });
    ASSERT_EQ(rig.phase(), Phase::kSitting) << "burst " << k;
  }
}

TEST(PhaseSequence, NoStartBeforeArmingAfterPowerUp) {
  // leaning at power-up: the conditions must first be absent for rearm_us
  Rig rig;
  rig.scene() = LeanScene();
  rig.Run(5000);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
  EXPECT_EQ(rig.tm().start_conditions & 16U, 0U);
}

// The descent's wearer: tracks the references with 3 N/kg on his feet; with a chair, once his
// knees pass `seat_knee_rad` the seat takes his weight and his feet carry only his legs
// (1.5 N/kg); seat_knee_rad < 0: no chair.
void DescendTowards(Rig& r, double seat_knee_rad) {
  r.FollowReferences(3.0);
  const double knee = r.shown()[JointIndex(kLeft, kKnee)];
  if (seat_knee_rad >= 0.0 && knee > seat_knee_rad) {
    for (int side = 0; side < kNumSides; ++side) {
      r.scene().foot_load_N[side] = 0.5 * 1.5 * r.params().total_mass_kg;
    }
  }
}

// Stands up, then asks to sit: COP 2 cm beyond the back of the region, past the standing
// settle time and the debounce. Returns whether phase 3 began.
bool StandThenAskToSit(Rig& rig) {
  if (!rig.StandUp()) return false;
  const uint32_t push_periods =
      (DefaultParams().stand_settle_us + DefaultParams().sit_debounce_us) / 1000U;
  rig.Run(static_cast<int>(push_periods), [](Rig& r) {
    r.FollowReferences();
    for (int side = 0; side < kNumSides; ++side) {
      r.scene().foot_cop_m[side] = DefaultParams().cop_ref_m - DefaultParams().sit_cop_back_m - 0.02;
    }
  });
  return rig.phase() == Phase::kStandToSit;
}

TEST(PhaseSequence, FullCycleRepeats) {
  Rig rig;
  std::vector<Phase> seen;
  auto record = [&]() {
    if (seen.empty() || seen.back() != rig.phase()) seen.push_back(rig.phase());
  };
  for (int cycle = 0; cycle < 2; ++cycle) {
    rig.scene() = SeatedScene();
    for (int i = 0; i < 1500; ++i) { rig.Step(); record(); }
    rig.scene() = LeanScene();
    for (int i = 0; i < 2000 && rig.phase() == Phase::kSitting; ++i) { rig.Step(); record(); }
    // rising and standing with perfect tracking, COP on its reference
    for (int i = 0; i < 12000 && rig.phase() != Phase::kStanding; ++i) {
      rig.FollowReferences();
      rig.Step();
      record();
    }
    for (int i = 0; i < 2000; ++i) { rig.FollowReferences(); rig.Step(); record(); }
    ASSERT_EQ(rig.phase(), Phase::kStanding) << "cycle " << cycle;
    // he pushes on the bars: COP 2 cm beyond the back of the region until the descent begins
    for (int i = 0; i < 5000 && rig.phase() == Phase::kStanding; ++i) {
      rig.FollowReferences();
      for (int side = 0; side < kNumSides; ++side) {
        rig.scene().foot_cop_m[side] = DefaultParams().cop_ref_m - DefaultParams().sit_cop_back_m - 0.02;
      }
      rig.Step();
      record();
    }
    // descending with perfect tracking onto the seat he rose from, the decay, seated
    const double seat_knee = rig.state().knee_at_rise_start_rad[kLeft] + 0.02;
    for (int i = 0; i < 20000 && rig.phase() != Phase::kSitting; ++i) {
      DescendTowards(rig, seat_knee);
      rig.Step();
      record();
    }
    ASSERT_EQ(rig.tm().fault_bits, 0U) << "cycle " << cycle;
  }
  const std::vector<Phase> expected = {
      Phase::kSitting, Phase::kSitToStand, Phase::kStanding, Phase::kStandToSit,
      Phase::kSeating, Phase::kSitting,    Phase::kSitToStand, Phase::kStanding,
      Phase::kStandToSit, Phase::kSeating, Phase::kSitting};
  EXPECT_EQ(seen, expected);
}

TEST(PhaseSequence, StandingNeedsTheKneeStraightForTheDebounce) {
  Rig rig;
  rig.SitThenStart();
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  // follow the rise until the knee reference is near th2, then hold the knees just above it
  const double th2 = DefaultParams().stand_knee_rad;
  while (rig.tm().knee_ref_rad[kLeft] > th2 + 0.02) {
    rig.FollowReferences();
    rig.Step();
  }
  rig.Run(1000, [&](Rig& r) {
    r.FollowReferences();
    for (int side = 0; side < kNumSides; ++side) {
      r.scene().angle_rad[JointIndex(side, kKnee)] = th2 + 0.02;
    }
  });
  EXPECT_EQ(rig.phase(), Phase::kSitToStand);
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  // below th2: standing after exactly the debounce, counted from the first sample below
  int below = -1;
  int n = 0;
  while (rig.phase() == Phase::kSitToStand && n < 1000) {
    rig.FollowReferences();
    for (int side = 0; side < kNumSides; ++side) {
      rig.scene().angle_rad[JointIndex(side, kKnee)] = th2 - 0.02;
    }
    rig.Step();
    if (below < 0 && rig.shown()[JointIndex(kLeft, kKnee)] < th2 - 1e-3) below = n;
    ++n;
  }
  ASSERT_GE(below, 0);
  EXPECT_NEAR(n - below, Periods(DefaultParams().stand_debounce_us), 2);
}

TEST(PhaseSequence, SitIntentNeedsTheCopOutsideTheRegionForTheDebounce) {
  Rig rig;
  ASSERT_TRUE(rig.StandUp());
  const double ref = DefaultParams().cop_ref_m;
  // inside the region (just): stays standing
  rig.Run(3000, [&](Rig& r) {
    r.FollowReferences();
    for (int side = 0; side < kNumSides; ++side) r.scene().foot_cop_m[side] = ref - 0.030;
  });
  EXPECT_EQ(rig.phase(), Phase::kStanding);
  // a short push (cough): stays standing
  rig.Run(300, [&](Rig& r) {
    r.FollowReferences();
    for (int side = 0; side < kNumSides; ++side) r.scene().foot_cop_m[side] = ref + 0.07;
  });
  rig.Run(500, [&](Rig& r) { r.FollowReferences(); });
  EXPECT_EQ(rig.phase(), Phase::kStanding);
  // a deliberate push forward beyond the region: descent after the debounce
  int n = 0;
  while (rig.phase() == Phase::kStanding && n < 3000) {
    rig.FollowReferences();
    for (int side = 0; side < kNumSides; ++side) rig.scene().foot_cop_m[side] = ref + 0.07;
    rig.Step();
    ++n;
  }
  EXPECT_EQ(n, Periods(DefaultParams().sit_debounce_us));
  EXPECT_EQ(rig.phase(), Phase::kStandToSit);
}

TEST(PhaseSequence, WithSeatEvidenceSeatingBeginsOnTheSeatAndTorqueDecaysSmoothly) {
  Params evidence = DefaultParams();
  evidence.seat_evidence_required = true;
  Rig rig(evidence);
  ASSERT_TRUE(StandThenAskToSit(rig));
  const float knee_start = rig.state().knee_at_rise_start_rad[kLeft];
  // the buttocks touch 0.02 rad past the angle he rose from
  const double seat_knee = knee_start + 0.02;
  for (int i = 0; i < 30000 && rig.phase() == Phase::kStandToSit; ++i) {
    DescendTowards(rig, seat_knee);
    rig.Step();
  }
  ASSERT_EQ(rig.phase(), Phase::kSeating);
  // the decay begins once the seat carries him: on the seat, within the two debounces
  // (50 ms each) of the seat search's 0.15 rad/s past it
  EXPECT_GT(rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)], seat_knee);
  EXPECT_LT(rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)], seat_knee + 0.02);
  // the decay weight falls monotonically from 1 to 0; commands move by at most the rate limit
  float last_decay = 1.0F;
  std::array<float, kNumJoints> last_cmd = rig.last().torque_cmd_Nm;
  const float step = DefaultParams().torque_rate_limit_Nm_per_s[0] * 1e-3F + 1e-4F;
  while (rig.phase() == Phase::kSeating) {
    rig.FollowReferences(3.0);
    rig.Step();
    if (rig.phase() != Phase::kSeating) break;
    EXPECT_LE(rig.tm().decay, last_decay + 1e-6F);
    last_decay = rig.tm().decay;
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LE(std::fabs(rig.last().torque_cmd_Nm[j] - last_cmd[j]), step);
    }
    last_cmd = rig.last().torque_cmd_Nm;
  }
  EXPECT_LT(last_decay, 0.01F);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
}

TEST(PhaseSequence, WithoutASeatTheDescentStopsAtTheSearchEndAndHoldsWithBit20) {
  // W5 chair missing: the knees reach the seat's angle and the search goes on past it, but
  // his feet keep carrying him. The torques must not decay (no phase 4): the descent stops
  // at the search's end (plan end + seat_search_knee_extra_rad), bit 20 latches after
  // seat_search_wait_us there, and the references stay frozen (a hold)
  Params p = DefaultParams();
  p.seat_evidence_required = true;
  Rig rig(p);
  ASSERT_TRUE(StandThenAskToSit(rig));
  bool decayed = false;
  int n = 0;
  for (; n < 30000 && (rig.tm().fault_bits & kFaultDescentOverrun) == 0; ++n) {
    DescendTowards(rig, -1.0);
    rig.Step();
    decayed = decayed || rig.phase() != Phase::kStandToSit || rig.tm().decay < 1.0F;
  }
  ASSERT_NE(rig.tm().fault_bits & kFaultDescentOverrun, 0U) << "no seat, no fault";
  EXPECT_FALSE(decayed) << "the torques decayed with no seat under him";
  EXPECT_EQ(rig.tm().reaction, Reaction::kHold);
  // stopped past the seat's angle, at most the search's end beyond the plan, and with the hip
  // at most seat_search_depth_m below the seat's height (+ 1 cm: the synthetic body follows
  // its references at 1.5 rad/s). Seat height: l1 cos(ankle) + l2 cos(ankle - knee)
  const double end = rig.state().knee_plan[kLeft].end_rad;
  for (int side = 0; side < kNumSides; ++side) {
    EXPECT_GT(rig.tm().knee_ref_rad[side], end) << side;
    EXPECT_LE(rig.tm().knee_ref_rad[side], end + p.seat_search_knee_extra_rad + 1e-3) << side;
  }
  const auto hip_height = [&](double ankle, double knee) {
    return p.shank_length_m * std::cos(ankle) + p.thigh_length_m * std::cos(ankle - knee);
  };
  const double seat_m = hip_height(0.0, rig.state().knee_at_rise_start_rad[kLeft]);
  EXPECT_NEAR(rig.state().hip_height_at_rise_start_m, seat_m, 2e-3);
  const double now_m =
      hip_height(rig.shown()[JointIndex(kLeft, kAnkle)], rig.shown()[JointIndex(kLeft, kKnee)]);
  EXPECT_GT(now_m, seat_m - p.seat_search_depth_m - 0.01);
  EXPECT_LT(now_m, seat_m) << "he went below the seat's height looking for it";
  const auto ref = rig.tm().knee_ref_rad;
  const auto hip_ref = rig.tm().hip_ref_rad;
  rig.Run(3000, [](Rig& r) { DescendTowards(r, -1.0); });
  EXPECT_EQ(rig.phase(), Phase::kStandToSit);
  EXPECT_EQ(rig.tm().knee_ref_rad, ref) << "held, not lowered further";
  EXPECT_EQ(rig.tm().hip_ref_rad, hip_ref);
  EXPECT_FLOAT_EQ(rig.tm().decay, 1.0F);
}

TEST(PhaseSequence, ASeatFoundDuringTheSearchStillSeatsHim) {
  // the chair a little lower than the one he rose from: the seat search finds it
  // 0.06 rad past the plan's end, the feet unload and phase 4 begins with no fault
  Params p = DefaultParams();
  p.seat_evidence_required = true;
  Rig rig(p);
  ASSERT_TRUE(StandThenAskToSit(rig));
  const double seat_knee = rig.state().knee_plan[kLeft].end_rad + 0.06;
  for (int i = 0; i < 30000 && rig.phase() == Phase::kStandToSit; ++i) {
    DescendTowards(rig, seat_knee);
    rig.Step();
  }
  EXPECT_EQ(rig.phase(), Phase::kSeating);
  EXPECT_EQ(rig.tm().fault_bits, 0U);
  EXPECT_GT(rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)], seat_knee);
}

TEST(PhaseSequence, NoNewStartRightAfterSittingDown) {
  Rig rig;
  ASSERT_TRUE(StandThenAskToSit(rig));
  const double seat_knee = rig.state().knee_at_rise_start_rad[kLeft] + 0.02;
  for (int i = 0; i < 40000 && rig.phase() != Phase::kSitting; ++i) {
    DescendTowards(rig, seat_knee);
    rig.Step();
  }
  ASSERT_EQ(rig.phase(), Phase::kSitting);
  // still leaning with the weight forward after sitting: not armed, no start
  rig.scene() = LeanScene();
  rig.Run(5000);
  EXPECT_EQ(rig.phase(), Phase::kSitting);
}

TEST(References, KneeReferenceInStepRespectsTheSpeedLimitAndStartsWhereTheKneeIs) {
  Rig rig;
  rig.SitThenStart();
  ASSERT_EQ(rig.phase(), Phase::kSitToStand);
  // the reference starts at the measured knee (no jump at phase entry)
  EXPECT_NEAR(rig.tm().knee_ref_rad[kLeft], rig.tm().joint_angle_rad[JointIndex(kLeft, kKnee)],
              0.01);
  const double limit = DefaultParams().knee_ref_speed_max_rad_s;
  float prev = rig.tm().knee_ref_rad[kLeft];
  double peak = 0.0;
  int n = 0;
  // through the rise and 1 s into standing (the hand-over must not jump)
  int standing = 0;
  while (standing < 1000 && n < 20000) {
    if (rig.phase() == Phase::kStanding) ++standing;
    rig.FollowReferences();
    rig.Step();
    const double v = std::fabs(rig.tm().knee_ref_rad[kLeft] - prev) / 1e-3;
    peak = std::fmax(peak, v);
    prev = rig.tm().knee_ref_rad[kLeft];
    ++n;
  }
  EXPECT_EQ(rig.phase(), Phase::kStanding);
  EXPECT_LE(peak, limit * 1.001);
  EXPECT_GT(peak, 0.5 * limit);
}

TEST(GravitySharing, UpperBodyShareFollowsTheFootLoadsWithinItsClamp) {
  Rig rig;
  ASSERT_TRUE(rig.StandUp());
  // 70 % of the load on the left foot: the share follows (low-passed), hip torques too
  const double total = 7.0 * 81.0;
  rig.Run(2000, [&](Rig& r) {
    r.FollowReferences();
    r.scene().foot_load_N[kLeft] = 0.7 * total;
    r.scene().foot_load_N[kRight] = 0.3 * total;
  });
  EXPECT_NEAR(rig.tm().load_share[kLeft], 0.7, 0.01);
  EXPECT_NEAR(rig.tm().load_share[kLeft] + rig.tm().load_share[kRight], 1.0, 1e-6);
  // the more loaded leg compensates more of the upper body
  EXPECT_LT(rig.tm().gravity_torque_Nm[JointIndex(kLeft, kHip)],
            rig.tm().gravity_torque_Nm[JointIndex(kRight, kHip)]);
  // 95 % on one foot: clamped at 1 - load_share_min
  rig.Run(2000, [&](Rig& r) {
    r.FollowReferences();
    r.scene().foot_load_N[kLeft] = 0.05 * total;
    r.scene().foot_load_N[kRight] = 0.95 * total;
  });
  EXPECT_NEAR(rig.tm().load_share[kRight], 1.0 - DefaultParams().load_share_min, 0.01);
}

TEST(StandingKnee, BoundedIntegralRemovesASteadyKneeErrorAndIsReleasedInTheDescent) {
  Rig rig;
  ASSERT_TRUE(rig.StandUp());
  const Params p = DefaultParams();
  // the knees sag 0.1 rad below their reference and stay there
  auto sag = [](Rig& r) {
    r.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) {
      r.scene().angle_rad[JointIndex(s, kKnee)] = r.tm().knee_ref_rad[s] + 0.1;
    }
  };
  rig.Run(200, sag);  // the synthetic knee gets there at 1.5 rad/s
  const float before = rig.state().knee_integral_Nm[kLeft];
  rig.Run(500, sag);
  const float after = rig.state().knee_integral_Nm[kLeft];
  // ki * error * t = 150 * 0.1 * 0.5 = 7.5 N m more extension
  EXPECT_NEAR(after - before, -p.knee_ki_Nm_per_rad_s * 0.1 * 0.5, 0.2);
  rig.Run(3000, sag);
  EXPECT_NEAR(rig.state().knee_integral_Nm[kLeft], -p.knee_integral_max_Nm, 1e-3);
  // descent (he moves his COP 2 cm beyond the sit threshold behind the reference): released
  // towards zero
  rig.Run(3000, [&p](Rig& r) {
    r.FollowReferences();
    for (int s = 0; s < kNumSides; ++s) {
      r.scene().foot_cop_m[s] = p.cop_ref_m - p.sit_cop_back_m - 0.02;
    }
  });
  ASSERT_NE(rig.phase(), Phase::kStanding);
  EXPECT_NEAR(rig.state().knee_integral_Nm[kLeft], 0.0, 1e-3);
}

TEST(SeatedOutput, UntilTheSelfTestOnlyTheKneeSpringIsCancelledAndNothingElseIsEnabled) {
  // (after a passed self-test phase 0 also holds the posture: seated_hold_test.cpp)
  Rig rig;
  rig.Run(400);
  for (int side = 0; side < kNumSides; ++side) {
    EXPECT_FALSE(rig.last().enable[JointIndex(side, kHip)]);
    EXPECT_FALSE(rig.last().enable[JointIndex(side, kAnkle)]);
    EXPECT_TRUE(rig.last().enable[JointIndex(side, kKnee)]);
    // +r (F0 + k r theta) at 90 deg, 41.1 N m flexion
    EXPECT_NEAR(rig.last().torque_cmd_Nm[JointIndex(side, kKnee)],
                0.03 * (123.6 + 26480.0 * 0.03 * rig.tm().joint_angle_rad[JointIndex(side, kKnee)]),
                0.05);
  }
}

}  // namespace
}  // namespace halemu::fw
