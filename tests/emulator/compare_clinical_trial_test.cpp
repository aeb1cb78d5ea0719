// SPDX-License-Identifier: MIT
// Issue 5's cross-engine test: the clinical-trial scenario (worlds/clinical-trial.yaml) run
// by `halemu compare` on Bullet and ODE with the real firmware, two perturbed repetitions
// each plus the dt/2 runs, is consistent within the default tolerances
// (worlds/compare/tolerances.yaml), and both engines pass all its verdicts (the second test).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

/// One `halemu compare` of clinical-trial, shared by the tests of this binary.
struct Comparison {
  std::string dir;
  int status = -1;
  nlohmann::json c;
};

std::string& ComparisonDir() {
  static std::string dir;
  return dir;
}

const Comparison& RunComparison() {
  static Comparison cmp = [] {
    Comparison r;
    char tmpl[] = "/tmp/halemu-compare-ct-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) return r;
    r.dir = tmpl;
    ComparisonDir() = r.dir;
    // the scenario on both engines, same seed and firmware, 2 perturbed runs each. The
    // firmware's wall-clock monitors (100 ms SYNC timeout, 1 s watchdog) are widened as in
    // emulator.clinical_trial_userspace: on a loaded 2-core host a stalled emulator is not a
    // lost one (those monitors have their own tests); lockstep keeps every run deterministic,
    // so the verdicts are the same. Up to 8 restarts of a run that is still cut short.
    const std::string cmd = std::string("'") + HALEMU_EXE +
                            "' compare '" HALEMU_WORLDS_DIR
                            "/clinical-trial.yaml' --runs 2 --jobs 2 --retries 8 "
                            "--run-arg=--firmware-sync-timeout-ms=2000 "
                            "--run-arg=--firmware-arg=--watchdog-ms=5000 --firmware '" +
                            HALEMU_FIRMWARE + "' --out '" + r.dir + "' --no-progress > '" + r.dir +
                            "/out.txt' 2>&1";
    r.status = std::system(cmd.c_str());
    std::ifstream in(r.dir + "/comparison.json");
    std::stringstream text;
    text << in.rdbuf();
    r.c = nlohmann::json::parse(text.str(), nullptr, false);  // discarded (not JSON): a failure below
    return r;
  }();
  return cmp;
}

// The comparison's folder holds 10 whole runs (~330 MB): removed when every test of this
// process passed, kept (and named) for a look when one failed.
class RemoveTheRunsOnSuccess : public ::testing::Environment {
 public:
  void TearDown() override {
    const std::string& dir = RunComparisonDir();
    if (dir.empty()) return;
    if (::testing::UnitTest::GetInstance()->Passed()) {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    } else {
      std::cerr << "CrossEngineClinicalTrial: the runs are kept in " << dir << "\n";
    }
  }

 private:
  static const std::string& RunComparisonDir() { return ComparisonDir(); }
};

[[maybe_unused]] ::testing::Environment* const kCleanUp =
    ::testing::AddGlobalTestEnvironment(new RemoveTheRunsOnSuccess);

TEST(CrossEngineClinicalTrial, ConsistentWithinTheDefaultTolerances) {
  const Comparison& r = RunComparison();
  ASSERT_FALSE(r.dir.empty());
  ASSERT_TRUE(WIFEXITED(r.status));
  // every run completed and the comparison is consistent (exit 0)
  EXPECT_TRUE(r.c["complete"].get<bool>());
  std::string reasons;
  for (const auto& x : r.c["reasons"]) reasons += "\n  " + x.get<std::string>();
  EXPECT_EQ(WEXITSTATUS(r.status), 0) << r.c["result"].get<std::string>() << reasons;
  EXPECT_EQ(r.c["result"].get<std::string>(), "consistent") << reasons;
}

// Issue 5's second half: every run of both engines (nominal, perturbed, h/2) passes.
TEST(CrossEngineClinicalTrial, BothEnginesPassEveryVerdict) {
  const Comparison& r = RunComparison();
  ASSERT_FALSE(r.dir.empty());
  for (const auto& run : r.c["runs"]) {
    std::string failures;
    for (const auto& f : run["failures"]) failures += "\n  " + f.get<std::string>();
    EXPECT_TRUE(run["pass"].get<bool>()) << run["id"].get<std::string>() << failures;
  }
}

}  // namespace
