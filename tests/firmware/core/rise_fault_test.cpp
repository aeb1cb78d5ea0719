// SPDX-License-Identifier: MIT
// Finish or lower (issue 21; docs/safety.md, "Finish or lower"): the decision from his state,
// the reaction it gives, the free knee's ankle and the standing test, on hand-made states.
#include "halemu/fw/rise_fault.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "halemu/fw/controller.hpp"
#include "halemu/fw/model.hpp"
#include "halemu/fw/step_context.hpp"

namespace halemu::fw::step {
namespace {

constexpr float kG = 9.81F;
const int kKneeL = JointIndex(kLeft, kKnee);
const int kKneeR = JointIndex(kRight, kKnee);
const int kHipL = JointIndex(kLeft, kHip);
const int kAnkleL = JointIndex(kLeft, kAnkle);
const int kAnkleR = JointIndex(kRight, kAnkle);

Params FinishParams() {
  Params p = DefaultParams();
  p.rise_fault_finish = true;
  return p;
}

/// Late in the rise: knees 15 deg, hips 20 deg, shanks 3 deg forward; the feet carry
/// `load_fraction` of his weight with the COP at `cop_m`, both shoes healthy.
struct LateRise {
  Params p = FinishParams();
  State s{};
  Derived d{};
  LateRise(float cop_m, float load_fraction) {
    s.phase = Phase::kSitToStand;
    s.shoe[kLeft].has_sample = true;
    s.shoe[kRight].has_sample = true;
    s.knee_plan[kLeft].duration_s = 2.7F;
    for (int side = 0; side < kNumSides; ++side) {
      d.angle_rad[JointIndex(side, kHip)] = 0.35F;
      d.angle_rad[JointIndex(side, kKnee)] = 0.26F;
      d.angle_rad[JointIndex(side, kAnkle)] = 0.05F;
    }
    d.angle_ok.fill(true);
    d.own_angle.fill(true);
    d.cop_ok = true;
    d.cop.total_N = load_fraction * p.total_mass_kg * kG;
    d.cop.foot_load_N = {0.5F * d.cop.total_N, 0.5F * d.cop.total_N};
    d.cop.x_cop_m = cop_m;
  }
  /// The right knee unit switched off by its own fault (bit 6).
  void KneeOff() {
    s.supervisor.fault_bits |= kFaultTorqueTracking;
    s.supervisor.unit_fault_mask |= Bit(kKneeR);
    s.supervisor.joint_off_mask |= Bit(kKneeR);
  }
  /// The stop FaultReaction plans (rising: it lowers him, stop_lowers_rise; standing: it
  /// holds), then the finish on it.
  ReactionPlan Stop() const {
    ReactionPlan r;
    r.hold = true;
    r.lower = s.phase == Phase::kSitToStand;
    r.inhibit_start = true;
    r.reaction = r.lower ? Reaction::kLower : Reaction::kHold;
    ApplyRiseFinish(s, &r);
    return r;
  }
};

// (the posture's model CoM, computed here from the same body model the law uses, must be
// over the pads for the cases below to mean what they say)
TEST(RiseFault, ThePostureOfTheLateRiseHasItsModelCoMOverTheFeet) {
  LateRise x(0.05F, 0.9F);
  const float com_m = MeanModelCom(x.p, x.d);
  EXPECT_GT(com_m, x.p.pad_x_m[kHeel] + x.p.rise_finish_margin_m);
  EXPECT_LT(com_m, x.p.pad_x_m[kToe] - x.p.rise_finish_margin_m);
}

TEST(RiseFault, OverHisFeetNeedsTheLoadTheCopAndTheModelCoMInsideThePads) {
  EXPECT_TRUE(OverHisFeet(FinishParams(), LateRise(0.05F, 0.9F).d, LateRise(0.05F, 0.9F).s));
  // the COP behind the heel pads (-0.05 m)
  LateRise heel(-0.055F, 0.9F);
  EXPECT_FALSE(OverHisFeet(heel.p, heel.d, heel.s));
  LateRise toe(0.185F, 0.9F);
  EXPECT_FALSE(OverHisFeet(toe.p, toe.d, toe.s));
  // half his weight on the feet (6 N/kg asked): the seat or his arms carry the rest
  LateRise light(0.05F, 0.5F);
  EXPECT_FALSE(OverHisFeet(light.p, light.d, light.s));
  // the COP forward (his arms pull him) but the posture's CoM behind the heels: just off the
  // seat, knees 75 deg, hips 85 deg, shanks upright
  LateRise early(0.05F, 0.9F);
  for (int side = 0; side < kNumSides; ++side) {
    early.d.angle_rad[JointIndex(side, kHip)] = 1.5F;
    early.d.angle_rad[JointIndex(side, kKnee)] = 1.3F;
    early.d.angle_rad[JointIndex(side, kAnkle)] = 0.0F;
  }
  ASSERT_LT(MeanModelCom(early.p, early.d), early.p.pad_x_m[kHeel]);
  EXPECT_FALSE(OverHisFeet(early.p, early.d, early.s));
  // a shoe faulted: no COP to judge by
  LateRise shoe(0.05F, 0.9F);
  shoe.s.supervisor.shoe_fault_mask = 1;
  EXPECT_FALSE(OverHisFeet(shoe.p, shoe.d, shoe.s));
}

TEST(RiseFault, FinishingRidesOneKneeOffButNotTwoNorAHipNorALostPot) {
  const Derived d = LateRise(0.05F, 0.9F).d;
  EXPECT_TRUE(FinishCapable(d, 0));
  EXPECT_TRUE(FinishCapable(d, Bit(kKneeR)));
  EXPECT_FALSE(FinishCapable(d, static_cast<uint8_t>(Bit(kKneeR) | Bit(kKneeL))));
  EXPECT_FALSE(FinishCapable(d, Bit(kHipL)));
  EXPECT_FALSE(FinishCapable(d, Bit(kAnkleR)));
  Derived lost = d;
  lost.angle_ok[kAnkleL] = false;
  EXPECT_FALSE(FinishCapable(lost, Bit(kKneeR)));
}

TEST(RiseFault, AKneeOffOverHisFeetFinishesTheRiseStatedInhibitStart) {
  LateRise x(0.05F, 0.9F);
  x.KneeOff();
  DecideRiseFault(x.p, x.d, &x.s);
  ASSERT_TRUE(x.s.supervisor.rise_finish);
  const ReactionPlan r = x.Stop();
  EXPECT_FALSE(r.hold);  // the references run on
  EXPECT_FALSE(r.lower);
  EXPECT_TRUE(r.inhibit_start);
  EXPECT_EQ(r.reaction, Reaction::kInhibitStart);
  // arrived standing: 1 s of standing's own references, then the hold
  x.s.phase = Phase::kStanding;
  x.s.time_in_phase_us = 500000;
  DecideRiseFault(x.p, x.d, &x.s);
  EXPECT_FALSE(x.Stop().hold);
  x.s.time_in_phase_us = 1000000;
  EXPECT_TRUE(x.Stop().hold);
  EXPECT_EQ(x.Stop().reaction, Reaction::kHold);
}

TEST(RiseFault, TheSameKneeOffBehindHisFeetOrWithTheSwitchOffIsLowered) {
  LateRise behind(-0.055F, 0.9F);
  behind.KneeOff();
  DecideRiseFault(behind.p, behind.d, &behind.s);
  EXPECT_FALSE(behind.s.supervisor.rise_finish);
  EXPECT_TRUE(behind.Stop().lower);
  LateRise off(0.05F, 0.9F);
  off.p.rise_fault_finish = false;
  off.KneeOff();
  DecideRiseFault(off.p, off.d, &off.s);
  EXPECT_FALSE(off.s.supervisor.rise_finish);
  EXPECT_EQ(off.Stop().reaction, Reaction::kLower);
}

TEST(RiseFault, ALaterFaultFinishingCannotRideIsLoweredAndTheDecisionIsNotTakenAgain) {
  LateRise x(0.05F, 0.9F);
  x.KneeOff();
  DecideRiseFault(x.p, x.d, &x.s);
  ASSERT_TRUE(x.s.supervisor.rise_finish);
  x.s.supervisor.fault_bits |= kFaultPotRange;  // a pot lost on the way up
  DecideRiseFault(x.p, x.d, &x.s);
  EXPECT_FALSE(x.s.supervisor.rise_finish);
  EXPECT_TRUE(x.Stop().lower);
  // (a sensor fault first: decided once, lowered)
  LateRise pot(0.05F, 0.9F);
  pot.s.supervisor.fault_bits = kFaultPotJump;
  DecideRiseFault(pot.p, pot.d, &pot.s);
  EXPECT_TRUE(pot.s.supervisor.rise_fault_decided);
  EXPECT_FALSE(pot.s.supervisor.rise_finish);
  // the faults cleared (a restart): forgotten
  x.s.supervisor.fault_bits = 0;
  DecideRiseFault(x.p, x.d, &x.s);
  EXPECT_FALSE(x.s.supervisor.rise_fault_decided);
}

TEST(RiseFault, WithoutTheStandingConditionThePlanRunOutHoldsHimInPhaseOne) {
  LateRise x(0.05F, 0.9F);
  x.KneeOff();
  DecideRiseFault(x.p, x.d, &x.s);
  x.s.plan_time_us = 3500000;  // 2.7 s plan + 0.8 s: not yet
  DecideRiseFault(x.p, x.d, &x.s);
  EXPECT_FALSE(x.Stop().hold);
  x.s.plan_time_us = 3700000;  // + 1 s
  DecideRiseFault(x.p, x.d, &x.s);
  const ReactionPlan r = x.Stop();
  EXPECT_TRUE(r.hold);
  EXPECT_FALSE(r.lower);
  EXPECT_EQ(r.reaction, Reaction::kHold);
}

// the ankles' torque shared by the feet's loads: the same COP under both feet (foot
// statics: x_cop = -tau / F), the sum the law's two ankles would give
TEST(RiseFault, TheFreeKneesAnkleTakesItsFootsShareOfTheAnklesTorque) {
  LateRise x(0.05F, 0.9F);
  x.KneeOff();
  DecideRiseFault(x.p, x.d, &x.s);
  x.d.cop.foot_load_N = {570.0F, 30.0F};
  std::array<float, kNumJoints> tau{};
  tau[kAnkleL] = 20.0F;
  tau[kAnkleR] = -7.0F;  // what the CoM law through the free knee asked: replaced
  FinishAnkles(x.p, x.d, x.s, &tau);
  EXPECT_NEAR(tau[kAnkleL] + tau[kAnkleR], 40.0F, 1e-4F);
  EXPECT_NEAR(tau[kAnkleL] / 570.0F, tau[kAnkleR] / 30.0F, 1e-6F);
  // the shanks apart: the free knee's ankle pulled towards the other's angle
  x.d.angle_rad[kAnkleR] = x.d.angle_rad[kAnkleL] - 0.1F;
  tau = {};
  tau[kAnkleL] = 20.0F;
  FinishAnkles(x.p, x.d, x.s, &tau);
  EXPECT_NEAR(tau[kAnkleR], 2.0F + 0.1F * x.p.ankle_hold_kp_Nm_per_rad, 1e-3F);
  // not finishing: untouched
  LateRise plain(0.05F, 0.9F);
  std::array<float, kNumJoints> same{};
  same[kAnkleR] = -7.0F;
  FinishAnkles(plain.p, plain.d, plain.s, &same);
  EXPECT_FLOAT_EQ(same[kAnkleR], -7.0F);
}

TEST(RiseFault, TheStandingTestJudgesTheKneeThatWorks) {
  LateRise x(0.05F, 0.9F);
  x.d.angle_rad[kKneeL] = 0.05F;
  x.d.angle_rad[kKneeR] = 0.30F;
  EXPECT_FLOAT_EQ(StandingKneeRad(x.d, x.s, 0.30F), 0.30F);
  x.KneeOff();
  DecideRiseFault(x.p, x.d, &x.s);
  EXPECT_FLOAT_EQ(StandingKneeRad(x.d, x.s, 0.30F), 0.05F);
}

TEST(RiseFault, TheHealthyLegCarriesTheFreeKneesShare) {
  LateRise x(0.05F, 0.9F);
  x.KneeOff();
  DecideRiseFault(x.p, x.d, &x.s);
  x.s.load_share_left = 0.5F;
  x.s.supervisor.finish_share_left = 0.5F;
  for (int i = 0; i < 5000; ++i) ShareOffKnee(x.p, 1000, &x.s);  // 5 s of 1 ms periods
  EXPECT_NEAR(x.s.load_share_left, x.p.rise_finish_leg_share, 1e-3F);
}

/// The early rise posture (knees 75 deg, hips 85 deg, shanks upright: the model CoM
/// behind the heels), the rise begun knees 90 deg: the hip height's fraction of the rise
/// comes from these.
void EarlyPosture(LateRise* x) {
  for (int side = 0; side < kNumSides; ++side) {
    x->d.angle_rad[JointIndex(side, kHip)] = 1.5F;
    x->d.angle_rad[JointIndex(side, kKnee)] = 1.3F;
    x->d.angle_rad[JointIndex(side, kAnkle)] = 0.0F;
  }
  std::array<float, kNumJoints> seated{};
  for (int side = 0; side < kNumSides; ++side) seated[JointIndex(side, kKnee)] = 1.57F;
  x->s.hip_height_at_rise_start_m = HipHeight(x->p, seated);
}

TEST(RiseFault, TheLinksFaultsWaitForTheUnitsThenAWholeControllerFinishesOnceAQuarterUp) {
  // bit 24 and a unit timeout first seen while the link was lost; the units adrift: held,
  // undecided
  LateRise x(0.05F, 0.9F);
  EarlyPosture(&x);
  // (the knee at 1.3 rad of the 1.57 it rose from: the hip height's fraction by hand)
  const float frac = RiseHeightFraction(x.p, x.d, x.s);
  const float expect =
      (x.p.shank_length_m + x.p.thigh_length_m * std::cos(1.3F) - x.s.hip_height_at_rise_start_m) /
      (x.p.shank_length_m + x.p.thigh_length_m - x.s.hip_height_at_rise_start_m);
  ASSERT_NEAR(frac, expect, 1e-4F);
  ASSERT_GT(frac, x.p.rise_finish_link_min_height_fraction);
  Inputs in;
  x.d.active_bits = kFaultLinkLost | kFaultUnitTimeout;
  NoteLinkFaults(in, x.d, &x.s);
  x.s.supervisor.fault_bits = kFaultLinkLost | kFaultUnitTimeout;
  ASSERT_TRUE(LinkFaultsOnly(x.s.supervisor));
  for (auto& link : x.s.supervisor.unit_link) link.adrift = true;
  DecideRiseFault(x.p, x.d, &x.s);
  EXPECT_FALSE(x.s.supervisor.rise_fault_decided);
  const ReactionPlan held = x.Stop();
  EXPECT_TRUE(held.hold);
  EXPECT_FALSE(held.lower) << "no lowering planned while nothing reaches the units";
  EXPECT_EQ(held.reaction, Reaction::kHold);
  // every unit back: decided now; behind his heels, but the controller is whole: finished
  for (auto& link : x.s.supervisor.unit_link) link.adrift = false;
  ASSERT_FALSE(OverHisFeet(x.p, x.d, x.s));
  DecideRiseFault(x.p, x.d, &x.s);
  EXPECT_TRUE(x.s.supervisor.rise_fault_decided);
  EXPECT_TRUE(x.s.supervisor.rise_finish);
  // the same below a quarter of the way up: lowered (the shorter way)
  LateRise low(0.05F, 0.9F);
  EarlyPosture(&low);
  low.p.rise_finish_link_min_height_fraction = frac + 0.01F;
  low.s.supervisor.fault_bits = kFaultLinkLost;
  DecideRiseFault(low.p, low.d, &low.s);
  EXPECT_TRUE(low.s.supervisor.rise_fault_decided);
  EXPECT_FALSE(low.s.supervisor.rise_finish);
}

TEST(RiseFault, APressedEstopIsNeverTheLinksAndAUnitsOwnFaultIsNot) {
  LateRise x(0.05F, 0.9F);
  Inputs in;
  in.estop = true;  // heard pressed (the panel not silent)
  x.d.active_bits = kFaultLinkLost | kFaultEstop;
  NoteLinkFaults(in, x.d, &x.s);
  x.s.supervisor.fault_bits = kFaultLinkLost | kFaultEstop;
  EXPECT_FALSE(LinkFaultsOnly(x.s.supervisor));
  // the panel silent with the link: the link's
  LateRise y(0.05F, 0.9F);
  in.estop_silent = true;
  y.d.active_bits = kFaultLinkLost | kFaultEstop;
  NoteLinkFaults(in, y.d, &y.s);
  y.s.supervisor.fault_bits = kFaultLinkLost | kFaultEstop;
  EXPECT_TRUE(LinkFaultsOnly(y.s.supervisor));
  // a unit's own fault with it: not only the link's
  y.s.supervisor.fault_bits |= kFaultTorqueTracking;
  EXPECT_FALSE(LinkFaultsOnly(y.s.supervisor));
}

}  // namespace
}  // namespace halemu::fw::step
