// SPDX-License-Identifier: MIT
// The firmware core against the 3-D wearer (wearer.body: 3d, issue 18) on ODE, in-process:
// the clinical trial's start, seated then the first rise into standing. A symmetric wearer
// on a symmetric chair between symmetric bars has no reason to lean to either side: the
// M-L COP and CoM stay on the midline and the pelvis does not roll, while the sagittal
// motion is the planar body's (rise within the trial's ~3 s, standing by 10 s).
//
// Why the M-L COP is judged over 100 ms: after seat-off (~5.2-5.9 s) the firmware's rise
// ankle law keeps each foot on its forefoot (heel pad at 0 N, ankle at 30-40 N m) and each
// heel taps down on its own at ~18 Hz (100-250 N for ~5 ms: the law feeds the raw pad sum
// forward). The taps are a sagittal limit cycle; which foot taps first is decided by the
// sensor noise of each side, and one tap moves the instantaneous M-L COP 1-3 cm towards
// its foot (200 N at the foot's 9 cm / 650 N). Per sample it reached 10-39 mm on main and
// on the seated start alike, seeds 1-6 (docs/closed-loop-status.md, session 11). What a
// lateral asymmetry of the wearer would show is a shift that lasts: the mean over 100 ms
// (about two tap cycles, well inside his lateral sway's ~1 s), the CoM, the pelvis roll.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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
  // AND whenever the feet carry (> 100 N throughout) the M-L COP's mean over any 100 ms
  // stays within 1 cm of the midline; the CoM within 5 mm, the pelvis within 0.5 deg of
  // level, the bars' lateral hold under 20 N
  constexpr size_t kMeanRows = 100;  // 100 ms at the 1 ms control period
  ASSERT_EQ(scenario.control_period_us, 1000U);
  double worst_cop = 0.0, worst_com = 0.0, worst_roll = 0.0, worst_bar = 0.0;
  double raw_min = 0.0, raw_max = 0.0, window_sum = 0.0;
  size_t window_rows = 0;  // consecutive loaded rows ending at this one
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const emu::TraceRow& row = r.rows[i];
    double feet = 0.0;
    for (double f : row.frf_true_N) feet += f;
    if (feet > 100.0 && !std::isnan(row.y_cop_true_m)) {
      raw_min = std::min(raw_min, row.y_cop_true_m);
      raw_max = std::max(raw_max, row.y_cop_true_m);
      window_sum += row.y_cop_true_m;
      if (++window_rows > kMeanRows) window_sum -= r.rows[i - kMeanRows].y_cop_true_m;
      if (window_rows >= kMeanRows) {
        worst_cop = std::max(worst_cop, std::abs(window_sum / static_cast<double>(kMeanRows)));
      }
    } else {
      window_sum = 0.0;
      window_rows = 0;
    }
    worst_com = std::max(worst_com, std::abs(row.com_y_m));
    worst_roll = std::max(worst_roll, std::abs(row.pelvis_roll_rad));
    worst_bar = std::max({worst_bar, std::abs(row.hand_force_N[1]), std::abs(row.hand_force_N[4])});
  }
  std::printf("figure M-L COP per sample %+.1f .. %+.1f mm, worst 100 ms mean %.1f mm, CoM %.2f mm\n",
              raw_min * 1e3, raw_max * 1e3, worst_cop * 1e3, worst_com * 1e3);
  EXPECT_LT(worst_cop, 0.010);
  EXPECT_LT(worst_com, 0.005);
  EXPECT_LT(worst_roll, 0.5 * M_PI / 180.0);
  EXPECT_LT(worst_bar, 20.0);
}

}  // namespace
}  // namespace halemu::test
