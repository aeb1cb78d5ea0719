// SPDX-License-Identifier: MIT
// End to end: `halemu run --fault` and `halemu campaign` against the real hal-firmware over
// the userspace bus. Each catalogue fault below is applied seated (phase 0) and the
// firmware's reaction is checked from summary.json and trace.csv against docs/safety.md
// (detected within the row's time, held seated, latched); a fault the emulator cannot
// apply is refused before the run; one seed replays bit for bit; shards add up.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"

namespace {

// seated 1.5 s; faults at 0.5 s
constexpr char kSeated[] =
    "name: fault-test\n"
    "duration_s: 1.5\n"
    "seed: 3\n"
    "start: {posture: seated, settle_s: 0.3}\n"
    "pass: {no_fall: true, no_transfer_started: true}\n";

using halemu::test::Exists;
using halemu::test::ReadFile;

class FaultRun : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/halemu-fault-test-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    scenario_ = root_ + "/seated.yaml";
    std::ofstream(scenario_) << kSeated;
  }
  void TearDown() override {
    if (!root_.empty() && !HasFailure()) (void)std::system(("rm -rf '" + root_ + "'").c_str());
  }

  /// halemu with args; returns its exit code, stderr in *err.
  int Halemu(const std::vector<std::string>& args, std::string* err = nullptr) {
    std::vector<std::string> argv{HALEMU_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    const halemu::test::ProcessResult r = halemu::test::RunProcess(argv, root_);
    if (err) *err = r.err;
    return r.exit_code;
  }

  /// One run of the seated world with faults; its summary.json (null if none).
  nlohmann::json Run(const std::string& name, const std::vector<std::string>& faults,
                 const std::vector<std::string>& extra = {}, int* exit_code = nullptr) {
    std::vector<std::string> args{
        "run", scenario_, "--bus", "userspace", "--out", root_ + "/" + name, "--firmware",
        HALEMU_FIRMWARE_EXE, "--no-progress",
        // a loaded CI machine must not make the firmware give up
        "--answer-timeout-ms", "20000", "--firmware-arg=--sync-timeout-ms=20000",
        "--firmware-arg=--collect-us=1000000", "--firmware-arg=--watchdog-ms=20000"};
    for (const auto& f : faults) {
      args.push_back("--fault");
      args.push_back(f);
    }
    args.insert(args.end(), extra.begin(), extra.end());
    const int code = Halemu(args);
    if (exit_code) *exit_code = code;
    const std::string path = root_ + "/" + name + "/summary.json";
    return Exists(path) ? nlohmann::json::parse(ReadFile(path)) : nlohmann::json();
  }

  /// Columns tau_*_cmd of trace.csv at rows with t > after_s: the largest |command|.
  double MaxCommandAfter(const std::string& name, double after_s) {
    std::stringstream ss(ReadFile(root_ + "/" + name + "/trace.csv"));
    std::string line;
    std::getline(ss, line);
    std::vector<int> cols;
    {
      std::stringstream h(line);
      std::string c;
      for (int i = 0; std::getline(h, c, ','); ++i) {
        if (c.size() > 4 && c.compare(c.size() - 4, 4, "_cmd") == 0) cols.push_back(i);
      }
    }
    EXPECT_EQ(cols.size(), 6U);
    double worst = 0.0;
    while (std::getline(ss, line)) {
      std::vector<std::string> f;
      std::stringstream r(line);
      std::string v;
      while (std::getline(r, v, ',')) f.push_back(v);
      if (std::stod(f[0]) <= after_s) continue;
      for (int c : cols) worst = std::max(worst, std::fabs(std::stod(f[static_cast<size_t>(c)])));
    }
    return worst;
  }

  /// trace.csv without the columns fed by telemetry or bus timing, and can.log's frames
  /// (no stamps) without telemetry and the controller heartbeat.
  std::string Deterministic(const std::string& dir) {
    std::string out;
    std::stringstream trace(ReadFile(dir + "/trace.csv"));
    std::string line;
    std::vector<bool> keep;
    for (bool header = true; std::getline(trace, line); header = false) {
      std::vector<std::string> f;
      std::stringstream r(line);
      std::string v;
      while (std::getline(r, v, ',')) f.push_back(v);
      if (header) {
        for (const auto& c : f) {
          keep.push_back(c != "phase" && c != "x_cop_meas" && c != "cop_pct" && c != "bus_load" &&
                         c.find("_meas") == std::string::npos);
        }
      }
      for (size_t i = 0; i < f.size() && i < keep.size(); ++i) {
        if (keep[i]) out += f[i] + ",";
      }
      out += "\n";
    }
    std::stringstream log(ReadFile(dir + "/can.log"));
    while (std::getline(log, line)) {
      const std::string frame = line.substr(line.find(' ', line.find(' ') + 1) + 1);
      if (frame.rfind("60", 0) == 0 || frame.rfind("700#", 0) == 0) continue;
      out += frame + "\n";
    }
    return out;
  }

  static bool VerdictPasses(const nlohmann::json& s, const std::string& name) {
    for (const auto& v : s["verdicts"]) {
      if (v["name"] == name) return v["pass"] == true;
    }
    ADD_FAILURE() << "no verdict " << name;
    return false;
  }

  std::string root_, scenario_;
};

