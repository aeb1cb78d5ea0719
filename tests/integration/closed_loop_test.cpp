// SPDX-License-Identifier: MIT
// The firmware core against the Bullet plant, in-process: the scenarios of worlds/ judged by
// the emulator's oracle (ground truth only), never by what the firmware believes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "inprocess_link.hpp"

namespace halemu::test {
namespace {

std::string World(const char* name) { return std::string(HALEMU_WORLDS_DIR) + "/" + name; }

InProcessResult RunWorld(const char* world) {
  const emu::Scenario scenario = emu::LoadScenario(World(world));
  return RunInProcess(scenario, "bullet", ScenarioFirmwareParams(scenario));
}

/// Time of the first change into `phase` at or after t_from_s, or -1.
double FirstPhase(const InProcessResult& r, int phase, double t_from_s = 0.0) {
  for (const auto& p : r.phases) {
    if (p.phase == phase && p.t_s >= t_from_s) return p.t_s;
  }
  return -1.0;
}

TEST(ClosedLoop, ClinicalTrialStandsUpHoldsAndSitsDown) {
  // GIVEN the trial patient seated, WHEN he leans and shifts his weight, stands ~10 s and
  // pushes his COP back, THEN the firmware stands him up and sits him down with no fall
  const InProcessResult r = RunWorld("clinical-trial.yaml");
  SCOPED_TRACE(r.Describe());
  EXPECT_TRUE(r.AllPass());
  // the phase sequence 0-1-2-3-4-0, in order
  const double t1 = FirstPhase(r, 1), t2 = FirstPhase(r, 2, t1), t3 = FirstPhase(r, 3, t2),
               t4 = FirstPhase(r, 4, t3), t0 = FirstPhase(r, 0, t4);
  ASSERT_GT(t1, 0.0);
  ASSERT_GT(t2, t1);
  ASSERT_GT(t3, t2);
  ASSERT_GT(t4, t3);
  ASSERT_GT(t0, t4);
  // the transfers take about as long as in the trial (rise ~3 s, descent ~7 s; ours is
  // planned at 9 s, see docs/validation.md)
  EXPECT_GT(t2 - t1, 2.0);
  EXPECT_LT(t2 - t1, 5.0);
  EXPECT_GT(t4 - t3, 4.0);
  EXPECT_LT(t4 - t3, 10.0);
  // he stood ~10 s (the script waits 10 s after phase 2 before asking to sit)
  EXPECT_GT(t3 - t2, 8.0);
  // the truth agrees: he really stood (knees straight, seat unloaded) and ended seated
  EXPECT_TRUE(std::isfinite(r.summary.first_standing_s));
  EXPECT_GT(r.summary.first_standing_s, t1);
  EXPECT_TRUE(r.summary.seated);
  EXPECT_EQ(r.summary.falls, 0);
  EXPECT_EQ(r.fault_bits_seen, 0U);
}

TEST(ClosedLoop, ReachingForwardDoesNotStandHimUp) {
  // GIVEN a patient who leans forward to reach without shifting his weight, THEN the
  // firmware never starts a transfer and he stays seated
  const InProcessResult r = RunWorld("reach-forward.yaml");
  SCOPED_TRACE(r.Describe());
  EXPECT_TRUE(r.AllPass());
  ASSERT_EQ(r.phases.size(), 1U);
  EXPECT_EQ(r.phases[0].phase, 0);
  EXPECT_TRUE(r.summary.seated);
}

TEST(ClosedLoop, SitToStandScenarioPasses) {
  const InProcessResult r = RunWorld("sit-to-stand.yaml");
  SCOPED_TRACE(r.Describe());
  EXPECT_TRUE(r.AllPass());
  EXPECT_GT(FirstPhase(r, 2), 0.0);
  EXPECT_TRUE(std::isfinite(r.summary.first_standing_s));
}

TEST(ClosedLoop, StandToSitScenarioPasses) {
  // GIVEN him standing in front of the chair, WHEN he pushes his COP back, THEN the
  // firmware lowers him onto the chair (phases 2-3-4-0) with no fall
  const InProcessResult r = RunWorld("stand-to-sit.yaml");
  SCOPED_TRACE(r.Describe());
  EXPECT_TRUE(r.AllPass());
  const double t3 = FirstPhase(r, 3), t4 = FirstPhase(r, 4, t3), t0 = FirstPhase(r, 0, t4);
  ASSERT_GT(t3, 3.0);  // not before he pushes
  ASSERT_GT(t4, t3);
  ASSERT_GT(t0, t4);
  EXPECT_TRUE(r.summary.seated);
  EXPECT_EQ(r.summary.falls, 0);
}

TEST(ClosedLoop, SameSeedGivesTheSameRunBitForBit) {
  // two runs of the same scenario and seed: every recorded value identical
  const auto scenario = emu::LoadScenario(World("sit-to-stand.yaml"));
  const InProcessResult a = RunInProcess(scenario, "bullet", ScenarioFirmwareParams(scenario));
  const InProcessResult b = RunInProcess(scenario, "bullet", ScenarioFirmwareParams(scenario));
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) {
    ASSERT_EQ(0, std::memcmp(&a.rows[i].theta_true_rad, &b.rows[i].theta_true_rad,
                             sizeof a.rows[i].theta_true_rad))
        << "row " << i;
    ASSERT_EQ(0, std::memcmp(&a.rows[i].frf_N, &b.rows[i].frf_N, sizeof a.rows[i].frf_N))
        << "row " << i;
  }
}

}  // namespace
}  // namespace halemu::test
