// SPDX-License-Identifier: MIT
// `halemu campaign CAMPAIGN.yaml ...`: a fault-injection matrix of isolated runs
// (docs/faults.md, "Campaigns").
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "output_mode.hpp"
#include "halemu/emu/app/campaign.hpp"
#include "halemu/emu/app/run.hpp"

namespace halemu::emu::cli {

void AddCampaignCommand(CLI::App& app, CliContext& ctx) {
  struct Args {
    CampaignOptions opt;
    std::string shard = "1/1";
    bool no_progress = false;
    OutputMode output;
  };
  auto args = std::make_shared<Args>();
  CampaignOptions& opt = args->opt;
  CLI::App* c = app.add_subcommand("campaign", "run a fault-injection campaign (a matrix of runs)");
  c->add_option("campaign", opt.campaign_path, "campaign file (worlds/campaigns/*.yaml)");
  c->add_option("--jobs,-j", opt.jobs, "runs in parallel")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  c->add_option("--shard", args->shard, "run shard i of n of the matrix (i/n)")
      ->capture_default_str();
  c->add_option("--out", opt.out_dir, "output folder (default campaigns/<name>)");
  c->add_option("--firmware", opt.firmware_path, "hal-firmware executable for every run (default: halemu run's, $HALEMU_FIRMWARE "
                 "else the build tree's)");
  c->add_flag("--no-progress", args->no_progress, "no progress lines on stderr");
  AddOutputFlags(c, &args->output);
  // halemu campaign merge --out DIR SHARD_DIR...: the shards' tables as one
  struct MergeArgs {
    std::string out;
    std::vector<std::string> dirs;
  };
  auto merge_args = std::make_shared<MergeArgs>();
  CLI::App* merge = c->add_subcommand("merge", "merge the tables of campaign shards (--shard i/n)");
  merge->add_option("--out", merge_args->out, "output folder of the merged table")->required();
  merge->add_option("shards", merge_args->dirs, "the shards' output folders (campaign.json in each)")->required();
  merge->callback(
      [merge_args, &ctx] { ctx.exit_code = MergeCampaigns(merge_args->out, merge_args->dirs); });
  c->callback([args, c, merge, &ctx] {
    if (merge->parsed()) return;
    if (args->opt.campaign_path.empty()) {
      std::fprintf(stderr, "halemu campaign: a campaign file is required\n%s", c->help().c_str());
      ctx.exit_code = kExitBadInput;
      return;
    }
    CampaignOptions o = args->opt;
    o.self_path = ctx.self_path;
    o.progress = !args->no_progress && !args->output.Silent();
    std::string error;
    if (!ParseShard(args->shard, &o.shard_index, &o.shard_count, &error)) {
      std::fprintf(stderr, "halemu campaign: %s\n", error.c_str());
      ctx.exit_code = kExitBadInput;
      return;
    }
    std::string dir;
    o.out_dir_result = &dir;
    {
      const SilenceStdout silence(args->output.Silent());
      ctx.exit_code = RunCampaign(o);
    }
    if (!args->output.json) return;
    // --json: the folder, the pass rates, the failing runs, as campaign.json has them
    std::vector<std::string> m{"\"command\": \"campaign\"",
                               "\"exit_code\": " + std::to_string(ctx.exit_code),
                               "\"out_dir\": " + (dir.empty() ? "null" : JsonString(dir))};
    const std::string file = dir + "/campaign.json";
    std::string read_error;
    std::vector<std::string> from;
    if (!dir.empty() && access(file.c_str(), R_OK) == 0) {
      from = JsonMembersOf(file,
                           {"name", "shard", "matrix_runs", "runs", "completed", "failed",
                            "interrupted", "pass", "by_fault", "by_trigger"},
                           true, &read_error);
    }
    m.push_back("\"campaign\": " + (from.empty() ? "null" : JsonString(file)));
    m.push_back("\"campaign_csv\": " + (from.empty() ? "null" : JsonString(dir + "/campaign.csv")));
    const std::string report = dir + "/report.html";
    m.push_back("\"report\": " +
                (!dir.empty() && access(report.c_str(), R_OK) == 0 ? JsonString(report) : "null"));
    if (from.empty()) m.push_back("\"pass\": false");
    m.insert(m.end(), from.begin(), from.end());
    if (!read_error.empty()) m.push_back("\"error\": " + JsonString(read_error));
    PrintJsonObject(m);
  });
}

}  // namespace halemu::emu::cli