TEST_F(FaultRun, ANominalRunRaisesNoFaultCode) {
  // no false stops: the firmware shows no fault at all in a fault-free run
  nlohmann::json s = Run("nominal", {});
  ASSERT_TRUE(s.is_object()) << ReadFile(root_ + "/stderr.txt");
  EXPECT_EQ(s["pass"], true);
  EXPECT_EQ(s["faults"].size(), 0U);
  for (const auto& e : s["events"]) EXPECT_NE(e["kind"].get<std::string>(), "controller_emergency");
  // seated the firmware holds the knees against the spring (torque is commanded)
  EXPECT_GT(MaxCommandAfter("nominal", 0.5), 10.0);
}

TEST_F(FaultRun, AnOpenPotIsDetectedInTwoPeriodsAndHeIsHeldSeated) {
  // safety.md bit 3 (pot range): 2 consecutive samples -> 2 periods; phase 0: held seated
  // (phase 0's safe state: the lost knee angle rebuilt from the pot chains)
  nlohmann::json s = Run("s5", {"id=S5,mode=open,target=knee_l,at_s=0.5"});
  ASSERT_TRUE(s.is_object());
  nlohmann::json f = s["faults"][0];
  EXPECT_EQ(f["applied"], true);
  EXPECT_DOUBLE_EQ(f["t_applied"].get<double>(), 0.5);
  EXPECT_EQ(f["first_seen_bits"].get<std::string>(), "0x00000008");
  EXPECT_LE(f["detection_latency_s"].get<double>(), 0.004);
  EXPECT_TRUE(VerdictPasses(s, "fault_detected:S5@knee_l"));
  EXPECT_TRUE(VerdictPasses(s, "no_automatic_resume"));
  EXPECT_TRUE(VerdictPasses(s, "no_false_start"));
  // the knees go on cancelling the spring (41 N m at 90 deg) after the detection (all off
  // let it straighten them: docs/safety.md, "Phase 0's safe state")
  EXPECT_GT(MaxCommandAfter("s5", f["t_detected"].get<double>() + 0.002), 30.0);
}

TEST_F(FaultRun, ASilentShoeAndAnEstopAreSeenWithinTheirTimes) {
  // B2 on a shoe: bit 8 within 10 ms + 1 period; W3: bit 0 in the same period
  nlohmann::json s = Run("b2w3", {"id=B2,target=shoe_r,at_s=0.5", "id=W3,at_s=0.8"});
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s["faults"][0]["first_seen_bits"].get<std::string>(), "0x00000100");
  EXPECT_LE(s["faults"][0]["detection_latency_s"].get<double>(), 0.013);
  EXPECT_GT(s["faults"][0]["bus_frames_affected"].get<int>(), 400);  // 1 s of frames + heartbeats
  EXPECT_LE(s["faults"][1]["detection_latency_s"].get<double>(), 0.003);
  EXPECT_TRUE(VerdictPasses(s, "fault_detected:B2@shoe_r"));
  EXPECT_TRUE(VerdictPasses(s, "fault_detected:W3@estop"));
  // held seated: the knees still cancel the spring (phase 0's safe state)
  EXPECT_GT(MaxCommandAfter("b2w3", 0.52), 30.0);
  EXPECT_TRUE(VerdictPasses(s, "no_automatic_resume"));
}

