// SPDX-License-Identifier: MIT
// The firmware core against the Bullet plant, in-process: the scenarios of worlds/ judged by
// the emulator's oracle (ground truth only), never by what the firmware believes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "halemu/bridge/protocol_frame.hpp"
#include "halemu/emu/app/nodes.hpp"
#include "halemu/emu/body.hpp"
#include "halemu/emu/firmware_fit.hpp"
#include "halemu/fw/model.hpp"
#include "halemu/fw/platform/output_scheduler.hpp"
#include "inprocess_link.hpp"

namespace halemu::test {
namespace {

std::string World(const char* name) { return std::string(HALEMU_WORLDS_DIR) + "/" + name; }

InProcessResult RunWorld(const char* world) {
  const emu::Scenario scenario = emu::LoadScenario(World(world));
  return RunInProcess(scenario, "bullet", ScenarioFirmwareParams(scenario));
}

// The phases the firmware went through, in order ("0 1 2 3 4 0").
std::string PhaseSequence(const InProcessResult& r) {
  std::string seq;
  for (const auto& pc : r.phases) seq += (seq.empty() ? "" : " ") + std::to_string(pc.phase);
  return seq;
}

TEST(ClosedLoop, ClinicalTrialStandsHimUpAndSitsHimDownWithEveryVerdictPassing) {
  // GIVEN the trial: seated, he leans and pulls to stand, stands ~10 s braced on the bars,
  // pushes his COP back to ask to sit; THEN the firmware goes through every phase once, he
  // stands within 10 s, is seated at the end, and the oracle (ground truth: no fall, hoist
  // never loaded, joints within their stops, no other contact, CoM supported, COP inside the
  // feet) passes every verdict; the firmware raised no fault bit
  const InProcessResult r = RunWorld("clinical-trial.yaml");
  SCOPED_TRACE(r.Describe());
  EXPECT_TRUE(r.AllPass());
  EXPECT_EQ(PhaseSequence(r), "0 1 2 3 4 0");
  EXPECT_EQ(r.fault_bits_seen, 0U);
  EXPECT_TRUE(r.summary.seated);
  // the transfers took about as long as in the trial (rise ~3 s, descent ~7 s) and he
  // stood in between for about the 10 s the scenario gives him
  ASSERT_EQ(r.phases.size(), 6U);
  EXPECT_NEAR(r.phases[2].t_s - r.phases[1].t_s, 3.0, 1.0) << "rise";
  EXPECT_NEAR(r.phases[4].t_s - r.phases[3].t_s, 8.0, 2.0) << "descent";
  EXPECT_NEAR(r.phases[3].t_s - r.phases[2].t_s, 11.0, 1.5) << "standing";
}

// The fields of one CSV line.
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> f;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) f.push_back(cell);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

TEST(ClosedLoop, TheTraceShowsTheCoresJointReferencesAsTheBusCarriesThem) {
  // GIVEN the descent (stand, sit down, seated) with the core in the loop and its telemetry
  // of every period
  const emu::Scenario scenario = emu::LoadScenario(World("stand-to-sit.yaml"));
  std::vector<fw::Telemetry> tm;
  const InProcessResult r = RunInProcess(scenario, "bullet", ScenarioFirmwareParams(scenario), &tm);
  ASSERT_EQ(tm.size(), r.rows.size());
  // the in-process trace has the core's references as they are
  for (size_t k = 0; k < tm.size(); k += 97) {
    EXPECT_EQ(r.rows[k].theta_ref_rad[1], static_cast<double>(tm[k].knee_ref_rad[0])) << k;
    EXPECT_EQ(r.rows[k].theta_ref_rad[3], static_cast<double>(tm[k].hip_ref_rad[1])) << k;
  }
  // WHEN each period's telemetry goes through the firmware's output scheduler onto the bus
  // (FD frames), into the emulator's monitor node and into the trace line halemu run writes
  const std::vector<std::string> header = SplitCsv(emu::TraceCsvHeader());
  const char* const names[6] = {"theta_hip_l_ref", "theta_knee_l_ref", "theta_ankle_l_ref",
                                "theta_hip_r_ref", "theta_knee_r_ref", "theta_ankle_r_ref"};
  size_t col[6];
  for (int i = 0; i < 6; ++i) {
    col[i] =
        static_cast<size_t>(std::find(header.begin(), header.end(), names[i]) - header.begin());
    ASSERT_LT(col[i], header.size()) << names[i];
  }
  fw::OutputScheduler scheduler;
  emu::PatientMonitorNode monitor;
  monitor.Reset();
  const fw::Telemetry* shown = nullptr;  // the telemetry of the last reference frame sent
  int frames = 0, ankle_rows = 0, empty_ankle_rows_standing = 0, standing_rows = 0;
  for (size_t k = 0; k < tm.size(); ++k) {
    fw::Outputs out;
    out.telemetry = tm[k];
    bridge::Payload payloads[fw::kMaxFramesPerPeriod];
    const size_t n = scheduler.BuildPeriod(1000U * k, out, payloads);
    for (size_t i = 0; i < n; ++i) {
      const bridge::Frame frame = bridge::ToFrame(payloads[i], bridge::DefaultBusProfile());
      if (!emu::PatientMonitorNode::IsTelemetry(frame)) continue;
      ASSERT_EQ(monitor.Receive(frame), bridge::DecodeStatus::kOk) << "period " << k;
      if (frame.id == bridge::kTelemetryJointRefsId) {
        // 10 ms after the first period, then every 20 ms
        EXPECT_EQ(k % 20, 10U) << "period " << k;
        shown = &tm[k];
        ++frames;
      }
    }
    emu::TraceRow row = r.rows[k];
    row.theta_ref_rad = monitor.View().theta_ref_rad;
    const std::vector<std::string> f = SplitCsv(emu::TraceCsvLine(row));
    ASSERT_EQ(f.size(), header.size());
    // THEN empty before the first frame, afterwards the core's references of the period
    // the frame was built in, within half a count (1 mrad) of the frame's 2 mrad
    if (shown == nullptr) {
      for (size_t c : col) EXPECT_TRUE(f[c].empty()) << "period " << k;
      continue;
    }
    const float core[6] = {shown->hip_ref_rad[0], shown->knee_ref_rad[0], shown->ankle_ref_rad[0],
                           shown->hip_ref_rad[1], shown->knee_ref_rad[1], shown->ankle_ref_rad[1]};
    for (int i = 0; i < 6; ++i) {
      if (std::isnan(core[i])) {
        EXPECT_TRUE(f[col[i]].empty()) << names[i] << " period " << k;
        continue;
      }
      ASSERT_FALSE(f[col[i]].empty()) << names[i] << " period " << k;
      EXPECT_NEAR(std::stod(f[col[i]]), core[i], 0.001 + 1e-6) << names[i] << " period " << k;
    }
    if (!f[col[2]].empty()) ++ankle_rows;
    if (shown->phase == fw::Phase::kStanding) {
      ++standing_rows;
      if (f[col[2]].empty() && f[col[5]].empty()) ++empty_ankle_rows_standing;
    }
  }
  EXPECT_EQ(frames, static_cast<int>((tm.size() + 9) / 20));
  // standing, the ankles follow the COP (no angle reference); the descent plans them
  EXPECT_GT(standing_rows, 1000);
  EXPECT_EQ(empty_ankle_rows_standing, standing_rows);
  EXPECT_GT(ankle_rows, 3000) << "the descent's planned ankle angle is shown";
}

TEST(ClosedLoop, SitToStandAloneStandsHimUpAndHeStaysStanding) {
  const InProcessResult r = RunWorld("sit-to-stand.yaml");
  SCOPED_TRACE(r.Describe());
  EXPECT_TRUE(r.AllPass());
  EXPECT_EQ(PhaseSequence(r), "0 1 2") << "no descent he did not ask for";
  EXPECT_EQ(r.fault_bits_seen, 0U);
}

TEST(ClosedLoop, StandToSitAloneSitsHimDown) {
  const InProcessResult r = RunWorld("stand-to-sit.yaml");
  SCOPED_TRACE(r.Describe());
  EXPECT_TRUE(r.AllPass());
  EXPECT_EQ(PhaseSequence(r), "2 3 4 0");
  EXPECT_EQ(r.fault_bits_seen, 0U);
  EXPECT_TRUE(r.summary.seated);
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

/// CoM of everything above the ankles (both legs alike), from the ankle axis, forward
/// positive: the plant's own kinematics, with the feet taken out.
double PlantComAboveAnkles(const emu::BodyModel& body, const emu::BodyState& state) {
  const auto poses = emu::ForwardKinematics(body, state);
  double m = 0.0, mx = 0.0;
  const int foot_l = body.FindLink("foot_l");
  for (size_t i = 0; i < body.links.size(); ++i) {
    const auto& l = body.links[i];
    if (l.name.rfind("foot_", 0) == 0) continue;
    m += l.mass_kg;
    mx += l.mass_kg * (poses[i] * l.com_m).x();
  }
  return mx / m - poses[static_cast<size_t>(foot_l)].translation().x();
}

TEST(FirmwareFit, FittedModelPutsTheCoMWhereThePlantHasItTable1DoesNot) {
  // GIVEN the trial patient's body and the firmware model fitted to it from worlds/
  const emu::BodyModel body =
      emu::LoadBodyModel(emu::BuildBodyUrdf(emu::DefaultBodyParams()), "trial patient");
  const emu::Scenario scenario = emu::LoadScenario(World("clinical-trial.yaml"));
  const fw::Params fitted = ScenarioFirmwareParams(scenario);
  const fw::Params table1 = fw::DefaultParams();
  const emu::Environment env;
  // WHEN both models estimate the CoM over postures from seated to standing
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> hip(0.0, 2.0), knee(0.0, 1.7), ankle(-0.3, 0.4);
  double worst_fit = 0.0, worst_table1 = 0.0;
  for (int k = 0; k < 500; ++k) {
    const std::array<double, 3> q{hip(rng), knee(rng), ankle(rng)};
    const emu::BodyState st = emu::FeetFlatState(body, env, q);
    const double truth = PlantComAboveAnkles(body, st);
    fw::LegAngles a;
    a.hip_rad = static_cast<float>(q[0]);
    a.knee_rad = static_cast<float>(q[1]);
    a.ankle_rad = static_cast<float>(q[2]);
    worst_fit = std::max(worst_fit,
                         std::abs(fw::ModelCop(fw::WholeBodyModel(fitted), a) - truth));
    worst_table1 = std::max(worst_table1,
                            std::abs(fw::ModelCop(fw::WholeBodyModel(table1), a) - truth));
  }
  // THEN the fit is off by no more than what its point-on-axis form cannot represent (the
  // HAT CoM lies ~12 mm off the trunk axis: at most that x HAT share of the mass above the
  // ankles, + 0.5 mm), while Table 1 (HAT CoM 0.45 m above the hip, ours 0.26 m) is
  // centimetres off
  emu::FitResidual residual;
  emu::FitFirmwareModel(body, &residual);
  const double m_hat = fitted.hat_mass_kg;
  const double m_above = m_hat + 2.0 * (fitted.shank_mass_kg + fitted.thigh_mass_kg);
  EXPECT_LT(worst_fit, residual.max_off_axis_m * m_hat / m_above + 0.0005);
  EXPECT_LT(worst_fit, 0.01);
  EXPECT_GT(worst_table1, 0.03);
}

TEST(FirmwareFit, CommittedTrialPatientFileIsTheFitOfTheTrialPatient) {
  // the file the worlds hand the firmware must not go stale when the body model changes
  const emu::BodyModel body =
      emu::LoadBodyModel(emu::BuildBodyUrdf(emu::DefaultBodyParams()), "trial patient");
  const auto fit = emu::FitFirmwareModel(body);
  std::ifstream in(World("firmware/trial-patient.yaml"));
  ASSERT_TRUE(in) << "worlds/firmware/trial-patient.yaml";
  std::string line;
  std::size_t matched = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(':');
    ASSERT_NE(colon, std::string::npos) << line;
    const std::string name = line.substr(0, colon);
    const double value = std::stod(line.substr(colon + 1));
    bool found = false;
    for (const auto& [n, v] : fit) {
      if (n == name) {
        EXPECT_NEAR(value, v, 1e-4) << name << ": regenerate with tests/integration/fit_firmware";
        found = true;
      }
    }
    EXPECT_TRUE(found) << name << " is not part of the fit";
    matched += found ? 1 : 0;
  }
  EXPECT_EQ(matched, fit.size());
}

}  // namespace
}  // namespace halemu::test
