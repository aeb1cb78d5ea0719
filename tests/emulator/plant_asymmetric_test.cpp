// SPDX-License-Identifier: MIT
// An asymmetric 3-D wearer (issue 18: "the same for an asymmetric wearer"): one leg
// heavier (wearer.leg_mass_scale). Standing upright, held by a PD on the sagittal joints
// (no firmware), his M-L COP sits where the weight distribution puts it: the extra leg mass
// at its hip's lateral offset over the whole weight (a hand calculation from the
// generator's masses), and the heavier side's foot carries more. Bad factors are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "halemu/emu/body.hpp"
#include "halemu/emu/plant.hpp"

namespace halemu::emu {
namespace {

constexpr double kG = 9.81;

Scenario Standing3d(const std::string& wearer_extra) {
  return ParseScenario("name: test\nduration_s: 10\nseed: 7\n"
                       "wearer: {body: 3d" + wearer_extra + "}\n"
                       "chair: {present: false}\nhoist: {present: false}\n"
                       "start: {posture: standing}\n",
                       "asym.yaml");
}

struct Standing {
  double cop_y_m = 0.0, com_y_m = 0.0, left_N = 0.0, right_N = 0.0, mass_kg = 0.0;
};

/// Stands him 3 s upright (PD on every sagittal joint), means over the last second.
Standing StandStill(const Scenario& scenario) {
  Plant plant(scenario, "ode");
  plant.Reset(7);
  Standing s;
  s.mass_kg = plant.TotalMassKg();
  int n = 0;
  while (plant.TimeS() < 3.0) {
    std::array<PowerUnitCommand, kNumJoints> cmd{};
    for (int i = 0; i < kNumJoints; ++i) {
      cmd[i].enable = true;
      cmd[i].torque_Nm = -600.0 * plant.Truth().q_rad[i] - 20.0 * plant.Truth().qd_radps[i];
    }
    plant.ApplyCommands(cmd);
    plant.Advance();
    if (plant.TimeS() < 2.0) continue;
    const PlantTruth& t = plant.Truth();
    double feet = 0.0, moment = 0.0;
    for (int p = 0; p < kNumPads; ++p) {
      feet += t.pad_normal_N[p];
      moment += t.pad_normal_N[p] * t.pad_y_m[p];
    }
    s.cop_y_m += moment / feet;
    s.com_y_m += t.com_m.y();
    s.left_N += t.sole_load_N[0];
    s.right_N += t.sole_load_N[1];
    ++n;
  }
  s.cop_y_m /= n;
  s.com_y_m /= n;
  s.left_N /= n;
  s.right_N /= n;
  return s;
}

TEST(Asymmetric3d, AHeavierLeftLegPutsTheStaticCopWhereItsWeightDoes) {
  // GIVEN the trial patient with his left leg's segments 30 % heavier
  const Standing sym = StandStill(Standing3d(""));
  const Standing asym = StandStill(Standing3d(", leg_mass_scale: {left: 1.3}"));
  // the hand calculation: the extra mass (the generator's, the suit's parts unchanged) hangs
  // under the left hip, hip_half_width to his left, the legs straight down
  const double extra_kg = asym.mass_kg - sym.mass_kg;
  const double hip_y = WearerBodyParams(1.60, 68.0).hip_half_width_m;
  const double predicted = extra_kg * hip_y / asym.mass_kg;
  std::printf("figure extra %.3f kg at %.4f m: predicted M-L COP %+.2f mm; measured %+.2f mm "
              "(symmetric %+.2f), CoM %+.2f mm; feet L %.1f / R %.1f N\n",
              extra_kg, hip_y, predicted * 1e3, asym.cop_y_m * 1e3, sym.cop_y_m * 1e3,
              asym.com_y_m * 1e3, asym.left_N, asym.right_N);
  // (de Leva's leg is 19.9 % of 68 kg: 0.3 x 13.5 kg)
  EXPECT_NEAR(extra_kg, 0.3 * 68.0 * (0.1416 + 0.0433 + 0.0137), 0.05);
  // THEN the symmetric wearer stands on the midline, the asymmetric one where his weight is
  EXPECT_NEAR(sym.cop_y_m, 0.0, 2e-4);
  EXPECT_NEAR(asym.cop_y_m - sym.cop_y_m, predicted, 0.5e-3);
  // AND the left foot carries the more: the feet's split puts the COP there too (each foot's
  // load at its own pads' mean y, ~ +-hip_y): (L - R) / (L + R) ~ y_cop / hip_y
  const double split = (asym.left_N - asym.right_N) / (asym.left_N + asym.right_N);
  EXPECT_GT(split, 0.0);
  EXPECT_NEAR(split, asym.cop_y_m / hip_y, 0.02);
}

TEST(Asymmetric3d, ABadFactorNamesFileLineFieldAndRange) {
  try {
    (void)Standing3d(", leg_mass_scale: {left: 3.0}");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("asym.yaml:4"), std::string::npos) << what;
    EXPECT_NE(what.find("wearer.leg_mass_scale.left"), std::string::npos) << what;
    EXPECT_NE(what.find("[0.5, 2]"), std::string::npos) << what;
  }
  // the planar body has one leg per side in one plane: refused
  EXPECT_THROW((void)ParseScenario("name: t\nwearer: {leg_mass_scale: {left: 1.2}}\n", "p.yaml"),
               ScenarioError);
}

}  // namespace
}  // namespace halemu::emu
