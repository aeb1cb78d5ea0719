// SPDX-License-Identifier: MIT
// `halemu population FILE --n N [--seed S] [--jobs J] [--out DIR] [--shard [i/n]] [--list]
// [--slurm ...]`, `halemu population merge`, `halemu population status`: a population of
// wearers (docs/patient.md, "A population"; on a cluster docs/cluster.md).
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "halemu/emu/app/population.hpp"
#include "halemu/emu/app/run.hpp"
#include "output_mode.hpp"

namespace halemu::emu::cli {

void AddPopulationCommand(CLI::App& app, CliContext& ctx) {
  struct Args {
    PopulationOptions opt;
    bool no_progress = false;
    std::string keep = "all";
    std::string shard;
    OutputMode output;
  };
  auto args = std::make_shared<Args>();
  PopulationOptions& opt = args->opt;
  CLI::App* c = app.add_subcommand(
      "population", "sample N wearers from a population file, fit, run and report each");
  c->add_option("population", opt.path, "population file (worlds/populations/*.yaml)");
  c->add_option("--n", opt.n, "wearers to sample")->check(CLI::Range(1, 100000))->capture_default_str();
  c->add_option("--seed", opt.seed, "sampling seed (and every run's seed)")->capture_default_str();
  AddJobsOption(c, &opt.jobs);
  c->add_option("--out", opt.out_dir,
                "output folder (default populations/<name>); {shard} is replaced by the shard's "
                "index");
  CLI::Option* shard_opt =
      c->add_option("--shard", args->shard,
                    "run shard i of n of the wearers (i/n: those whose index % n is i-1; every "
                    "shard samples the whole population); a bare --shard in a Slurm array task "
                    "takes the task's (default: every wearer, 1/1)")
          ->expected(0, 1);
  c->add_flag("--list", opt.list,
              "write the (shard's) wearers' scenarios and print one line per wearer with his "
              "exact replay command; run nothing");
  AddSlurmOptions(c, &opt.slurm, "(shards; at most --n)");
  c->add_option("--firmware", opt.firmware_path,
                 "hal-firmware executable for every run (default: halemu run's, $HALEMU_FIRMWARE "
                 "else the build tree's)");
  c->add_flag("--no-progress", args->no_progress, "no progress lines on stderr");
  c->add_flag("--resume", opt.resume,
              "skip the wearers whose run is complete (summary.json in place): rerun a crashed "
              "or preempted population");
  c->add_option("--keep", args->keep,
                "what stays of each wearer's run besides summary.json: all | failing | none")
      ->check(CLI::IsMember({"all", "failing", "none"}))
      ->capture_default_str();
  AddOutputFlags(c, &args->output);
  // halemu population merge --out DIR [SHARD_DIR...]: the shards' tables as one
  struct MergeArgs {
    std::string out;
    std::vector<std::string> dirs;
    int64_t seed = -1;
  };
  auto merge_args = std::make_shared<MergeArgs>();
  CLI::App* merge =
      c->add_subcommand("merge", "collect the shards' tables (--shard i/n) into one population");
  merge->add_option("--out", merge_args->out, "output folder of the merged table")->required();
  merge->add_option("shards", merge_args->dirs,
                    "the shards' output folders (population.json in each; none: those --out's "
                    "slurm.json names)");
  merge->add_option("--seed", merge_args->seed,
                    "the sampling seed, needed only when no shard has a table (default: the "
                    "tables')")
      ->check(CLI::NonNegativeNumber);
  merge->callback([merge_args, &ctx] {
    ctx.exit_code = MergePopulations(merge_args->out, merge_args->dirs, merge_args->seed);
  });
  // halemu population status DIR: done / running / failed / missing per shard
  struct StatusArgs {
    std::string dir;
    bool files_only = false;
  };
  auto status_args = std::make_shared<StatusArgs>();
  CLI::App* status = c->add_subcommand(
      "status", "the shards of a population folder: done / running / failed / missing");
  status->add_option("dir", status_args->dir, "the population's --out folder")->required();
  status->add_flag("--no-scheduler", status_args->files_only,
                   "from the files only (no squeue / sacct / scontrol)");
  status->callback([status_args, &ctx] {
    ctx.exit_code = PopulationStatus(status_args->dir, !status_args->files_only);
  });
  c->callback([args, c, merge, status, shard_opt, &ctx] {
    if (merge->parsed() || status->parsed()) return;
    if (args->opt.path.empty()) {
      std::fprintf(stderr, "halemu population: a population file is required\n%s",
                   c->help().c_str());
      ctx.exit_code = kExitBadInput;
      return;
    }
    PopulationOptions o = args->opt;
    o.self_path = ctx.self_path;
    o.progress = !args->no_progress && !args->output.Silent();
    std::string error;
    const bool given = shard_opt->count() > 0;
    if (given && !batch::ResolveShard(args->shard, !args->shard.empty(),
                                      batch::SystemEnvironment(), &o.shard, &error)) {
      std::fprintf(stderr, "halemu population: %s\n", error.c_str());
      ctx.exit_code = kExitBadInput;
      return;
    }
    if ((o.slurm.submit || o.slurm.dry_run) && (given || o.list)) {
      std::fprintf(stderr,
                   "halemu population: --slurm makes the shards itself: no --shard / --list\n");
      ctx.exit_code = kExitBadInput;
      return;
    }
    batch::ParseKeep(args->keep, &o.keep, &error);
    std::string dir;
    o.out_dir_result = &dir;
    {
      const SilenceStdout silence(args->output.Silent());
      ctx.exit_code = RunPopulation(o);
    }
    if (!args->output.json) return;
    // --json: the folder and the pass figures, as population.json has them
    json::Json m = {
        {"command", "population"}, {"exit_code", ctx.exit_code}, {"out_dir", PathOrNull(dir)}};
    const std::string file = dir + "/population.json";
    std::string read_error;
    json::Json from = json::Json::object();
    if (!dir.empty() && access(file.c_str(), R_OK) == 0) {
      from = JsonMembersOf(file,
                           {"population", "shard", "n", "sampled", "passed", "pass_rate",
                            "missing", "interrupted", "pass"},
                           false, &read_error);
    }
    m["population_json"] = from.empty() ? json::Json(nullptr) : json::Json(file);
    if (from.empty()) m["pass"] = false;
    m.update(from);
    PrintJsonObject(m);
  });
}

}  // namespace halemu::emu::cli