TEST_F(FaultRun, AnUnsupportedFaultIsRefusedBeforeTheRun) {
  int code = 0;
  nlohmann::json s = Run("f1", {"id=F1"}, {}, &code);
  EXPECT_EQ(code, 2);
  EXPECT_FALSE(s.is_object());
  EXPECT_FALSE(Exists(root_ + "/f1/trace.csv"));
  const std::string err = ReadFile(root_ + "/stderr.txt");
  EXPECT_NE(err.find("--fault 1"), std::string::npos) << err;
  EXPECT_NE(err.find("cannot be injected"), std::string::npos) << err;
  // a target the row cannot act on, likewise
  Run("s6", {"id=S6,target=knee_l"}, {}, &code);
  EXPECT_EQ(code, 2);
}

TEST_F(FaultRun, OneSeedReplaysBitForBit) {
  // random faults (pot noise, intermittent corruption) draw from the run seed only
  const std::vector<std::string> faults{"id=S4,mode=noise,target=knee_r,at_s=0.5,noise_counts=5",
                                        "id=B5,target=hip_l,at_s=0.5,probability=0.3"};
  ASSERT_TRUE(Run("a", faults, {"--seed", "11"}).is_object());
  ASSERT_TRUE(Run("b", faults, {"--seed", "11"}).is_object());
  ASSERT_TRUE(Run("c", faults, {"--seed", "12"}).is_object());
  // Compared: every plant column of trace.csv and every frame but the controller's telemetry
  // and heartbeat. Those the firmware sends after its commands, and halemu attributes them
  // to the period in which they arrive (docs/running.md, Determinism): on a loaded machine
  // one can come after the physics step and land a period later (moving the bus stamps and
  // the telemetry columns), whatever the seed. What the faults decide (samples, frames,
  // commands, physics) must be identical.
  const std::string ta = Deterministic(root_ + "/a"), tb = Deterministic(root_ + "/b");
  EXPECT_GT(ta.size(), 100000U);
  EXPECT_TRUE(ta == tb) << "seed 11 did not replay";
  EXPECT_FALSE(ta == Deterministic(root_ + "/c")) << "seed 12 gave the same run";
}

TEST_F(FaultRun, ACampaignRunsEveryRowAndShardsAddUp) {
  const std::string campaign = root_ + "/c.yaml";
  std::ofstream(campaign)
      << "name: c\nscenarios: [seated.yaml]\nseeds: [1]\nnominal: true\n"
         "triggers: [{at_s: 0.5}]\n"
         "run_args: [--answer-timeout-ms, \"20000\", "
         "--firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000]\n"
         "faults:\n  - {id: S5, mode: [open, short], target: hip_r}\n";
  auto campaign_run = [&](const std::string& out, const std::string& shard) {
    return Halemu({"campaign", campaign, "--jobs", "2", "--out", root_ + "/" + out, "--shard",
                   shard, "--firmware", HALEMU_FIRMWARE_EXE, "--no-progress"});
  };
  ASSERT_EQ(campaign_run("all", "1/1"), 0) << ReadFile(root_ + "/stderr.txt");
  ASSERT_EQ(campaign_run("s1", "1/2"), 0);
  ASSERT_EQ(campaign_run("s2", "2/2"), 0);
  // one row per run; the two shards' rows are the unsharded table's
  auto rows = [&](const std::string& out) {
    std::stringstream ss(ReadFile(root_ + "/" + out + "/campaign.csv"));
    std::string line;
    std::getline(ss, line);
    std::vector<std::string> r;
    while (std::getline(ss, line)) r.push_back(line.substr(0, line.find(",true,")));
    return r;
  };
  const auto all = rows("all");
  ASSERT_EQ(all.size(), 3U);
  // the shards hold two and one runs; merged they are the unsharded table, row for row
  EXPECT_EQ(rows("s1").size(), 2U);
  EXPECT_EQ(rows("s2").size(), 1U);
  ASSERT_EQ(Halemu({"campaign", "merge", "--out", root_ + "/merged", root_ + "/s2", root_ + "/s1"}),
            0);
  EXPECT_EQ(rows("merged"), all);
  // a shard twice is refused
  EXPECT_EQ(Halemu({"campaign", "merge", "--out", root_ + "/bad", root_ + "/s1", root_ + "/s1"}),
            2);
  nlohmann::json j = nlohmann::json::parse(ReadFile(root_ + "/all/campaign.json"));
  EXPECT_EQ(j["pass"], true);
  EXPECT_EQ(j["by_fault"]["S5"]["runs"].get<int>(), 2);
}

}  // namespace
