// SPDX-License-Identifier: MIT
// `halemu run`'s command line as a contract: summary.json's command_line carries every option
// `halemu run --help` lists so that it replays the run exactly (run again, it writes the same
// command line and the same verdicts), and the logger's levels: --quiet keeps nothing but the
// errors, --verbose adds the debug lines, on run, view, export and bench. Against the stand-in
// controller (run_fake_controller) over the userspace bus.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"

namespace halemu::emu {
namespace {

constexpr char kShortScenario[] =
    "name: cli-options-test\n"
    "duration_s: 0.4\n"
    "seed: 5\n"
    "start: {posture: seated, settle_s: 0.2}\n"
    "pass: {no_fall: true, joints_within_stops: true, no_other_contact: true}\n";

using test::Exists;
using test::ReadFile;
using test::WriteFile;

class RunCliOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = test::MakeTempDir("halemu-cli-options");
    ASSERT_FALSE(root_.empty());
    scenario_ = root_ + "/short.yaml";
    WriteFile(scenario_, kShortScenario);
  }
  void TearDown() override {
    if (!root_.empty() && !HasFailure()) {
      const std::string cmd = "rm -rf '" + root_ + "'";
      (void)std::system(cmd.c_str());
    }
  }

  test::ProcessResult Halemu(const std::vector<std::string>& args) {
    std::vector<std::string> argv{HALEMU_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    return test::RunProcess(argv, root_, {});
  }

  /// halemu run of the short scenario with the stand-in controller into `out`, plus `extra`.
  test::ProcessResult RunShort(const std::string& out, const std::vector<std::string>& extra) {
    std::vector<std::string> args{"run", scenario_, "--bus", "userspace", "--out", out,
                                  "--firmware", HALEMU_FAKE_CONTROLLER};
    args.insert(args.end(), extra.begin(), extra.end());
    return Halemu(args);
  }

  static nlohmann::json Summary(const std::string& dir) {
    return nlohmann::json::parse(ReadFile(dir + "/summary.json"));
  }

  std::string root_, scenario_;
};

// the long option names in a --help text's option column ("  -q,--quiet", "  --seed UINT")
std::set<std::string> HelpOptions(const std::string& help) {
  std::set<std::string> names;
  std::stringstream ss(help);
  std::string line;
  const std::regex option_column(R"(^\s+(?:-\w,)?(--[a-z][a-z0-9-]*))");
  std::smatch m;
  while (std::getline(ss, line)) {
    if (std::regex_search(line, m, option_column)) names.insert(m[1]);
  }
  return names;
}

TEST_F(RunCliOptionsTest, TheReplayCommandCarriesEveryOptionGivenAndReplaysTheRunExactly) {
  // GIVEN a run with every option of `halemu run --help` set (values not the defaults where
  // there is a choice), --quiet among them
  const std::string out = root_ + "/a";
  const std::vector<std::vector<std::string>> given{
      {"--backend", "bullet"},
      {"--mode", "lockstep"},
      {"--seed", "9"},
      {"--bus-profile", "default"},
      {"--rtf", "50"},
      {"--latency-us", "150"},
      {"--answer-timeout-ms", "1500"},
      {"--startup-timeout-ms", "4000"},
      {"--stop-grace-ms", "1200"},
      {"--firmware-sync-timeout-ms", "3000"},
      {"--cpu", "same"},
      {"--after-loss-s", "0.5"},
      {"--max-deadline-misses", "2"},
      {"--estop-at", "0.3"},
      {"--perturb", "1"},
      {"--physics-step-us", "500"},
      {"--fault", "id=S5,mode=open,target=knee_l,at_s=0.2"},
      {"--firmware-arg=--watchdog-ms"},
      {"--firmware-arg=500"},
      {"--no-progress"},
      {"--monitor"},
      {"--port", "0"},  // halemu view's two flags, the same meaning
      {"--bind", "127.0.0.1"},
      {"--no-recording"},
      {"--mcap"},
      {"--quiet"}};
  std::vector<std::string> extra;
  std::set<std::string> covered{"--bus", "--out", "--firmware", "--help",  // RunShort's
                                // exclusive with --quiet: their own runs below
                                "--verbose", "--json"};
  for (const auto& g : given) {
    extra.insert(extra.end(), g.begin(), g.end());
    covered.insert(g[0].substr(0, g[0].find('=')));
  }
  // (the test itself: it sets every option halemu run has)
  for (const std::string& name : HelpOptions(Halemu({"run", "--help"}).out)) {
    EXPECT_TRUE(covered.count(name)) << name << " is an option of halemu run the test does not set";
  }
  const test::ProcessResult first = RunShort(out, extra);
  ASSERT_TRUE(first.exit_code == 0 || first.exit_code == 1) << first.err;
  const nlohmann::json s = Summary(out);
  const std::string command = s.at("command_line").get<std::string>();

  // THEN command_line, split into words by the shell, has each option with its value
  const test::ProcessResult split =
      test::RunProcess({"/bin/sh", "-c", "set -- " + command + "; printf '%s\\n' \"$@\""}, root_, {});
  std::vector<std::string> words;
  {
    std::stringstream ss(split.out);
    std::string w;
    while (std::getline(ss, w)) words.push_back(w);
  }
  ASSERT_GT(words.size(), 2u) << command;
  EXPECT_EQ(words[0], HALEMU_EXE);
  EXPECT_EQ(words[1], "run");
  auto has = [&](const std::vector<std::string>& seq) {
    for (std::size_t i = 0; i + seq.size() <= words.size(); ++i) {
      if (std::equal(seq.begin(), seq.end(), words.begin() + static_cast<long>(i))) return true;
    }
    return false;
  };
  for (const auto& g : given) {
    EXPECT_TRUE(has(g)) << g[0] << (g.size() > 1 ? " " + g[1] : "") << " not in " << command;
  }
  EXPECT_TRUE(has({"--bus", "userspace"})) << command;
  EXPECT_TRUE(has({"--out", out})) << command;
  EXPECT_TRUE(has({"--firmware", HALEMU_FAKE_CONTROLLER})) << command;

  // AND run again from it, the same command line and the same verdicts
  const std::string first_verdicts = s.at("verdicts").dump();
  const test::ProcessResult again = test::RunProcess({"/bin/sh", "-c", command}, root_, {});
  EXPECT_EQ(again.exit_code, first.exit_code) << again.err;
  const nlohmann::json r = Summary(out);
  EXPECT_EQ(r.at("command_line").get<std::string>(), command);
  EXPECT_EQ(r.at("verdicts").dump(), first_verdicts);
  EXPECT_EQ(r.at("periods"), s.at("periods"));
  EXPECT_EQ(r.at("seed"), 9);
  // --quiet, replayed too: nothing on stdout either time, and no progress line
  EXPECT_EQ(first.out, "");
  EXPECT_EQ(again.out, "");
  EXPECT_EQ(first.err.find("t = "), std::string::npos) << first.err;
}

TEST_F(RunCliOptionsTest, JsonAndVerboseAreReplayedToo) {
  const test::ProcessResult j = RunShort(root_ + "/j", {"--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const nlohmann::json printed = nlohmann::json::parse(j.out);  // one object, nothing else
  EXPECT_EQ(printed.at("pass"), true);
  EXPECT_NE(Summary(root_ + "/j").at("command_line").get<std::string>().find(" --json"),
            std::string::npos);
  const test::ProcessResult v = RunShort(root_ + "/v", {"-v"});
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(Summary(root_ + "/v").at("command_line").get<std::string>().find(" --verbose"),
            std::string::npos);
}

TEST_F(RunCliOptionsTest, QuietSilencesProgressAndReportButKeepsErrors) {
  // GIVEN the same run without and with --quiet
  const test::ProcessResult loud = RunShort(root_ + "/loud", {});
  const test::ProcessResult quiet = RunShort(root_ + "/quiet", {"--quiet"});
  ASSERT_EQ(loud.exit_code, 0) << loud.err;
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  // THEN without: what was opened and the verdicts (stdout), the progress line (stderr);
  // with: neither, and the same outputs
  EXPECT_NE(loud.out.find("halemu: PASS"), std::string::npos) << loud.out;
  EXPECT_NE(loud.err.find("t = "), std::string::npos) << loud.err;
  EXPECT_EQ(quiet.out, "");
  EXPECT_EQ(quiet.err, "");
  EXPECT_TRUE(Exists(root_ + "/quiet/summary.json"));
  EXPECT_TRUE(Exists(root_ + "/quiet/report.html"));
  // AND an error is still printed under --quiet, with its exit code
  const test::ProcessResult bad = RunShort(root_ + "/bad", {"--quiet", "--monitor=70000"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--monitor=70000: PORT must be a TCP port"), std::string::npos)
      << bad.err;
  const test::ProcessResult bad_port = RunShort(root_ + "/bad-port", {"--quiet", "--port", "-1"});
  EXPECT_EQ(bad_port.exit_code, 2);
  EXPECT_NE(bad_port.err.find("--port -1: PORT must be a TCP port"), std::string::npos)
      << bad_port.err;
  // --monitor=P and --port Q are one setting: two ports are refused, not one silently kept
  const test::ProcessResult two =
      RunShort(root_ + "/two-ports", {"--quiet", "--monitor=8100", "--port", "8101"});
  EXPECT_EQ(two.exit_code, 2);
  EXPECT_NE(two.err.find("name two ports"), std::string::npos) << two.err;
  const test::ProcessResult missing =
      Halemu({"run", root_ + "/no-such.yaml", "--quiet", "--bus", "userspace", "--firmware",
              HALEMU_FAKE_CONTROLLER, "--out", root_ + "/missing"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no-such.yaml"), std::string::npos) << missing.err;
  EXPECT_EQ(missing.out, "");
}

TEST_F(RunCliOptionsTest, VerboseAddsDebugLinesOnStderrOnly) {
  const test::ProcessResult plain = RunShort(root_ + "/plain", {"--no-progress"});
  const test::ProcessResult verbose = RunShort(root_ + "/verbose", {"--no-progress", "--verbose"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  ASSERT_EQ(verbose.exit_code, 0) << verbose.err;
  EXPECT_EQ(plain.err.find("debug: "), std::string::npos) << plain.err;
  // the resolved command, the scenario's steps and the firmware's command line
  EXPECT_NE(verbose.err.find("debug: halemu: as given: "), std::string::npos) << verbose.err;
  EXPECT_NE(verbose.err.find("control period 1000 us, physics step"), std::string::npos)
      << verbose.err;
  EXPECT_NE(verbose.err.find(std::string("debug: halemu: firmware.yaml in ")), std::string::npos)
      << verbose.err;
  EXPECT_EQ(verbose.out.find("debug: "), std::string::npos) << verbose.out;
  // stdout is the same report either way (lines naming the folder aside)
  EXPECT_NE(verbose.out.find("halemu: PASS"), std::string::npos);
  // --verbose and --quiet together are refused
  EXPECT_EQ(RunShort(root_ + "/both", {"--verbose", "--quiet"}).exit_code, 2);
}

TEST_F(RunCliOptionsTest, ViewAndExportTakeQuietAndVerboseToo) {
  ASSERT_EQ(RunShort(root_ + "/r", {"--no-progress"}).exit_code, 0);
  // view --report: "wrote" without --quiet, nothing with
  const test::ProcessResult loud = Halemu({"view", root_ + "/r", "--report"});
  const test::ProcessResult quiet = Halemu({"view", root_ + "/r", "--report", "-q"});
  EXPECT_EQ(loud.exit_code, 0) << loud.err;
  EXPECT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_NE(loud.out.find("halemu view: wrote"), std::string::npos) << loud.out;
  EXPECT_EQ(quiet.out, "");
  EXPECT_EQ(quiet.err, "");
  // an error under --quiet: a folder without a run
  const std::string empty = root_ + "/empty";
  ASSERT_EQ(std::system(("mkdir -p '" + empty + "'").c_str()), 0);
  const test::ProcessResult bad = Halemu({"view", empty, "--report", "--quiet"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("halemu view: "), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find(empty), std::string::npos) << bad.err;
  // export mcap of a folder that is not a run: the error under --quiet, exit code as before
  const test::ProcessResult mcap = Halemu({"export", "mcap", empty, "--quiet"});
  EXPECT_NE(mcap.exit_code, 0);
  EXPECT_NE(mcap.err.find("halemu export mcap"), std::string::npos) << mcap.err;
}

TEST_F(RunCliOptionsTest, BenchListsMujocoWithBulletAndOdeAndIsQuietOnRequest) {
  // GIVEN physics alone for 0.1 s of the short scenario on the default engines
  const std::string figures = root_ + "/bench.json";
  const test::ProcessResult loud =
      Halemu({"bench", scenario_, "--no-runs", "--physics-seconds", "0.1", "--out", root_ + "/b"});
  ASSERT_EQ(loud.exit_code, 0) << loud.err;
  // THEN a row per engine, MuJoCo among them
  for (const char* engine : {"| bullet | engine", "| ode | engine", "| mujoco | engine"}) {
    EXPECT_NE(loud.out.find(engine), std::string::npos) << engine << " missing in\n" << loud.out;
  }
  // AND --quiet prints nothing but leaves the figures in --json, each engine's measured
  const test::ProcessResult quiet =
      Halemu({"bench", scenario_, "--no-runs", "--physics-seconds", "0.1", "--out", root_ + "/b",
              "--json", figures, "--quiet"});
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.out, "");
  const nlohmann::json j = nlohmann::json::parse(ReadFile(figures));
  std::set<std::string> engines;
  for (const auto& f : j.at("physics")) {
    engines.insert(f.at("engine").get<std::string>());
    EXPECT_GT(f.at("steps_per_cpu_s").get<double>(), 0.0) << f.dump();
  }
  EXPECT_EQ(engines, (std::set<std::string>{"bullet", "ode", "mujoco"}));
  // AND an engine bench does not know is refused naming the allowed ones
  const test::ProcessResult bad = Halemu({"bench", scenario_, "--no-runs", "--engines", "bulet"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("allowed bullet, ode, mujoco"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace halemu::emu
