// SPDX-License-Identifier: MIT
// The scenario loader: strict about keys, types and ranges; the shipped worlds load.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "halemu/emu/scenario.hpp"

namespace halemu::emu {
namespace {

/// The message of the ScenarioError the text raises ("" if none).
std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "worlds/test.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(PlantScenario, EmptyMapGivesTheDefaults) {
  const Scenario s = ParseScenario("name: x\n", "t.yaml");
  EXPECT_EQ(s.name, "x");
  EXPECT_EQ(s.control_period_us, 1000u);
  EXPECT_EQ(s.suit.power_units[0].torque_limit_Nm, 70.0);
  EXPECT_EQ(s.suit.power_units[4].torque_limit_Nm, 60.0);
  EXPECT_EQ(s.suit.power_units[5].torque_limit_Nm, 40.0);
  EXPECT_EQ(s.suit.power_units[1].command_timeout_us, 50000u);
  EXPECT_TRUE(s.faults.empty());
}

TEST(PlantScenario, UnknownTopLevelKeyIsRejectedWithNameAndLine) {
  const std::string e = ErrorOf("name: x\nduration_s: 5\nfrobnicate: 3\n");
  EXPECT_NE(e.find("worlds/test.yaml:3:1"), std::string::npos) << e;
  EXPECT_NE(e.find("frobnicate"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(PlantScenario, UnknownNestedKeyIsRejectedWithItsPath) {
  const std::string e = ErrorOf("wearer:\n  height_m: 1.6\n  passive:\n    dampin: {knee: 0.4}\n");
  EXPECT_NE(e.find(":4:5"), std::string::npos) << e;
  EXPECT_NE(e.find("wearer.passive.dampin"), std::string::npos) << e;
  // and says what is allowed there
  EXPECT_NE(e.find("damping_Nms_per_rad"), std::string::npos) << e;
}

TEST(PlantScenario, WrongTypeNamesKeyLineAndRange) {
  const std::string e = ErrorOf("wearer:\n  mass_kg: heavy\n");
  EXPECT_NE(e.find(":2:12"), std::string::npos) << e;
  EXPECT_NE(e.find("wearer.mass_kg"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
  EXPECT_NE(e.find("[30, 150] kg"), std::string::npos) << e;
  EXPECT_NE(ErrorOf("chair: {present: yes}\n").find("expected true or false"), std::string::npos);
  EXPECT_NE(ErrorOf("wearer: [1, 2]\n").find("expected a map"), std::string::npos);
}

TEST(PlantScenario, OutOfRangeNamesKeyLineAndRange) {
  const std::string e = ErrorOf("name: x\nwearer: {mass_kg: 500}\n");
  EXPECT_NE(e.find(":2:19"), std::string::npos) << e;
  EXPECT_NE(e.find("wearer.mass_kg: 500 out of range [30, 150] kg"), std::string::npos) << e;
  const std::string t = ErrorOf("suit:\n  power_units:\n    knee_r: {torque_limit_Nm: 0.5}\n");
  EXPECT_NE(t.find("suit.power_units.knee_r.torque_limit_Nm"), std::string::npos) << t;
  EXPECT_NE(t.find(":3:31"), std::string::npos) << t;
}

TEST(PlantScenario, DuplicateKeyIsAnError) {
  EXPECT_NE(ErrorOf("seed: 1\nseed: 2\n").find("duplicate key"), std::string::npos);
}

TEST(PlantScenario, AFaultEntryIsParsedStrictlyWithItsLine) {
  // an unknown key of a fault entry names the entry's line and the allowed keys
  const std::string e = ErrorOf("name: x\nfaults:\n  - {id: S1, unit: knee_l}\n");
  EXPECT_NE(e.find(":3:"), std::string::npos) << e;
  EXPECT_NE(e.find("faults[0]"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf("faults: []\n"), "");
}

TEST(PlantScenario, PhysicsStepMustDivideTheControlPeriod) {
  const std::string e = ErrorOf("control_period_s: 0.001\nphysics_step_s: 0.0003\n");
  EXPECT_NE(e.find("physics_step_s"), std::string::npos) << e;
  const Scenario s = ParseScenario("control_period_s: 0.002\nphysics_step_s: 0.0005\n", "t");
  EXPECT_EQ(s.control_period_us, 2000u);
  EXPECT_EQ(s.physics_step_us, 500u);
}

TEST(PlantScenario, ScriptStepsNeedOneTriggerAndTheirActionsParameters) {
  EXPECT_NE(ErrorOf("patient:\n  script:\n    - {action: hold}\n").find("exactly one"),
            std::string::npos);
  EXPECT_NE(ErrorOf("patient:\n  script:\n    - {at_s: 1, on_phase: 2, action: hold}\n")
                .find("exactly one"),
            std::string::npos);
  const std::string missing =
      ErrorOf("patient:\n  script:\n    - {at_s: 1, action: lean_forward}\n");
  EXPECT_NE(missing.find("patient.script[0].angle_deg"), std::string::npos) << missing;
  // a parameter another action takes is an unknown key here
  const std::string extra =
      ErrorOf("patient:\n  script:\n    - {at_s: 1, action: hold, force_N: 30}\n");
  EXPECT_NE(extra.find("patient.script[0].force_N"), std::string::npos) << extra;
  const std::string bad = ErrorOf("patient:\n  script:\n    - {at_s: 1, action: jump}\n");
  EXPECT_NE(bad.find("lean_forward"), std::string::npos) << bad;
}

TEST(PlantScenario, DegreesInTheFileRadiansInside) {
  const Scenario s = ParseScenario(
      "start: {posture: seated, knee_deg: 100, trunk_deg: 10}\n"
      "patient:\n  script:\n    - {on_phase: 2, action: lean_forward, angle_deg: 30, duration_s: "
      "2}\n"
      "suit:\n  power_units:\n    knee: {pot_offset_deg: 2}\n    knee_r: {torque_limit_Nm: 50}\n",
      "t.yaml");
  EXPECT_NEAR(s.start.knee_rad, 100 * M_PI / 180, 1e-12);
  EXPECT_NEAR(s.start.trunk_rad, 10 * M_PI / 180, 1e-12);
  ASSERT_EQ(s.patient.script.size(), 1u);
  EXPECT_EQ(s.patient.script[0].trigger, PatientTrigger::kOnPhase);
  EXPECT_EQ(s.patient.script[0].phase, 2);
  EXPECT_NEAR(s.patient.script[0].angle_rad, 30 * M_PI / 180, 1e-12);
  EXPECT_EQ(s.patient.script[0].line, 4);
  // per joint applies to both sides, per unit only to that one
  EXPECT_NEAR(s.suit.power_units[1].pot_offset_rad, 2 * M_PI / 180, 1e-12);
  EXPECT_NEAR(s.suit.power_units[4].pot_offset_rad, 2 * M_PI / 180, 1e-12);
  EXPECT_EQ(s.suit.power_units[1].torque_limit_Nm, 60.0);
  EXPECT_EQ(s.suit.power_units[4].torque_limit_Nm, 50.0);
}

TEST(PlantScenario, FirmwareOverridesPassThroughOpaque) {
  const Scenario s =
      ParseScenario("firmware:\n  overrides:\n    th1_hip_deg: 25\n    name: abc\n", "t.yaml");
  EXPECT_EQ(s.firmware.overrides.at("th1_hip_deg"), "25");
  EXPECT_EQ(s.firmware.override_lines.at("th1_hip_deg"), 3);
  EXPECT_NE(ErrorOf("firmware:\n  overrides: {a: [1, 2]}\n").find("firmware.overrides.a"),
            std::string::npos);
  EXPECT_NE(ErrorOf("firmware: {params_file: nowhere.yaml}\n").find("does not exist"),
            std::string::npos);
}

TEST(PlantScenario, SyntaxErrorNamesTheFileAndLine) {
  const std::string e = ErrorOf("name: x\nwearer: {mass_kg: 5\n");
  EXPECT_NE(e.find("worlds/test.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax"), std::string::npos) << e;
}

TEST(PlantScenario, MissingFileIsAnError) {
  EXPECT_THROW(LoadScenario("/nonexistent/x.yaml"), ScenarioError);
}

TEST(PlantScenario, AFolderIsNotAnEmptyScenario) {
  // a folder opens like a file and reads as nothing: it must not load as the defaults
  try {
    (void)LoadScenario(HALEMU_WORLDS_DIR);
    ADD_FAILURE() << "a folder loaded as a scenario";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              std::string(HALEMU_WORLDS_DIR) + ": cannot read the scenario file: it is a directory");
  }
}

class PlantShippedWorld : public testing::TestWithParam<const char*> {};

TEST_P(PlantShippedWorld, Loads) {
  const std::string path = std::string(HALEMU_WORLDS_DIR) + "/" + GetParam();
  const Scenario s = LoadScenario(path);
  EXPECT_FALSE(s.name.empty());
  EXPECT_GT(s.duration_s, 5.0);
  EXPECT_FALSE(s.patient.script.empty());
}

INSTANTIATE_TEST_SUITE_P(Worlds, PlantShippedWorld,
                         testing::Values("clinical-trial.yaml", "sit-to-stand.yaml",
                                         "stand-to-sit.yaml", "reach-forward.yaml", "soak.yaml"));

TEST(PlantScenario, CrossFieldChecksNameTheirKeys) {
  EXPECT_NE(ErrorOf("chair: {present: false}\nstart: {posture: seated}\n").find("start.posture"),
            std::string::npos);
  // a list of the wrong length or with a non-number
  const std::string len = ErrorOf("devices:\n  accelerometer: {bias_mps2: [0.1, 0.2]}\n");
  EXPECT_NE(len.find("devices.accelerometer.bias_mps2"), std::string::npos) << len;
  EXPECT_NE(len.find("list of 3 numbers"), std::string::npos) << len;
  const std::string bad = ErrorOf("devices:\n  accelerometer: {bias_mps2: [0, x, 0]}\n");
  EXPECT_NE(bad.find("devices.accelerometer.bias_mps2[1]"), std::string::npos) << bad;
  // ranges that depend on another key
  const std::string spasm =
      ErrorOf("wearer:\n  random_spasms: {torque_min_Nm: 30, torque_max_Nm: 20}\n");
  EXPECT_NE(spasm.find("wearer.random_spasms.torque_max_Nm: 20 out of range [30, 80]"),
            std::string::npos)
      << spasm;
  EXPECT_NE(ErrorOf("pass: {cop_pct_within: [80, 20]}\n").find("low < high"), std::string::npos);
  EXPECT_NE(ErrorOf("seed: -3\n").find("expected a whole number"), std::string::npos);
}

}  // namespace
}  // namespace halemu::emu
