// SPDX-License-Identifier: MIT
// The firmware core against the 3-D wearer (wearer.body: 3d, issue 18) on ODE, in-process:
// the clinical trial's start, seated then the first rise into standing. A symmetric wearer
// on a symmetric chair between symmetric bars has no reason to lean to either side: the
// M-L COP and CoM stay on the midline and the pelvis does not roll, while the sagittal
// motion is the planar body's (rise within the trial's ~3 s, standing by 10 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "inprocess_link.hpp"

namespace halemu::test {
namespace {

TEST(ClosedLoop3d, TheSymmetricWearerRisesOnTheMidline) {
  // GIVEN the 3-D clinical trial cut at 9 s (seated, lean and pull from 2 s, the rise)
  emu::Scenario scenario =
      emu::LoadScenario(std::string(HALEMU_WORLDS_DIR) + "/body/clinical-trial-3d.yaml");
  ASSERT_EQ(scenario.wearer.body, emu::WearerSpec::Body::k3d);
  scenario.duration_s = 9.0;
  scenario.pass.seated_at_end.reset();
  const InProcessResult r = RunInProcess(scenario, "ode", ScenarioFirmwareParams(scenario));
  SCOPED_TRACE(r.Describe());
  // THEN the firmware rises him (phase 1 then 2) in about the trial's 3 s and he stands
  ASSERT_GE(r.phases.size(), 3U);
  EXPECT_EQ(r.phases[1].phase, 1);
  EXPECT_EQ(r.phases[2].phase, 2);
  EXPECT_NEAR(r.phases[2].t_s - r.phases[1].t_s, 3.0, 1.0) << "rise";
  EXPECT_TRUE(r.AllPass());
  EXPECT_EQ(r.fault_bits_seen, 0U);
  // AND whenever the feet carry (> 100 N) the M-L COP stays within 1 cm of the midline; the
  // CoM within 5 mm, the pelvis within 0.5 deg of level, the bars' lateral hold under 20 N
  double worst_cop = 0.0, worst_com = 0.0, worst_roll = 0.0, worst_bar = 0.0;
  for (const emu::TraceRow& row : r.rows) {
    double feet = 0.0;
    for (double f : row.frf_true_N) feet += f;
    if (feet > 100.0 && !std::isnan(row.y_cop_true_m)) {
      worst_cop = std::max(worst_cop, std::abs(row.y_cop_true_m));
    }
    worst_com = std::max(worst_com, std::abs(row.com_y_m));
    worst_roll = std::max(worst_roll, std::abs(row.pelvis_roll_rad));
    worst_bar = std::max({worst_bar, std::abs(row.hand_force_N[1]), std::abs(row.hand_force_N[4])});
  }
  EXPECT_LT(worst_cop, 0.010);
  EXPECT_LT(worst_com, 0.005);
  EXPECT_LT(worst_roll, 0.5 * M_PI / 180.0);
  EXPECT_LT(worst_bar, 20.0);
}

}  // namespace
}  // namespace halemu::test
