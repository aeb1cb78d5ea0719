// SPDX-License-Identifier: MIT
// Fault specifications (docs/faults.md): strict parsing from a scenario's faults list and
// from --fault, unit conversion, and rejection of everything the emulator cannot apply.
#include <gtest/gtest.h>

#include <cmath>

#include "halemu/emu/scenario.hpp"

namespace halemu::emu {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "w.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string ArgError(const std::string& text) {
  try {
    ParseFaultArgument(text, "--fault 1");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(FaultSpec, AnEntryIsParsedWithItsTriggerAndSiParameters) {
  const Scenario s = ParseScenario(
      "faults:\n"
      "  - {id: S2, target: knee_l, on_phase: 1, after_s: 0.4, offset_deg: 15, duration_s: 2}\n",
      "w.yaml");
  ASSERT_EQ(s.faults.size(), 1U);
  const FaultSpec& f = s.faults[0];
  EXPECT_EQ(f.id, "S2");
  EXPECT_EQ(f.target_kind, FaultTargetKind::kUnit);
  EXPECT_EQ(f.target_index, 1);  // knee_l = side 0 * 3 + joint 1
  EXPECT_EQ(f.trigger.kind, FaultTriggerKind::kOnPhase);
  EXPECT_EQ(f.trigger.phase, 1);
  EXPECT_DOUBLE_EQ(f.trigger.after_s, 0.4);
  EXPECT_DOUBLE_EQ(f.duration_s, 2.0);
  EXPECT_NEAR(f.Param("offset_deg"), 15.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(f.line, 2);
  EXPECT_EQ(f.Label(), "S2@knee_l");
}

TEST(FaultSpec, DefaultsFillEveryParameterOfTheMode) {
  const FaultSpec f = ParseFaultArgument("id=S4,mode=spike,target=hip_r", "--fault 1");
  EXPECT_DOUBLE_EQ(f.Param("probability"), 0.01);
  EXPECT_NEAR(f.Param("spike_deg"), 30.0 * M_PI / 180.0, 1e-12);
  EXPECT_TRUE(std::isnan(f.Param("noise_counts")));  // another mode's parameter
  EXPECT_EQ(f.trigger.kind, FaultTriggerKind::kAtTime);
  EXPECT_DOUBLE_EQ(f.trigger.at_s, 0.0);
  EXPECT_TRUE(std::isinf(f.duration_s));
}

TEST(FaultSpec, TheCommandLineFormEqualsTheFileForm) {
  const Scenario s = ParseScenario(
      "faults:\n  - {id: B5, target: shoe_r, at_s: 2, bits: 3, probability: 0.5}\n", "w.yaml");
  const FaultSpec a = ParseFaultArgument("id=B5,target=shoe_r,at_s=2,bits=3,probability=0.5", "x");
  EXPECT_EQ(a.params, s.faults[0].params);
  EXPECT_EQ(a.text, s.faults[0].text);
  // and the canonical text parses back to the same fault (replay)
  const FaultSpec b = ParseFaultArgument(a.text, "y");
  EXPECT_EQ(b.params, a.params);
  EXPECT_EQ(b.text, a.text);
  EXPECT_DOUBLE_EQ(b.trigger.at_s, 2.0);
}

TEST(FaultSpec, UnknownAndUnsupportedRowsAreErrorsBeforeTheRun) {
  const std::string unknown = ErrorOf("faults:\n  - {id: Z9, target: knee_l}\n");
  EXPECT_NE(unknown.find("w.yaml:2:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown fault 'Z9'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("S1"), std::string::npos) << unknown;  // lists the known rows
  const std::string f1 = ErrorOf("faults:\n  - {id: F1}\n");
  EXPECT_NE(f1.find("cannot be injected"), std::string::npos) << f1;
  EXPECT_NE(ArgError("id=W4,target=wearer").find("cannot be injected"), std::string::npos);
}

TEST(FaultSpec, ATargetTheRowCannotActOnIsAnError) {
  const std::string e = ArgError("id=S6,target=knee_l");
  EXPECT_NE(e.find("cannot act on 'knee_l'"), std::string::npos) << e;
  EXPECT_NE(e.find("shoe_l, shoe_r"), std::string::npos) << e;
  EXPECT_NE(ArgError("id=S2").find("target: missing"), std::string::npos);
  EXPECT_NE(ArgError("id=B10,target=hip_l").find("cmd_l, cmd_r"), std::string::npos);
}

TEST(FaultSpec, ParametersAreCheckedAgainstTheirRangeAndMode) {
  const std::string range = ErrorOf("faults:\n  - {id: S2, target: knee_l, offset_deg: 90}\n");
  EXPECT_NE(range.find("faults[0].offset_deg: 90 out of range [-60, 60] deg"), std::string::npos)
      << range;
  // another mode's parameter is an unknown key
  const std::string other = ArgError("id=S4,mode=noise,target=knee_l,probability=0.1");
  EXPECT_NE(other.find("probability: unknown key"), std::string::npos) << other;
  EXPECT_NE(ArgError("id=S5,mode=broken,target=knee_l").find("open, short, dropout, slow"),
            std::string::npos);
  EXPECT_NE(ArgError("id=S6,mode=zero,target=shoe_l,pad=arch").find("toe, ball, heel"),
            std::string::npos);
}

TEST(FaultSpec, OneTriggerAndItsKeysOnly) {
  EXPECT_NE(ArgError("id=S1,target=knee_l,at_s=1,on_phase=1").find("one trigger"),
            std::string::npos);
  EXPECT_NE(ArgError("id=S1,target=knee_l,at_s=1,after_s=1").find("after_s"), std::string::npos);
  EXPECT_NE(ArgError("id=S1,target=knee_l,below_deg=30").find("joint: missing"), std::string::npos);
  const FaultSpec f = ParseFaultArgument("id=A3,target=knee_r,joint=knee_r,below_deg=30", "x");
  EXPECT_EQ(f.trigger.kind, FaultTriggerKind::kJointBelow);
  EXPECT_EQ(f.trigger.joint, 4);
  EXPECT_NEAR(f.trigger.angle_rad, 30.0 * M_PI / 180.0, 1e-12);
  EXPECT_NE(ArgError("id=S1,target=knee_l,joint=shoe_l,above_deg=3").find("not a joint"),
            std::string::npos);
  EXPECT_NE(ArgError("not-a-pair").find("key=value"), std::string::npos);
}

TEST(FaultSpec, FaultsTheWorldCannotTakeAreRejectedWithTheScenario) {
  // the chair cannot be moved in a run that starts seated on it
  const std::string chair = ErrorOf("faults:\n  - {id: W5, mode: missing}\n");
  EXPECT_NE(chair.find("standing start"), std::string::npos) << chair;
  EXPECT_EQ(ErrorOf("start: {posture: standing}\nfaults:\n  - {id: W5, mode: moved, dx_m: -0.1}\n"),
            "");
  // a configuration fault exists from power-on
  EXPECT_NE(ErrorOf("faults:\n  - {id: A4, target: knee_l, at_s: 2}\n").find("at_s: 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf("faults:\n  - {id: B6, target: hip_l, as: hip_l}\n").find("another node"),
            std::string::npos);
}

TEST(FaultSpec, EveryCatalogueRowParsesWithItsDefaults) {
  // each row and mode with its first allowed target: no row is declared but unusable
  for (const FaultRowDef& row : FaultCatalogue()) {
    const std::string targets = FaultTargetNames(row.targets);
    const std::string target = targets.substr(0, targets.find(','));
    for (const FaultModeDef& mode : row.modes) {
      std::string text = std::string("id=") + row.id + ",target=" + target;
      if (*mode.mode) text += std::string(",mode=") + mode.mode;
      if (std::string(row.id) == "W5") continue;  // needs a standing scenario (above)
      EXPECT_EQ(ArgError(text), "") << text;
    }
  }
}

}  // namespace
}  // namespace halemu::emu
