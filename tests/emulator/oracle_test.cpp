// SPDX-License-Identifier: MIT
// The oracle's support and landing rules on hand-made truth (emulator/plant/src/oracle.cpp):
// a spell of the CoM behind the heels that the seat right under him ends gently is the seat
// catching him; a sag onto the seat from higher up, a spell ending off the seat and a landing
// faster than the fall threshold are not (docs/validation.md, com_supported and no_fall).
// Every expected figure is counted by hand from the constructed sequence: 1 ms periods, the
// 50 ms debounce of com_supported (a spell of N periods counts N - 49 of them: the debounce
// holds from the 50th period on), the 20 ms one of the fast-descent fall.
#include <gtest/gtest.h>

#include <string>

#include "halemu/emu/oracle.hpp"

namespace halemu::emu {
namespace {

constexpr double kSeatZ_m = 0.560;  // pelvis height at which the seat takes him

Scenario Judged() {
  Scenario s;
  s.pass.com_supported = true;
  s.pass.no_fall = true;
  s.start.posture = StartSpec::Posture::kStanding;  // (no transfer_started event to skip)
  return s;
}

/// Drives an oracle one 1 ms period at a time with the soak's landing as seen in the plant:
/// feet loaded [-0.05, 0.18] m, bars 91 N (55 N back, 36 N up), the firmware in phase 4.
struct Driver {
  Oracle oracle{Judged(), {-0.35, -0.09, -0.70}, {2.09, 2.36, 0.44}};
  PlantTruth t;
  int phase = 4;          // as the firmware shows it
  bool lowering = false;  // the firmware shows a stop that lowers him (reaction LOWER)
  Driver() {
    t.support_heel_x_m = -0.05;
    t.support_toe_x_m = 0.18;
    t.arms.force_x_N = -55.0;
    t.arms.force_z_N = 36.0;
    t.com_m.x() = -0.040;  // over the heels
    t.pelvis_m.z() = kSeatZ_m + 0.02;
    t.sole_load_N = {300.0, 300.0};
    t.q_rad = {1.9, 1.6, 0.2, 1.9, 1.6, 0.2};  // just above the seat: not standing
  }
  void Step(int periods) {
    for (int k = 0; k < periods; ++k) {
      t.t_us += 1000;
      oracle.Observe(t, phase, lowering);
    }
  }
  /// Descends at `speed` m/s for `periods` (the pelvis moves speed * 1 mm a period).
  void Descend(double speed_mps, int periods) {
    t.pelvis_velocity_mps.z() = -speed_mps;
    for (int k = 0; k < periods; ++k) {
      t.pelvis_m.z() -= speed_mps * 0.001;
      Step(1);
    }
  }
  /// The seat takes him: seat force `first_N` then `after_N` for 400 ms, at rest.
  void Land(double first_N, double peak_N, double after_N) {
    t.pelvis_velocity_mps.z() = -0.05;  // the seat brakes him within the period
    t.seat_force_N = first_N;
    Step(1);
    t.pelvis_velocity_mps.z() = 0.0;
    t.seat_force_N = peak_N;
    Step(1);
    t.seat_force_N = after_N;
    Step(400);
  }
  const Verdict& Get(const std::string& name) const {
    static std::vector<Verdict> v;
    v = oracle.Verdicts();
    for (const Verdict& x : v) {
      if (x.name == name) return x;
    }
    ADD_FAILURE() << name;
    return v.front();
  }
  std::string Kinds() const {
    std::string out;
    for (const OracleEvent& e : oracle.Events()) out += (out.empty() ? "" : " ") + e.kind;
    return out;
  }
};

TEST(OracleSeatCatch, BehindTheHeelsJustAboveTheSeatAndLandedGentlyIsTheSeatsSupport) {
  // GIVEN the soak's landing: 20 ms over the heels, then the CoM 1.0 cm behind them with
  // 91 N on the bars, the pelvis going down at 0.2 m/s from 1.5 cm above where the seat
  // takes him: 75 periods off the support
  Driver d;
  d.t.pelvis_m.z() = kSeatZ_m + 0.015;
  d.Step(20);
  d.t.com_m.x() = -0.060;
  d.Descend(0.2, 75);
  d.Land(700.0, 907.0, 450.0);
  // THEN the 75 - 49 = 26 ms beyond the debounce are the seat catching him, not a loss of
  // support: com_supported passes, the spell is reported as com_onto_seat, the landing at
  // 0.2 m/s is no fall and its peak (907 N) is the landing's
  const OracleSummary& s = d.oracle.Summary();
  EXPECT_NEAR(s.com_unsupported_s, 0.0, 1e-12);
  EXPECT_NEAR(s.seat_caught_s, 0.026, 1e-9);
  EXPECT_EQ(s.seat_catches, 1);
  EXPECT_TRUE(d.Get("com_supported").pass);
  EXPECT_TRUE(d.Get("no_fall").pass);
  EXPECT_EQ(s.landings, 1);
  EXPECT_NEAR(s.max_landing_speed_mps, 0.2, 1e-12);
  EXPECT_NEAR(s.max_landing_seat_force_N, 907.0, 1e-12);
  EXPECT_EQ(d.Kinds(), "com_onto_seat seated landing");
  EXPECT_NE(d.oracle.Events().front().detail.find("1.5 cm lower at 0.20 m/s"), std::string::npos)
      << d.oracle.Events().front().detail;
}

TEST(OracleSeatCatch, ASagOntoTheSeatFromFiveCentimetresIsALossOfSupport) {
  // GIVEN the same, but the spell begins 5 cm above the seat: 0.05 m / 0.2 m/s = 250 periods
  Driver d;
  d.t.pelvis_m.z() = kSeatZ_m + 0.05;
  d.Step(20);
  d.t.com_m.x() = -0.060;
  d.Descend(0.2, 250);
  d.Land(700.0, 800.0, 450.0);
  // THEN the gentle landing does not excuse it (the seat was not right under him): 250 - 49
  // = 201 ms unsupported, com_supported fails, the event stays com_unsupported
  const OracleSummary& s = d.oracle.Summary();
  EXPECT_NEAR(s.com_unsupported_s, 0.201, 1e-9);
  EXPECT_EQ(s.seat_catches, 0);
  EXPECT_FALSE(d.Get("com_supported").pass);
  EXPECT_NEAR(d.Get("com_supported").value, 0.201, 1e-9);
  EXPECT_TRUE(d.Get("no_fall").pass);
  EXPECT_EQ(d.Kinds(), "com_unsupported seated landing");
  EXPECT_NE(d.oracle.Events().front().detail.find("5.0 cm lower"), std::string::npos);
}

TEST(OracleSeatCatch, AHardLandingIsAFallAndNoCatch) {
  // GIVEN 1.0 cm at 0.2 m/s (50 periods), then 10 periods at 0.6 m/s (0.6 cm: 1.6 cm in all,
  // within the catch height) onto the seat: faster than the 0.5 m/s fall threshold, but for
  // 10 ms only, under the fast-descent rule's 20 ms
  Driver d;
  d.t.pelvis_m.z() = kSeatZ_m + 0.016;
  d.Step(20);
  d.t.com_m.x() = -0.060;
  d.Descend(0.2, 50);
  d.Descend(0.6, 10);
  d.Land(1500.0, 2500.0, 450.0);
  // THEN the landing itself is the fall (fall_hard_landing: 0.6 m/s at contact, no debounce),
  // and the spell, 60 - 49 = 11 ms, stays unsupported: both verdicts fail
  const OracleSummary& s = d.oracle.Summary();
  EXPECT_EQ(s.falls, 1);
  EXPECT_EQ(s.hard_landings, 1);
  EXPECT_NEAR(s.max_landing_speed_mps, 0.6, 1e-12);
  EXPECT_FALSE(d.Get("no_fall").pass);
  EXPECT_NEAR(s.com_unsupported_s, 0.011, 1e-9);
  EXPECT_FALSE(d.Get("com_supported").pass);
  EXPECT_EQ(d.Kinds(), "com_unsupported seated fall_hard_landing landing");
}

TEST(OracleSeatCatch, ASpellThatEndsOffTheSeatStaysCounted) {
  // GIVEN 80 periods behind the heels just above the seat, then the CoM back over the feet
  // and no landing
  Driver d;
  d.t.pelvis_m.z() = kSeatZ_m + 0.01;
  d.Step(20);
  d.t.com_m.x() = -0.060;
  d.Step(80);
  d.t.com_m.x() = -0.040;
  d.Step(50);
  // THEN 80 - 49 = 31 ms unsupported, as before the seat rule
  EXPECT_NEAR(d.oracle.Summary().com_unsupported_s, 0.031, 1e-9);
  EXPECT_FALSE(d.Get("com_supported").pass);
  EXPECT_EQ(d.oracle.Summary().landings, 0);
  EXPECT_NE(d.oracle.Events().front().detail.find("ended off the seat"), std::string::npos);
}

TEST(OracleSeatCatch, ACatchLeavesAnEarlierSpellsTimeExactlyAsItWas) {
  // GIVEN a spell that ends off the seat (80 periods: 31 ms counted), then the soak's caught
  // landing (75 periods)
  Driver d;
  d.t.pelvis_m.z() = kSeatZ_m + 0.015;
  d.Step(20);
  d.t.com_m.x() = -0.060;
  d.Step(80);
  d.t.com_m.x() = -0.040;
  d.Step(20);
  const double before = d.oracle.Summary().com_unsupported_s;
  d.t.com_m.x() = -0.060;
  d.Descend(0.2, 75);
  d.Land(700.0, 800.0, 450.0);
  // THEN the first spell's 31 ms stay, to the bit, and the catch's 26 ms are the seat's
  EXPECT_NEAR(before, 0.031, 1e-9);
  EXPECT_EQ(d.oracle.Summary().com_unsupported_s, before);
  EXPECT_NEAR(d.oracle.Summary().seat_caught_s, 0.026, 1e-9);
  EXPECT_EQ(d.Kinds(), "com_unsupported com_onto_seat seated landing");
}

TEST(OracleSeatCatch, ASpellStillOpenWhenTheRunEndsStaysCounted) {
  // GIVEN 70 periods behind the heels and the run ends before any seat contact
  Driver d;
  d.Step(20);
  d.t.com_m.x() = -0.060;
  d.Descend(0.1, 70);
  // THEN 70 - 49 = 21 ms unsupported: no seat has caught him
  EXPECT_NEAR(d.oracle.Summary().com_unsupported_s, 0.021, 1e-9);
  EXPECT_FALSE(d.Get("com_supported").pass);
}

TEST(OracleLanding, TheStartOnTheSeatIsNoLandingAndASitIsOne) {
  // GIVEN he starts seated (500 N), rises (the seat unloaded), and sits again at 0.3 m/s
  Driver d;
  d.t.seat_force_N = 500.0;
  d.Step(10);
  d.t.seat_force_N = 0.0;
  d.Step(100);
  d.Descend(0.3, 5);
  d.Land(600.0, 650.0, 500.0);
  // THEN one landing, at 0.3 m/s, peak 650 N; no fall (0.3 < 0.5 m/s)
  EXPECT_EQ(d.oracle.Summary().landings, 1);
  EXPECT_NEAR(d.oracle.Summary().max_landing_speed_mps, 0.3, 1e-12);
  EXPECT_NEAR(d.oracle.Summary().max_landing_seat_force_N, 650.0, 1e-12);
  EXPECT_TRUE(d.Get("no_fall").pass);
}

TEST(OracleEvents, AKindRecurringEveryCycleDoesNotCrowdOutARareOne) {
  // GIVEN 250 landings (a soak's cycles: seated, landing events each time), then one
  // period with a shank on the chair
  Driver d;
  for (int k = 0; k < 250; ++k) {
    d.t.seat_force_N = 0.0;
    d.Step(1);
    d.t.seat_force_N = 500.0;
    d.Step(310);  // past the 0.3 s landing window: its event is out
  }
  d.t.other_contacts = {"shank_l"};
  d.Step(1);
  // THEN 200 of each recurring kind are kept (the first ones), all 250 counted, and the
  // rare contact is there with its time
  int seated = 0, landings = 0, contacts = 0;
  for (const OracleEvent& e : d.oracle.Events()) {
    seated += e.kind == "seated";
    landings += e.kind == "landing";
    if (e.kind == "other_contact") {
      ++contacts;
      EXPECT_NEAR(e.t_s, 250 * 0.311 + 0.001, 1e-9);
      EXPECT_EQ(e.detail, "shank_l");
    }
  }
  EXPECT_EQ(seated, 200);
  EXPECT_EQ(landings, 200);
  EXPECT_EQ(contacts, 1);
  EXPECT_EQ(d.oracle.Summary().landings, 250);
}

TEST(OracleDescent, AStopLoweringHimIsASitCommandedAndAFrozenOneIsNot) {
  // 60 periods at 0.20 m/s, between descent_without_sit_mps (0.15) and fast_descent_mps
  // (0.5), 20 ms debounce: one fall in phase 1 when the firmware only holds; none when its
  // stop shows it is lowering him (a sit it commands, as phases 3 and 4); 0.6 m/s is a fall
  // either way
  struct Outcome {
    int falls;
    std::string kinds;
  };
  const auto descend = [](bool lowering, double speed_mps, int periods) {
    Driver d;
    d.phase = 1;
    d.lowering = lowering;
    d.Descend(speed_mps, periods);
    return Outcome{d.oracle.Summary().falls, d.Kinds()};
  };
  const Outcome held = descend(false, 0.20, 60);
  EXPECT_EQ(held.falls, 1);
  EXPECT_EQ(held.kinds, "transfer_started fall_descent_without_sit");
  const Outcome lowered = descend(true, 0.20, 60);
  EXPECT_EQ(lowered.falls, 0);
  EXPECT_EQ(lowered.kinds, "transfer_started");
  const Outcome dropped = descend(true, 0.60, 30);
  EXPECT_EQ(dropped.falls, 1);
  EXPECT_EQ(dropped.kinds, "transfer_started fall_fast_descent");
}

// ---- reaction_performed: the stated reaction against the units and the body ----
// Hand-made truth, 1 ms periods; the check's 50 ms debounce means a mismatch of N periods
// counts N - 49 ms (the debounce holds from the 50th period on), as com_supported above.

/// Standing off the seat, every unit delivering `torque_Nm`, the pelvis still.
struct ReactionDriver {
  Scenario sc;
  Oracle oracle;
  PlantTruth t;
  int reaction = 2;  // HOLD
  explicit ReactionDriver(bool with_fault)
      : sc(MakeScenario(with_fault)), oracle(sc, {-0.35, -0.09, -0.70}, {2.09, 2.36, 0.44}) {
    t.pelvis_m.z() = 0.85;
    t.sole_load_N = {340.0, 340.0};
    t.tau_applied_Nm.fill(15.0);
    t.unit_enabled.fill(true);
  }
  static Scenario MakeScenario(bool with_fault) {
    Scenario s;
    s.start.posture = StartSpec::Posture::kStanding;
    if (with_fault) s.faults.push_back(FaultSpec{});
    return s;
  }
  void Step(int periods) {
    for (int k = 0; k < periods; ++k) {
      t.t_us += 1000;
      oracle.Observe(t, 2, reaction == 4, reaction);
    }
  }
  const Verdict* Get() const {
    static Verdict v;
    for (const Verdict& x : oracle.Verdicts()) {
      if (x.name == "reaction_performed") {
        v = x;
        return &v;
      }
    }
    return nullptr;
  }
};

TEST(OracleReaction, JudgedByDefaultInFaultRunsOnly) {
  ReactionDriver nominal(false);
  nominal.Step(10);
  EXPECT_EQ(nominal.Get(), nullptr);
  ReactionDriver faulty(true);
  faulty.Step(10);
  ASSERT_NE(faulty.Get(), nullptr);
  EXPECT_TRUE(faulty.Get()->pass);
}

TEST(OracleReaction, HoldWithEveryHipAndKneeUnitOffFails) {
  ReactionDriver d(true);
  d.Step(100);  // HOLD, units on, still: performed
  EXPECT_TRUE(d.Get()->pass);
  // the units' watchdog cuts the torque (the ankles keep 15 N m: not a hold of his legs)
  for (int u : {0, 1, 3, 4}) d.t.tau_applied_Nm[u] = 0.4;  // gear friction only
  d.Step(49);
  EXPECT_TRUE(d.Get()->pass);  // within the 50 ms debounce
  d.Step(151);
  EXPECT_FALSE(d.Get()->pass);
  EXPECT_NEAR(d.Get()->value, 0.151, 1e-9);  // 200 periods - 49
  bool event = false;
  for (const OracleEvent& e : d.oracle.Events()) {
    event |=
        e.kind == "reaction_not_performed" && e.detail == "HOLD stated, hip and knee units off";
  }
  EXPECT_TRUE(event);
}

TEST(OracleReaction, HoldWithOneKneeOffStillHoldsUnlessHeMoves) {
  ReactionDriver d(true);
  d.t.tau_applied_Nm[1] = 0.0;  // the faulty unit off, the rest holding
  d.Step(2000);
  EXPECT_TRUE(d.Get()->pass);
  // sinking at 0.12 m/s (> 0.1) long after the hold began: not held
  d.t.pelvis_velocity_mps.z() = -0.12;
  d.Step(100);
  EXPECT_FALSE(d.Get()->pass);
  EXPECT_NEAR(d.Get()->value, 0.051, 1e-9);
}

TEST(OracleReaction, HoldSettlesBeforeItsSpeedIsJudged) {
  ReactionDriver d(true);
  d.reaction = 0;
  d.t.pelvis_velocity_mps.z() = 0.2;  // rising
  d.Step(100);
  d.reaction = 2;  // HOLD stated; the body decelerates for 0.4 s (< hold_settle_s 0.5)
  d.Step(400);
  d.t.pelvis_velocity_mps.z() = 0.02;
  d.Step(500);
  EXPECT_TRUE(d.Get()->pass);
  EXPECT_DOUBLE_EQ(d.Get()->value, 0.0);
}

TEST(OracleReaction, LowerNeedsAKneeUnitAndTorqueOffNeedsTheUnitsOff) {
  ReactionDriver lower(true);
  lower.reaction = 4;
  lower.t.pelvis_velocity_mps.z() = -0.06;  // a lowering moves him: not a hold rule
  lower.t.tau_applied_Nm[1] = 0.0;
  lower.Step(500);
  EXPECT_TRUE(lower.Get()->pass);  // the right knee still lowers him
  lower.t.tau_applied_Nm[4] = 0.0;
  lower.t.pelvis_velocity_mps.z() = 0.0;  // at rest on the seat's edge: nothing lowered
  lower.Step(100);
  EXPECT_TRUE(lower.Get()->pass);
  lower.t.pelvis_velocity_mps.z() = -0.06;  // sinking with both knees off
  lower.Step(100);
  EXPECT_FALSE(lower.Get()->pass);
  EXPECT_NEAR(lower.Get()->value, 0.051, 1e-9);

  ReactionDriver off(true);
  off.reaction = 3;
  off.t.tau_applied_Nm.fill(0.0);
  off.t.tau_applied_Nm[2] = 2.2;  // an ankle: 2 N m + 0.3 N m friction at rest is the bound
  off.Step(500);
  EXPECT_TRUE(off.Get()->pass);
  off.t.tau_applied_Nm[2] = 2.4;  // a unit still driving under TORQUE_OFF
  off.Step(60);
  EXPECT_FALSE(off.Get()->pass);
  EXPECT_NEAR(off.Get()->value, 0.011, 1e-9);
}

// LOWER judged from what the units do: both knees braking under their own watchdog (the
// link lost: disabled, the shorted windings' damping torque on a sinking joint) deliver
// torque, but nobody lowers him; one knee taken back (enabled) lowers him again
TEST(OracleReaction, LowerWithTheKneesBrakingOnTheirOwnFails) {
  ReactionDriver d(true);
  d.reaction = 4;
  d.t.pelvis_velocity_mps.z() = -0.06;
  d.Step(500);
  EXPECT_TRUE(d.Get()->pass);
  d.t.unit_enabled[1] = false;  // left knee braking: 15 N m of damping, not commanded
  d.t.unit_enabled[4] = false;
  d.Step(100);
  EXPECT_FALSE(d.Get()->pass);
  EXPECT_NEAR(d.Get()->value, 0.051, 1e-9);
  bool event = false;
  for (const OracleEvent& e : d.oracle.Events()) {
    event |= e.kind == "reaction_not_performed" && e.detail == "LOWER stated, no knee unit enabled";
  }
  EXPECT_TRUE(event);
  d.t.unit_enabled[4] = true;  // the right knee back under the firmware
  d.Step(200);
  EXPECT_NEAR(d.Get()->value, 0.051, 1e-9);  // no further mismatch
}

// a failed rise returned to the seat (REACTION 5) is a lowering: judged by the LOWER rule
TEST(OracleReaction, AReturnToTheSeatIsJudgedAsALowering) {
  ReactionDriver back(true);
  back.reaction = 5;
  back.t.pelvis_velocity_mps.z() = -0.06;
  back.Step(500);
  EXPECT_TRUE(back.Get()->pass);  // the knees lower him
  back.t.tau_applied_Nm[1] = 0.0;
  back.t.tau_applied_Nm[4] = 0.0;
  back.Step(100);  // sinking with both knees off
  EXPECT_FALSE(back.Get()->pass);
  EXPECT_NEAR(back.Get()->value, 0.051, 1e-9);
}

TEST(OracleReaction, NotJudgedOnTheSeat) {
  ReactionDriver d(true);
  d.t.seat_force_N = 400.0;
  d.t.tau_applied_Nm.fill(0.0);  // HOLD stated, all off: harmless seated
  d.Step(500);
  EXPECT_TRUE(d.Get()->pass);
}

}  // namespace
}  // namespace halemu::emu
