// SPDX-License-Identifier: MIT
// The Plant with the 3-D wearer (wearer.body: 3d, issue 18) on ODE (and standing on Bullet):
// the switch (its error), the medio-lateral truth against statics, and a one-sided
// knee unit that stops holding: the physical expectation the planar body cannot show
// (weight onto the other foot, the M-L COP toward it, the pelvis rolling down on the
// failed side). The test holds the sagittal joints itself (a PD law per joint), the
// firmware is not involved.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "halemu/emu/plant.hpp"
#include "halemu/emu/recorder.hpp"
#include "halemu/emu/trace_units.hpp"

namespace halemu::emu {
namespace {

constexpr double kG = 9.81;

Scenario Standing3d(const std::string& extra = "") {
  return ParseScenario(
      "name: test\nduration_s: 5\nseed: 7\n"
      "wearer: {body: 3d}\nchair: {present: false}\nhoist: {present: false}\n"
      "start: {posture: standing}\n" +
          extra,
      "plant_3d_test");
}

/// Holds every joint at `target` (hip, knee, ankle, both sides) with a PD law for `seconds`
/// (the unit `off` disabled).
void Hold(Plant& plant, double seconds, int off = -1, std::array<double, 3> target = {}) {
  const uint64_t end = plant.TimeUs() + static_cast<uint64_t>(std::llround(seconds * 1e6));
  while (plant.TimeUs() < end) {
    std::array<PowerUnitCommand, kNumJoints> cmd{};
    for (int i = 0; i < kNumJoints; ++i) {
      cmd[i].enable = i != off;
      cmd[i].torque_Nm =
          -600.0 * (plant.Truth().q_rad[i] - target[i % 3]) - 20.0 * plant.Truth().qd_radps[i];
    }
    plant.ApplyCommands(cmd);
    plant.Advance();
  }
}

TEST(Plant3d, TheSwitchRejectsAnUnknownBodyNamingTheAllowedOnes) {
  try {
    (void)ParseScenario("name: t\nwearer:\n  body: 2d\n", "bad.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:3"), std::string::npos) << what;
    EXPECT_NE(what.find("wearer.body"), std::string::npos) << what;
    EXPECT_NE(what.find("planar, 3d"), std::string::npos) << what;
  }
}

TEST(Plant3d, OnBulletTooHeldUprightTheSymmetricWearerStandsOnTheMidline) {
  // GIVEN the 3-D wearer on Bullet's floating root (once refused), every joint held at 0
  Plant plant(Standing3d(), "bullet");
  Hold(plant, 1.0);
  const PlantTruth& t = plant.Truth();
  // THEN statics, as on ODE: the feet carry his weight, half each, the M-L COP and the CoM
  // on the midline, no roll or yaw
  const double weight = plant.TotalMassKg() * kG;
  EXPECT_TRUE(t.body_3d);
  EXPECT_NEAR(t.sole_load_N[0] + t.sole_load_N[1], weight, 0.02 * weight);
  EXPECT_NEAR(t.sole_load_N[0], t.sole_load_N[1], 0.02 * weight);
  EXPECT_NEAR(t.y_cop_m, 0.0, 0.003);
  EXPECT_NEAR(t.com_m.y(), 0.0, 0.003);
  EXPECT_NEAR(t.pelvis_roll_rad, 0.0, 0.01);
  EXPECT_NEAR(t.pelvis_yaw_rad, 0.0, 0.01);
}

TEST(Plant3d, HeldUprightTheSymmetricWearersMediolateralCopStaysOnTheMidline) {
  // GIVEN the symmetric 3-D wearer standing, every sagittal joint held at 0
  Plant plant(Standing3d(), "ode");
  Hold(plant, 1.0);
  const PlantTruth& t = plant.Truth();
  // THEN the feet carry his weight, half each; the M-L COP and CoM on the midline; no roll
  const double weight = plant.TotalMassKg() * kG;
  EXPECT_NEAR(t.sole_load_N[0] + t.sole_load_N[1], weight, 0.02 * weight);
  EXPECT_NEAR(t.sole_load_N[0], t.sole_load_N[1], 0.02 * weight);
  EXPECT_NEAR(t.y_cop_m, 0.0, 0.003);
  EXPECT_NEAR(t.com_m.y(), 0.0, 0.003);
  EXPECT_NEAR(t.pelvis_roll_rad, 0.0, 0.01);
  EXPECT_NEAR(t.pelvis_yaw_rad, 0.0, 0.01);
  // AND the measured M-L COP (the shoes' FRF readings) agrees with the true one within the
  // sensors' error (2 % gain, offsets): a millimetre or two
  EXPECT_NEAR(t.y_cop_meas_m, t.y_cop_m, 0.003);
  EXPECT_TRUE(t.body_3d);
}

TEST(Plant3d, ALeftKneeUnitThatStopsHoldingPutsHisWeightOntoTheRightFoot) {
  // GIVEN him held standing with knees bent 23 deg (hip 11, ankle 11 deg: trunk upright,
  // feet flat; bent into it over 1 s, then 0.5 s still), then the left knee unit disabled
  // for 0.4 s, the other five joints held
  Plant plant(Standing3d(), "ode");
  const std::array<double, 3> crouch{0.2, 0.4, 0.2};
  for (int k = 1; k <= 100; ++k) {
    const double f = k / 100.0;
    Hold(plant, 0.01, -1, {f * crouch[0], f * crouch[1], f * crouch[2]});
  }
  Hold(plant, 0.5, -1, crouch);
  const PlantTruth before = plant.Truth();
  ASSERT_NEAR(before.y_cop_m, 0.0, 0.002);
  double min_y_cop = before.y_cop_m;
  for (int k = 0; k < 40; ++k) {
    Hold(plant, 0.01, /*off=*/1, crouch);
    min_y_cop = std::min(min_y_cop, plant.Truth().y_cop_m);
  }
  const PlantTruth& t = plant.Truth();
  // THEN the left knee gives (flexes past where it was held), the right foot carries more
  // than the left, the M-L COP moves toward the right foot (negative y), the pelvis rolls
  // down on the left (negative roll); the planar body has none of these (no y, no roll).
  // Measured on ODE: knee +0.06 rad, loads 374 / 449 N, COP -13 mm at its extreme and
  // -6 mm after 0.4 s, roll -1.1 deg.
  EXPECT_GT(t.q_rad[1], crouch[1] + 0.03);
  EXPECT_GT(t.sole_load_N[1], 1.1 * t.sole_load_N[0]);
  EXPECT_LT(min_y_cop, before.y_cop_m - 0.008);
  EXPECT_LT(t.y_cop_m, before.y_cop_m - 0.003);
  EXPECT_LT(t.pelvis_roll_rad, -0.01);
  // AND the right knee, still held, stays near its target
  EXPECT_NEAR(t.q_rad[4], crouch[1], 0.05);
}

TEST(Plant3d, TheTraceHasTheMediolateralColumnsWithTheirUnits) {
  const std::string header = TraceCsvHeader();
  for (const char* c :
       {",y_cop_true,", ",y_cop_meas,", ",com_y,", ",pelvis_roll,", ",pelvis_yaw,", ",hand_l_fx,",
        ",hand_r_fz,", ",theta_hip_abd_l_true,", ",theta_subtalar_r_true,"}) {
    EXPECT_NE(header.find(c), std::string::npos) << c;
  }
  // one unit entry per column, in the header's order
  std::string names;
  for (const TraceColumnUnit& u : TraceColumnUnits())
    names += (names.empty() ? "" : ",") + u.column;
  EXPECT_EQ(names, header);
}

}  // namespace
}  // namespace halemu::emu
