// SPDX-License-Identifier: MIT
// Campaigns: the matrix expansion (counted by hand), sharding (every run in exactly one
// shard, the union the whole matrix), the quantiles of the report, strict campaign files.
#include "halemu/emu/app/campaign.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace halemu::emu {
namespace {

const std::string kDir = HALEMU_WORLDS_DIR;

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseCampaign(yaml, kDir + "/campaigns/test.yaml");
  } catch (const CampaignError& e) {
    return e.what();
  }
  return "";
}

constexpr char kMatrix[] =
    "name: m\n"
    "scenarios: [../faults/seated.yaml, ../stand-to-sit.yaml]\n"
    "seeds: [1, 2, 3]\n"
    "nominal: true\n"
    "triggers: [{at_s: 1}, {on_phase: 1, after_s: 0.4}]\n"
    "faults:\n"
    "  - {id: S2, target: [knee_l, hip_r], offset_deg: [5, 15, 30]}\n"  // 6 combinations
    "  - {id: A4, mode: direction, target: knee_l, at_s: 0}\n"          // own trigger
    "pairs:\n"
    "  - [{id: S1, target: knee_l}, {id: B2, target: [shoe_l, shoe_r]}]\n";  // 2 combinations

TEST(Campaign, TheMatrixHasEveryCombinationOnce) {
  const Campaign c = ParseCampaign(kMatrix, kDir + "/campaigns/test.yaml");
  const auto runs = ExpandCampaign(c);
  // per scenario and seed: nominal 1 + S2 6 x 2 triggers + A4 1 (own) + pair 2 x 2 triggers
  const size_t per = 1 + 6 * 2 + 1 + 2 * 2;
  ASSERT_EQ(runs.size(), 2 * 3 * per);
  std::set<std::string> distinct;
  for (size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].index, static_cast<int>(i));
    std::string key = runs[i].scenario + "|" + std::to_string(runs[i].seed);
    for (const auto& f : runs[i].faults) key += "|" + f;
    distinct.insert(key);
  }
  EXPECT_EQ(distinct.size(), runs.size());
  // the first runs: nominal, then S2 knee_l 5 deg at each trigger
  EXPECT_TRUE(runs[0].faults.empty());
  ASSERT_EQ(runs[1].faults.size(), 1U);
  EXPECT_EQ(runs[1].faults[0], "id=S2,target=knee_l,offset_deg=5,at_s=1");
  EXPECT_EQ(runs[2].faults[0], "id=S2,target=knee_l,offset_deg=5,on_phase=1,after_s=0.4");
  EXPECT_EQ(runs[3].faults[0], "id=S2,target=knee_l,offset_deg=15,at_s=1");
  // the own-trigger entry is not multiplied; a pair carries both faults, one trigger
  EXPECT_EQ(runs[13].faults[0], "id=A4,mode=direction,target=knee_l,at_s=0");
  EXPECT_EQ(runs[13].trigger, "(own)");
  ASSERT_EQ(runs[14].faults.size(), 2U);
  EXPECT_EQ(runs[14].faults[1], "id=B2,target=shoe_l,at_s=1");
  EXPECT_EQ(runs[14].id, "r0014");
}

TEST(Campaign, AnEntryCanRunInItsOwnScenarios) {
  const Campaign c = ParseCampaign(
      "scenarios: [../faults/seated.yaml]\nseeds: [1, 2]\nnominal: true\nfaults:\n"
      "  - {id: S2, target: knee_l}\n"
      "  - {id: S9, mode: bias, scenarios: [../faults/seated-long.yaml]}\n",
      kDir + "/campaigns/test.yaml");
  const auto runs = ExpandCampaign(c);
  // seated: nominal + S2 per seed; seated-long: S9 per seed
  ASSERT_EQ(runs.size(), 2U * 2U + 2U);
  for (const auto& r : runs) {
    const bool s9 = !r.faults.empty() && r.faults[0].find("S9") != std::string::npos;
    EXPECT_EQ(s9, r.scenario.find("seated-long.yaml") != std::string::npos) << r.id;
    if (s9) {
      EXPECT_EQ(r.faults[0].find("scenarios"), std::string::npos);
    }
  }
}

TEST(Campaign, AScenarioCanHaveItsOwnTriggerPhases) {
  // seated: at 1 s; the rise world: in phase 1 and phase 2
  const Campaign c = ParseCampaign(
      "scenarios:\n  - ../faults/seated.yaml\n"
      "  - {file: ../sit-to-stand.yaml, triggers: [{on_phase: 1, after_s: 0.4}, {on_phase: 2}]}\n"
      "triggers: [{at_s: 1}]\nfaults:\n  - {id: W3}\n",
      kDir + "/campaigns/test.yaml");
  const auto runs = ExpandCampaign(c);
  ASSERT_EQ(runs.size(), 3U);
  EXPECT_EQ(runs[0].faults[0], "id=W3,at_s=1");
  EXPECT_EQ(runs[1].faults[0], "id=W3,on_phase=1,after_s=0.4");
  EXPECT_EQ(runs[2].faults[0], "id=W3,on_phase=2");
  EXPECT_NE(runs[2].scenario.find("sit-to-stand.yaml"), std::string::npos);
}

