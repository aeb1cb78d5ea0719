// SPDX-License-Identifier: MIT
// The seeded perturbations of `halemu run --perturb K`: repetition 0 changes nothing, a
// repetition is the same every time, stays within its bounds and the format's ranges, and
// leaves the script's structure alone (triggers on phase / trunk, after_s: 0).
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "halemu/emu/perturbation.hpp"
#include "halemu/emu/scenario.hpp"

namespace halemu::emu {
namespace {

constexpr char kScript[] =
    "name: p\n"
    "start: {posture: seated, knee_deg: 90, trunk_deg: 0}\n"
    "patient:\n"
    "  reaction_time_s: 0.2\n"
    "  script:\n"
    "    - {at_s: 2.0, action: lean_forward, angle_deg: 38, duration_s: 1.5}\n"
    "    - {on_phase: 1, action: follow}\n"
    "    - {after_s: 0.0, action: unload, fraction: 0.1, duration_s: 0.5}\n"
    "    - {after_s: 1.5, action: unload, fraction: 0.2, duration_s: 0.5}\n"
    "    - {trunk_below_deg: 25, action: pull_forward, force_N: 0, duration_s: 0.8}\n";

TEST(Perturbation, RepetitionZeroIsTheScenarioUnchanged) {
  const Scenario original = ParseScenario(kScript, "p.yaml");
  Scenario s = original;
  const Perturbation p = PerturbScenario(&s, 7, 0);
  EXPECT_EQ(p.knee_delta_rad, 0.0);
  EXPECT_EQ(s.start.knee_rad, original.start.knee_rad);
  EXPECT_EQ(s.patient.reaction_time_s, original.patient.reaction_time_s);
  for (std::size_t i = 0; i < s.patient.script.size(); ++i) {
    EXPECT_EQ(s.patient.script[i].time_s, original.patient.script[i].time_s);
  }
}

TEST(Perturbation, SameSeedAndIndexSameChangeWithinBoundsAndStructureKept) {
  const Scenario original = ParseScenario(kScript, "p.yaml");
  const PerturbationParams bounds;
  std::set<double> knees;
  for (uint64_t k = 1; k <= 20; ++k) {
    Scenario s1 = original, s2 = original;
    const Perturbation p1 = PerturbScenario(&s1, 7, k);
    const Perturbation p2 = PerturbScenario(&s2, 7, k);
    // deterministic
    EXPECT_EQ(p1.knee_delta_rad, p2.knee_delta_rad);
    EXPECT_EQ(s1.patient.script[0].time_s, s2.patient.script[0].time_s);
    knees.insert(p1.knee_delta_rad);
    // applied as reported, within the bounds
    EXPECT_DOUBLE_EQ(s1.start.knee_rad, original.start.knee_rad + p1.knee_delta_rad);
    EXPECT_DOUBLE_EQ(s1.start.trunk_rad, original.start.trunk_rad + p1.trunk_delta_rad);
    EXPECT_LE(std::fabs(p1.knee_delta_rad), bounds.knee_max_rad);
    EXPECT_LE(std::fabs(p1.trunk_delta_rad), bounds.trunk_max_rad);
    EXPECT_LE(std::fabs(p1.reaction_delta_s), bounds.reaction_max_s);
    EXPECT_DOUBLE_EQ(s1.patient.reaction_time_s, 0.2 + p1.reaction_delta_s);
    ASSERT_EQ(p1.step_delta_s.size(), 5u);
    EXPECT_LE(std::fabs(p1.step_delta_s[0]), bounds.step_time_max_s);
    EXPECT_NE(p1.step_delta_s[0], 0.0);
    EXPECT_DOUBLE_EQ(s1.patient.script[0].time_s, 2.0 + p1.step_delta_s[0]);
    EXPECT_NE(p1.step_delta_s[3], 0.0);  // after_s: 1.5 is planned timing
    // triggers and "with the previous one" untouched
    EXPECT_EQ(p1.step_delta_s[1], 0.0);
    EXPECT_EQ(p1.step_delta_s[2], 0.0);
    EXPECT_EQ(s1.patient.script[2].time_s, 0.0);
    EXPECT_EQ(p1.step_delta_s[4], 0.0);
  }
  // repetitions differ from each other, and from another seed's
  EXPECT_EQ(knees.size(), 20u);
  Scenario a = original, b = original;
  EXPECT_NE(PerturbScenario(&a, 7, 1).knee_delta_rad, PerturbScenario(&b, 8, 1).knee_delta_rad);
}

TEST(Perturbation, StaysInsideTheFormatsRanges) {
  // a knee at the top of its range, a start time of 0: clamped, not pushed outside
  Scenario s = ParseScenario(
      "start: {posture: seated, knee_deg: 110}\n"
      "patient: {reaction_time_s: 0.0, script: [{at_s: 0.0, action: hold}]}\n",
      "edge.yaml");
  for (uint64_t k = 1; k <= 20; ++k) {
    Scenario c = s;
    PerturbScenario(&c, 3, k);
    EXPECT_LE(c.start.knee_rad, 110.0 * M_PI / 180.0 + 1e-12);
    EXPECT_GE(c.patient.reaction_time_s, 0.0);
    EXPECT_GE(c.patient.script[0].time_s, 0.0);
  }
}

}  // namespace
}  // namespace halemu::emu
