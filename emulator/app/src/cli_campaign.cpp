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
#include "halemu/emu/log.hpp"

namespace halemu::emu::cli {

void AddSlurmOptions(CLI::App* c, CampaignSlurmOptions* slurm, const char* array_max_bound) {
  CampaignSlurmOptions& sl = *slurm;
  c->add_flag("--slurm", sl.submit,
              "write a Slurm job array (a task per shard) and its merge job into --out and "
              "submit both with sbatch (docs/cluster.md)");
  c->add_flag("--slurm-dry-run", sl.dry_run, "like --slurm, but only write the scripts");
  c->add_option("--partition", sl.partition, "--slurm: the partition (default: the cluster's)");
  c->add_option("--time", sl.time,
                "--slurm: time limit of each array task, e.g. 30, 2:00:00 (default: the "
                "partition's)");
  c->add_option("--array-max", sl.array_max,
                std::string("--slurm: at most this many array tasks ") + array_max_bound)
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  c->add_option("--cpus-per-task", sl.cpus_per_task, "--slurm: runs in parallel in each task")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  c->add_option("--sbatch-arg", sl.sbatch_args,
                "--slurm: one more #SBATCH option, e.g. --sbatch-arg=--account=lab (repeatable; "
                "default: none)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  c->add_option("--slurm-setup", sl.setup,
                "--slurm: a shell line the tasks run first, e.g. 'module load halemu' "
                "(repeatable; default: none)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  c->add_option("--slurm-halemu", sl.halemu,
                "--slurm: the halemu the tasks run (default: this one's absolute path)");
}

void AddCampaignCommand(CLI::App& app, CliContext& ctx) {
  struct Args {
    CampaignOptions opt;
    std::string shard;
    std::string keep = "all";
    bool no_progress = false;
    OutputMode output;
  };
  auto args = std::make_shared<Args>();
  CampaignOptions& opt = args->opt;
  CLI::App* c = app.add_subcommand("campaign", "run a fault-injection campaign (a matrix of runs)");
  c->add_option("campaign", opt.campaign_path, "campaign file (worlds/campaigns/*.yaml)");
  AddJobsOption(c, &opt.jobs);
  CLI::Option* shard_opt =
      c->add_option("--shard", args->shard,
                    "run shard i of n of the matrix (i/n); a bare --shard in a Slurm array task "
                    "takes the task's (SLURM_ARRAY_TASK_ID etc.; default: the whole matrix, 1/1)")
          ->expected(0, 1);
  c->add_option("--out", opt.out_dir,
                "output folder (default campaigns/<name>); {shard} is replaced by the shard's "
                "index");
  c->add_flag("--resume", opt.resume,
              "skip the runs already complete (summary.json in place): rerun a crashed or "
              "preempted campaign");
  c->add_flag("--list", opt.list,
              "print the (shard's) runs, one line each with its exact replay command; run nothing");
  c->add_option("--keep", args->keep,
                "what stays of each run besides summary.json: all | failing (trace, logs and "
                "report of the failing runs) | none")
      ->check(CLI::IsMember({"all", "failing", "none"}))
      ->capture_default_str();
  AddSlurmOptions(c, &opt.slurm, "(shards)");
  c->add_option("--firmware", opt.firmware_path, "hal-firmware executable for every run (default: halemu run's, $HALEMU_FIRMWARE "
                 "else the build tree's)");
  c->add_flag("--no-progress", args->no_progress, "no progress lines on stderr");
  AddOutputFlags(c, &args->output);
  // halemu campaign merge --out DIR SHARD_DIR...: the shards' tables as one
  struct MergeArgs {
    std::string out;
    std::vector<std::string> dirs;
    OutputMode output;
  };
  auto merge_args = std::make_shared<MergeArgs>();
  CLI::App* merge = c->add_subcommand("merge", "merge the tables of campaign shards (--shard i/n)");
  merge->add_option("--out", merge_args->out, "output folder of the merged table")->required();
  merge->add_option("shards", merge_args->dirs,
                    "the shards' output folders (campaign.json in each; none: those --out's "
                    "slurm.json names)");
  AddLogFlags(merge, &merge_args->output);
  merge->callback(
      [merge_args, &ctx] { ctx.exit_code = MergeCampaigns(merge_args->out, merge_args->dirs); });
  // halemu campaign status DIR: done / running / failed / missing per shard
  struct StatusArgs {
    std::string dir;
    bool files_only = false;
    OutputMode output;
  };
  auto status_args = std::make_shared<StatusArgs>();
  CLI::App* status = c->add_subcommand(
      "status", "the shards of a campaign folder: done / running / failed / missing");
  status->add_option("dir", status_args->dir, "the campaign's --out folder")->required();
  status->add_flag("--no-scheduler", status_args->files_only,
                   "from the files only (no squeue / sacct / scontrol)");
  AddLogFlags(status, &status_args->output);
  status->callback([status_args, &ctx] {
    ctx.exit_code = CampaignStatus(status_args->dir, !status_args->files_only);
  });
  c->callback([args, c, merge, status, shard_opt, &ctx] {
    if (merge->parsed() || status->parsed()) return;
    if (args->opt.campaign_path.empty()) {
      log::Error("halemu campaign: a campaign file is required\n" + c->help());
      ctx.exit_code = kExitBadInput;
      return;
    }
    CampaignOptions o = args->opt;
    o.self_path = ctx.self_path;
    o.progress = !args->no_progress && !args->output.Silent();
    std::string error;
    batch::Shard shard;
    const bool given = shard_opt->count() > 0;
    if (given && !batch::ResolveShard(args->shard, !args->shard.empty(),
                                      batch::SystemEnvironment(), &shard, &error)) {
      log::Error("halemu campaign: " + error);
      ctx.exit_code = kExitBadInput;
      return;
    }
    o.shard_index = shard.index;
    o.shard_count = shard.count;
    batch::ParseKeep(args->keep, &o.keep, &error);
    if ((o.slurm.submit || o.slurm.dry_run) && (given || o.list)) {
      log::Error("halemu campaign: --slurm makes the shards itself: no --shard / --list");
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
    json::Json m = {
        {"command", "campaign"}, {"exit_code", ctx.exit_code}, {"out_dir", PathOrNull(dir)}};
    const std::string file = dir + "/campaign.json";
    std::string read_error;
    json::Json from = json::Json::object();
    if (!dir.empty() && access(file.c_str(), R_OK) == 0) {
      from = JsonMembersOf(file,
                           {"name", "shard", "matrix_runs", "runs", "completed", "failed",
                            "interrupted", "pass", "by_fault", "by_trigger"},
                           true, &read_error);
    }
    m["campaign"] = from.empty() ? json::Json(nullptr) : json::Json(file);
    m["campaign_csv"] = from.empty() ? json::Json(nullptr) : json::Json(dir + "/campaign.csv");
    const std::string report = dir + "/report.html";
    m["report"] = PathOrNull(!dir.empty() && access(report.c_str(), R_OK) == 0 ? report : "");
    if (from.empty()) m["pass"] = false;
    m.update(from);
    if (!read_error.empty()) m["error"] = read_error;
    PrintJsonObject(m);
  });
}

}  // namespace halemu::emu::cli
