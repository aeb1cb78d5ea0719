// SPDX-License-Identifier: MIT
// The 3-D wearer's hands (issue 18, "a grip that can push, pull and let go", and the front
// bar for an emergency grip) on ODE: a released hand carries nothing, and the M-L COP
// moves where the statics of the remaining forces put it (a hand calculation: moments about
// the forward axis); a hand reaches the front bar and closes on it, and then the bar carries
// what the feet no longer do (force balance). The test holds the sagittal joints itself
// (PD), the firmware is not involved.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "halemu/emu/plant.hpp"

namespace halemu::emu {
namespace {

constexpr double kG = 9.81;

Scenario Standing3d(const std::string& extra) {
  return ParseScenario(
      "name: test\nduration_s: 10\nseed: 7\n"
      "wearer: {body: 3d}\nchair: {present: false}\nhoist: {present: false}\n"
      "start: {posture: standing}\n" +
          extra,
      "plant_hands_test");
}

/// Holds every joint at `target` (hip, knee, ankle) with a PD law for `seconds`, calling
/// each_period after every period.
template <typename F>
void Hold(Plant& plant, double seconds, std::array<double, 3> target, F each_period) {
  const uint64_t end = plant.TimeUs() + static_cast<uint64_t>(std::llround(seconds * 1e6));
  while (plant.TimeUs() < end) {
    std::array<PowerUnitCommand, kNumJoints> cmd{};
    for (int i = 0; i < kNumJoints; ++i) {
      cmd[i].enable = true;
      cmd[i].torque_Nm =
          -600.0 * (plant.Truth().q_rad[i] - target[i % 3]) - 20.0 * plant.Truth().qd_radps[i];
    }
    plant.ApplyCommands(cmd);
    plant.Advance();
    each_period(plant.Truth());
  }
}

/// The statics of the quasi-static body, averaged over a span: the pads' absolute M-L COP
/// (sum y N / sum N), and the one the other forces predict from the moments about the
/// world x axis: N y_cop = W y_com - sum_hands (y_at F_z - z F_y) (gravity at the CoM; each
/// hand's vertical force at its shoulder, a parallel bar's lateral force at the hand, the
/// front bar's at the shoulder).
struct Statics {
  double cop_y_m = 0.0, predicted_y_m = 0.0, feet_N = 0.0, hands_z_N = 0.0;
  int n = 0;
  void Add(const PlantTruth& t, double weight_N) {
    double feet = 0.0, moment = 0.0;
    for (int p = 0; p < kNumPads; ++p) {
      feet += t.pad_normal_N[p];
      moment += t.pad_normal_N[p] * t.pad_y_m[p];
    }
    double hands = 0.0, hands_z = 0.0;
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d& f = t.hand_force_N[side];
      // (the front bar's whole force acts at the shoulder, through the locked arm)
      const double z_lateral = t.hand_grip[side].bar == GripBar::kFront
                                   ? t.hand_force_at_m[side].z()
                                   : t.hand_m[side].z();
      hands += t.hand_force_at_m[side].y() * f.z() - z_lateral * f.y();
      hands_z += f.z();
    }
    cop_y_m += moment / feet;
    predicted_y_m += (weight_N * t.com_m.y() - hands) / feet;
    feet_N += feet;
    hands_z_N += hands_z;
    ++n;
  }
  void Finish() {
    cop_y_m /= n;
    predicted_y_m /= n;
    feet_N /= n;
    hands_z_N /= n;
  }
};

TEST(PlantHands, AReleasedHandCarriesNothingAndTheCopMovesAsTheStaticsPredict) {
  // GIVEN standing, held upright, pushing down on both parallel bars with 20 % of his
  // weight (the scripted patient: half in each hand), the left hand letting go at 3 s
  Plant plant(Standing3d("patient:\n  script:\n"
                         "    - {at_s: 0.0, action: unload, fraction: 0.2, duration_s: 0.5}\n"
                         "bars:\n  grips:\n    - {at_s: 3.0, hand: left, grip: release}\n"),
              "ode");
  plant.Reset(7);
  const double weight = plant.TotalMassKg() * kG;
  Statics both, one;
  Hold(plant, 2.5, {}, [](const PlantTruth&) {});
  Hold(plant, 0.5, {}, [&](const PlantTruth& t) { both.Add(t, weight); });
  double released_max_N = 0.0;
  Hold(plant, 2.0, {}, [&](const PlantTruth& t) {
    EXPECT_EQ(t.hand_grip[0].state, GripState::kReleased);
    released_max_N = std::max(released_max_N, t.hand_force_N[0].norm());
  });
  Hold(plant, 1.0, {}, [&](const PlantTruth& t) { one.Add(t, weight); });
  both.Finish();
  one.Finish();
  std::printf("figure both hands: COP y %+.2f mm (statics %+.2f), feet %.1f N, hands %.1f N\n",
              both.cop_y_m * 1e3, both.predicted_y_m * 1e3, both.feet_N, both.hands_z_N);
  std::printf("figure right hand only: COP y %+.2f mm (statics %+.2f), feet %.1f N, hands %.1f N\n",
              one.cop_y_m * 1e3, one.predicted_y_m * 1e3, one.feet_N, one.hands_z_N);
  // THEN the released hand carries exactly nothing
  EXPECT_EQ(released_max_N, 0.0);
  // AND both hands carry 20 % of his weight, the right alone half of it; the feet the rest
  EXPECT_NEAR(both.hands_z_N, 0.2 * weight, 0.01 * weight);
  EXPECT_NEAR(one.hands_z_N, 0.1 * weight, 0.01 * weight);
  EXPECT_NEAR(both.feet_N + both.hands_z_N, weight, 0.01 * weight);
  EXPECT_NEAR(one.feet_N + one.hands_z_N, weight, 0.01 * weight);
  // AND the pads' M-L COP is where the moments of the other forces put it (1 mm)
  EXPECT_NEAR(both.cop_y_m, both.predicted_y_m, 1e-3);
  EXPECT_NEAR(one.cop_y_m, one.predicted_y_m, 1e-3);
  // AND it moved to his left, away from the hand that still pushes: by about F_r y_r / N
  // (83 N at the right shoulder, ~0.14 m right of the midline, over 742 N: ~16 mm)
  EXPECT_LT(std::abs(both.cop_y_m), 3e-3);
  EXPECT_GT(one.cop_y_m - both.cop_y_m, 0.012);
}

TEST(PlantHands, AHandReachesTheFrontBarClosesOnItAndTheBarCarriesHim) {
  // GIVEN standing between the bars with the front bar at 90 cm, 30 cm ahead of his
  // ankles; the left hand lets go at 0.5 s and reaches for the front bar at 1 s
  Plant plant(Standing3d("bars:\n  front: {present: true, height_m: 0.90, x_m: 0.30}\n"
                         "  grips:\n    - {at_s: 0.5, hand: left, grip: release}\n"
                         "    - {at_s: 1.0, hand: left, grip: front}\n"),
              "ode");
  plant.Reset(7);
  const double weight = plant.TotalMassKg() * kG;
  double closed_at_s = -1.0;
  Hold(plant, 3.0, {}, [&](const PlantTruth& t) {
    if (closed_at_s < 0.0 && t.hand_grip[0].state == GripState::kHeld &&
        t.hand_grip[0].bar == GripBar::kFront) {
      closed_at_s = static_cast<double>(t.t_us) * 1e-6;
    }
  });
  // THEN it closed on the bar within a second of reaching, the hand on the bar's line
  std::printf("figure closed on the front bar at %.3f s\n", closed_at_s);
  ASSERT_GT(closed_at_s, 1.0);
  EXPECT_LT(closed_at_s, 2.0);
  const PlantTruth& t = plant.Truth();
  const double ankle_x = 0.5 * (t.pad_x_m[2] + t.pad_x_m[5]) + 0.05;  // heel pads 5 cm behind
  EXPECT_NEAR(t.hand_m[0].z(), 0.90, 0.03);
  EXPECT_NEAR(t.hand_m[0].x(), ankle_x + 0.30, 0.03);
  // WHEN the suit leans him forward (ankles 0.05 rad) against the bar he holds
  Statics lean;
  Hold(plant, 1.5, {0.0, 0.0, 0.05}, [](const PlantTruth&) {});
  Hold(plant, 0.5, {0.0, 0.0, 0.05}, [&](const PlantTruth& s) { lean.Add(s, weight); });
  lean.Finish();
  const Eigen::Vector3d bar = plant.Truth().hand_force_N[0];
  std::printf("figure leaning on the front bar: bar (%.1f, %.1f, %.1f) N, feet %.1f N\n", bar.x(),
              bar.y(), bar.z(), lean.feet_N);
  // THEN the bar pushes him back, and what it carries upward the feet no longer do
  EXPECT_LT(bar.x(), -10.0);
  EXPECT_NEAR(lean.feet_N + lean.hands_z_N, weight, 0.01 * weight);
  EXPECT_NEAR(lean.cop_y_m, lean.predicted_y_m, 1.5e-3);
}

TEST(PlantHands, AGripStepNamesTheFileLineFieldAndAllowedValues) {
  try {
    (void)Standing3d("bars:\n  grips:\n    - {at_s: 1, hand: middle, grip: release}\n");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("plant_hands_test:10"), std::string::npos) << what;
    EXPECT_NE(what.find("bars.grips[0].hand"), std::string::npos) << what;
    EXPECT_NE(what.find("left, right, both"), std::string::npos) << what;
  }
  // the front bar must be there to be reached; the planar body has no hands
  EXPECT_THROW((void)Standing3d("bars:\n  grips:\n    - {at_s: 1, hand: left, grip: front}\n"),
               ScenarioError);
  EXPECT_THROW((void)ParseScenario("name: t\nbars:\n  grips:\n    - {at_s: 1, hand: left, grip: "
                                   "release}\n",
                                   "planar.yaml"),
               ScenarioError);
}

}  // namespace
}  // namespace halemu::emu
