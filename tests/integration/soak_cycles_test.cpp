// SPDX-License-Identifier: MIT
// The soak's cycle repeated in-process against the Bullet plant (issue 9): consecutive
// sit-stand-sit cycles of worlds/soak.yaml, built exactly as tools/soak builds its scenario,
// judged on ground truth: every cycle goes through its phases with no fault bit, and the
// seated posture he rises from does not drift from cycle to cycle (docs/reliability.md).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "inprocess_link.hpp"

namespace halemu::test {
namespace {

constexpr double kDegPerRad = 57.29577951308232;
constexpr int kCycles = 3;
// tools/soak: 2 s before the first lean, 28 s a cycle
constexpr double kLeadS = 2.0;
constexpr double kCycleS = 28.0;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// worlds/soak.yaml with its script's cycle (between the "cycle begin" / "cycle end" marks)
// repeated `cycles` times, the later cycles starting 5 s after the previous one's last step
// (tools/soak's make_scenario, the same text rules), written next to the test binary.
std::string MakeSoakScenario(int cycles) {
  const std::string worlds = HALEMU_WORLDS_DIR;
  std::string text = ReadFile(worlds + "/soak.yaml");
  const auto begin = text.find("    # cycle begin");
  const auto end = text.find("    # cycle end");
  if (begin == std::string::npos || end == std::string::npos || end < begin) return {};
  const std::string block = text.substr(begin, end - begin);
  std::string again = block;
  const std::string first = "    - {at_s: 2.0,";
  const auto at = again.find(first);
  if (at == std::string::npos) return {};
  again.replace(at, first.size(), "    - {after_s: 5.0,");
  std::string script = block;
  for (int i = 1; i < cycles; ++i) script += again;
  text = text.substr(0, begin) + script + text.substr(end);
  // duration, and the firmware's parameter file relative to worlds/
  const auto d = text.find("\nduration_s: ");
  const auto d_end = text.find('\n', d + 1);
  std::ostringstream duration;
  duration << "\nduration_s: " << kLeadS + kCycleS * cycles;
  text = text.substr(0, d) + duration.str() + text.substr(d_end);
  const std::string rel = "params_file: firmware/";
  const auto pf = text.find(rel);
  if (pf != std::string::npos) text.replace(pf, rel.size(), "params_file: " + worlds + "/firmware/");
  std::string path = std::string(HALEMU_TEST_OUT_DIR) + "/soak-" + std::to_string(cycles) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

// Mean of both legs' true angle of joint `joint` (0 hip, 1 knee, 2 ankle) at time t_s, deg.
double MeanAngleDeg(const InProcessResult& r, double t_s, size_t joint) {
  for (const auto& row : r.rows) {
    if (row.t_s + 1e-9 >= t_s) {
      return 0.5 * (row.theta_true_rad[joint] + row.theta_true_rad[3 + joint]) * kDegPerRad;
    }
  }
  return NAN;
}

TEST(SoakCycles, ThreeCyclesCompleteWithoutFaultAndTheSeatedPostureDoesNotDrift) {
  // GIVEN the soak's cycle three times in a row: he leans and pulls, the suit stands him up,
  // he stands 4 s, asks to sit, is lowered, lets go of the bars once the seat has him, sits
  // up and rests
  const std::string path = MakeSoakScenario(kCycles);
  ASSERT_FALSE(path.empty()) << "worlds/soak.yaml lacks its cycle marks";
  const emu::Scenario scenario = emu::LoadScenario(path);
  const InProcessResult r = RunInProcess(scenario, "bullet", ScenarioFirmwareParams(scenario));
  SCOPED_TRACE(r.Describe());

  // THEN the firmware goes through every phase of every cycle, in order, and ends seated
  std::string seq;
  for (const auto& pc : r.phases) seq += (seq.empty() ? "" : " ") + std::to_string(pc.phase);
  std::string want = "0";
  for (int i = 0; i < kCycles; ++i) want += " 1 2 3 4 0";
  ASSERT_EQ(seq, want);
  EXPECT_EQ(r.fault_bits_seen, 0U);
  EXPECT_TRUE(r.summary.seated);
  // every verdict of the oracle's ground truth: no fall (no landing faster than 0.5 m/s
  // either), hoist never loaded, joints within their stops, nothing but feet and buttocks
  // touching, and the CoM supported: by the feet or the bars, and in the last centimetre of
  // each descent by the seat right under him (docs/validation.md, "The seat as a support")
  ASSERT_FALSE(r.verdicts.empty());
  for (const auto& v : r.verdicts) EXPECT_TRUE(v.pass) << v.name << " " << v.value;
  EXPECT_EQ(r.summary.landings, kCycles);
  EXPECT_EQ(r.summary.seat_catches, kCycles);

  // each cycle's transfers take as long as the first's: the same plan from the same posture
  // (a rise 2.9 s, a descent ~9.7 s, the decay 2 s); 0.1 s = 5 telemetry frames
  std::vector<double> rise_start, rise, descent, seating;
  for (size_t i = 1; i + 4 < r.phases.size(); i += 5) {
    rise_start.push_back(r.phases[i].t_s);
    rise.push_back(r.phases[i + 1].t_s - r.phases[i].t_s);
    descent.push_back(r.phases[i + 3].t_s - r.phases[i + 2].t_s);
    seating.push_back(r.phases[i + 4].t_s - r.phases[i + 3].t_s);
  }
  ASSERT_EQ(rise_start.size(), static_cast<size_t>(kCycles));
  for (int i = 1; i < kCycles; ++i) {
    EXPECT_NEAR(rise[i], rise[0], 0.1) << "cycle " << i + 1;
    EXPECT_NEAR(descent[i], descent[0], 0.1) << "cycle " << i + 1;
    EXPECT_NEAR(seating[i], seating[0], 0.1) << "cycle " << i + 1;
  }

  // and the posture he rises from in the last cycle is the first cycle's within 3 deg at the
  // knee and the ankle. Why 3 deg: with his feet and the chair fixed, his seated posture is
  // set by where his pelvis lands along the seat: 1.1 deg of knee and 1.4 deg of ankle per
  // cm (two-link geometry of his 0.39 m shank and thigh at the seat's height); 3 deg is
  // ~2 cm, less than the ~3 cm the descent leaves him above the seat when the decay begins
  // (the seat criteria), so one landing's scatter passes, while the old plan's drift (90 / 14,
  // 80 / 1, 65 / -12 deg: ~8 cm a cycle) fails at the second cycle already
  const double t_first = rise_start.front();
  const double t_last = rise_start.back();
  const double knee_first = MeanAngleDeg(r, t_first, 1);
  const double ankle_first = MeanAngleDeg(r, t_first, 2);
  const double knee_last = MeanAngleDeg(r, t_last, 1);
  const double ankle_last = MeanAngleDeg(r, t_last, 2);
  EXPECT_NEAR(knee_last, knee_first, 3.0) << "knee at the rise start, deg";
  EXPECT_NEAR(ankle_last, ankle_first, 3.0) << "ankle at the rise start, deg";
}

}  // namespace
}  // namespace halemu::test
