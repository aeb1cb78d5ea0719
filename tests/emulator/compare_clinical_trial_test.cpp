// SPDX-License-Identifier: MIT
// Issue 5's cross-engine test: the clinical-trial scenario (worlds/clinical-trial.yaml) run
// by `halemu compare` on Bullet and ODE with the real firmware, two perturbed repetitions
// each plus the dt/2 runs, is consistent within the default tolerances
// (worlds/compare/tolerances.yaml), and both engines pass all its verdicts.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <string>

namespace {

TEST(CrossEngineClinicalTrial, ConsistentWithinTheDefaultTolerancesAndBothEnginesPass) {
  char tmpl[] = "/tmp/halemu-compare-ct-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  // GIVEN the scenario on both engines, same seed and firmware, 2 perturbed runs each (up to
  // 8 restarts of a run whose firmware a loaded host stalled past its 100 ms wall-clock SYNC
  // timeout: lockstep runs are deterministic, a restart reproduces the run)
  const std::string cmd = std::string("'") + HALEMU_EXE +
                          "' compare '" HALEMU_WORLDS_DIR
                          "/clinical-trial.yaml' --runs 2 --jobs 2 --retries 8 --firmware '" +
                          HALEMU_FIRMWARE + "' --out '" + dir + "' --no-progress > '" + dir +
                          "/out.txt' 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  const YAML::Node c = YAML::LoadFile(dir + "/comparison.json");
  // THEN every run completed and the comparison is consistent (exit 0)
  EXPECT_TRUE(c["complete"].as<bool>());
  std::string reasons;
  for (const auto& r : c["reasons"]) reasons += "\n  " + r.as<std::string>();
  EXPECT_EQ(WEXITSTATUS(status), 0) << c["result"].as<std::string>() << reasons;
  EXPECT_EQ(c["result"].as<std::string>(), "consistent") << reasons;
  // AND both engines pass every verdict in every run
  for (const auto& run : c["runs"]) {
    std::string failures;
    for (const auto& f : run["failures"]) failures += "\n  " + f.as<std::string>();
    EXPECT_TRUE(run["pass"].as<bool>()) << run["id"].as<std::string>() << failures;
  }
  if (!HasFailure()) (void)std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