TEST(Campaign, ShardsPartitionTheMatrix) {
  const auto runs = ExpandCampaign(ParseCampaign(kMatrix, kDir + "/campaigns/test.yaml"));
  for (int n : {1, 2, 3, 7, 200}) {
    std::vector<int> seen(runs.size(), 0);
    size_t total = 0;
    for (int i = 1; i <= n; ++i) {
      const auto shard = SelectShard(runs, i, n);
      // sizes differ by at most one: floor or ceil of runs / n
      EXPECT_LE(shard.size(), (runs.size() + static_cast<size_t>(n) - 1) / static_cast<size_t>(n));
      EXPECT_GE(shard.size(), runs.size() / static_cast<size_t>(n));
      for (const auto& r : shard) ++seen[static_cast<size_t>(r.index)];
      total += shard.size();
    }
    EXPECT_EQ(total, runs.size());
    for (int s : seen) EXPECT_EQ(s, 1);
  }
  int i = 0, n = 0;
  std::string error;
  EXPECT_TRUE(ParseShard("2/4", &i, &n, &error));
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 4);
  EXPECT_FALSE(ParseShard("5/4", &i, &n, &error));
  EXPECT_FALSE(ParseShard("0/4", &i, &n, &error));
  EXPECT_FALSE(ParseShard("2-4", &i, &n, &error));
  EXPECT_FALSE(ParseShard("2/4x", &i, &n, &error));
}

TEST(Campaign, QuantilesInterpolateBetweenOrderStatistics) {
  const std::vector<double> v{4.0, 1.0, 3.0, 2.0, NAN};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);  // NaN ignored: median of 1..4
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.99), 1.0 + 0.99 * 3.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

TEST(Campaign, BadCampaignFilesNameTheKey) {
  EXPECT_NE(ErrorOf("scenarios: [../faults/seated.yaml]\nfault: []\n").find("fault: unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf("scenarios: [nope.yaml]\nnominal: true\n").find("does not exist"),
            std::string::npos);
  EXPECT_NE(ErrorOf("scenarios: [../faults/seated.yaml]\n").find("nothing to run"),
            std::string::npos);
  EXPECT_NE(ErrorOf("scenarios: [../faults/seated.yaml]\nnominal: true\nrun_args: [--seed, 2]\n")
                .find("set by the campaign"),
            std::string::npos);
  EXPECT_NE(ErrorOf("scenarios: [../faults/seated.yaml]\nnominal: true\ntriggers: [{when: 1}]\n")
                .find("not a trigger key"),
            std::string::npos);
  EXPECT_NE(ErrorOf("scenarios: [../faults/seated.yaml]\npairs: [[{id: S1}]]\n").find("two fault"),
            std::string::npos);
}

// A summary.json as halemu run writes it (the fields JudgeRun reads): a hold mid-descent
// that kept him safe and standing, so only the scenario's seated_at_end failed.
constexpr char kHeldSummary[] =
    "{\"pass\": false, \"verdicts\": ["
    "{\"name\": \"seated_at_end\", \"pass\": false},"
    "{\"name\": \"no_fall\", \"pass\": true},"
    "{\"name\": \"no_automatic_resume\", \"pass\": true}],"
    "\"failures\": [\"verdict seated_at_end failed\"]}";

TEST(Campaign, AFaultRunIsNotJudgedByNominalOnlyVerdictsButShowsThem) {
  const std::vector<std::string> nominal_only{"seated_at_end"};
  // a fault run: judged by the safety verdicts, seated_at_end shown as not judged
  const RunJudgement fault = JudgeRun(kHeldSummary, 1, true, nominal_only);
  EXPECT_TRUE(fault.pass);
  EXPECT_EQ(fault.failed, "");
  EXPECT_EQ(fault.not_judged, "seated_at_end: fail");
  // the same summary for a nominal run, or without the list: it fails
  EXPECT_FALSE(JudgeRun(kHeldSummary, 1, false, nominal_only).pass);
  EXPECT_FALSE(JudgeRun(kHeldSummary, 1, true, {}).pass);
  // a safety verdict failing still fails the fault run
  std::string fell = kHeldSummary;
  const std::string passed = "\"no_fall\", \"pass\": true";
  fell.replace(fell.find(passed), passed.size(), "\"no_fall\", \"pass\": false");
  const RunJudgement j = JudgeRun(fell, 1, true, nominal_only);
  EXPECT_FALSE(j.pass);
  EXPECT_EQ(j.failed, "no_fall");
  // a failure that is not a verdict (the firmware died: exit 1 with a failure line) too
  std::string died = kHeldSummary;
  died.replace(died.find("]}"), 2, ", \"firmware exited with status 1\"]}");
  EXPECT_FALSE(JudgeRun(died, 1, true, nominal_only).pass);
}

TEST(Campaign, OnlyNominalVerdictsMayBeLeftUnjudged) {
  EXPECT_NE(ErrorOf("scenarios: [../faults/seated.yaml]\nnominal: true\n"
                    "nominal_only_verdicts: [no_fall]\n")
                .find("not a nominal-only verdict"),
            std::string::npos);
  const Campaign c = ParseCampaign(
      "scenarios: [../faults/seated.yaml]\nnominal: true\nnominal_only_verdicts: [seated_at_end]\n",
      kDir + "/campaigns/test.yaml");
  EXPECT_EQ(c.nominal_only_verdicts, std::vector<std::string>{"seated_at_end"});
}

TEST(Campaign, TheShippedCampaignsExpand) {
  for (const char* name : {"bench.yaml", "catalogue.yaml", "ci.yaml", "phases.yaml", "phases-quick.yaml"}) {
    const Campaign c = LoadCampaign(kDir + "/campaigns/" + name);
    EXPECT_FALSE(ExpandCampaign(c).empty()) << name;
  }
}

}  // namespace
}  // namespace halemu::emu
