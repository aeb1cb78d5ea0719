// SPDX-License-Identifier: MIT
// `halemu compare SCENARIO ...`: the scenario on two physics engines, compared against
// stated tolerances (docs/engines.md).
#include <unistd.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "output_mode.hpp"
#include "halemu/emu/compare/runner.hpp"

namespace halemu::emu::cli {

void AddCompareCommand(CLI::App& app, CliContext& ctx) {
  // The options live as long as the app: the callback runs after parsing.
  struct Args {
    compare::CompareOptions opt;
    std::string backends = "bullet,ode";
    uint64_t seed = 0;
    bool no_progress = false;
    OutputMode output;
  };
  auto args = std::make_shared<Args>();
  compare::CompareOptions& opt = args->opt;

  CLI::App* cmd = app.add_subcommand(
      "compare", "run a scenario on two or three physics engines and compare them against tolerances");
  cmd->add_option("scenario", opt.scenario_path, "scenario file (worlds/*.yaml)")->required();
  cmd->add_option("--backends", args->backends, "the engines, comma-separated: two, or three (the third referees a disagreement "
                  "of two; bullet, ode, mujoco)")
      ->capture_default_str();
  cmd->add_option("--runs", opt.runs, "perturbed repetitions per engine (besides the nominal run)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  CLI::Option* seed_opt =
      cmd->add_option("--seed", args->seed, "seed of every run (default: the scenario's)");
  cmd->add_option("--out", opt.out_dir, "output folder (default runs/compare-<scenario name>)");
  AddJobsOption(cmd, &opt.jobs);
  cmd->add_option("--retries", opt.retries,
                  "restarts of a run whose firmware was lost mid-run (deterministic runs: a "
                  "retry reproduces it)")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  cmd->add_option("--tolerances", opt.tolerances_path,
                  "tolerance file applied over the default one and the scenario's compare: "
                  "section (default: none)");
  cmd->add_option("--run-arg", opt.run_args,
                  "one more argument for every halemu run (repeatable; use --run-arg=ARG; default: "
                  "none)")
      ->allow_extra_args(false);
  cmd->add_option("--firmware", opt.firmware_path,
                  "hal-firmware executable (default $HALEMU_FIRMWARE, else the build tree's)");
  cmd->add_flag("--no-progress", args->no_progress, "no line per finished run on stderr");
  AddOutputFlags(cmd, &args->output);

  cmd->callback([args, seed_opt, &ctx] {
    compare::CompareOptions o = args->opt;
    o.self_path = ctx.self_path;
    o.has_seed = seed_opt->count() > 0;
    o.seed = args->seed;
    o.progress = !args->no_progress && !args->output.Silent();
    o.backends.clear();
    std::stringstream list(args->backends);
    for (std::string b; std::getline(list, b, ',');) o.backends.push_back(b);
    o.default_tolerances_path =
        compare::DefaultTolerancesPath(o.scenario_path, HALEMU_DEFAULT_TOLERANCES);
    std::string dir;
    o.out_dir_result = &dir;
    {
      const SilenceStdout silence(args->output.Silent());
      ctx.exit_code = compare::RunCompare(o);
    }
    if (!args->output.json) return;
    // --json: the folder, the result, the verdict agreement, as comparison.json has them
    json::Json m = {
        {"command", "compare"}, {"exit_code", ctx.exit_code}, {"out_dir", PathOrNull(dir)}};
    const std::string file = dir + "/comparison.json";
    std::string error;
    json::Json from = json::Json::object();
    if (!dir.empty() && access(file.c_str(), R_OK) == 0) {
      from = JsonMembersOf(file,
                           {"scenario", "backends", "result", "complete", "consistent",
                            "verdicts_agree", "verdicts", "pairs", "referee", "reasons",
                            "command_line"},
                           false, &error);
    }
    m["comparison"] = from.empty() ? json::Json(nullptr) : json::Json(file);
    const std::string report = dir + "/report.html";
    m["report"] = PathOrNull(!dir.empty() && access(report.c_str(), R_OK) == 0 ? report : "");
    m["pass"] = ctx.exit_code == 0;
    m.update(from);
    if (!error.empty()) m["error"] = error;
    PrintJsonObject(m);
  });
}

}  // namespace halemu::emu::cli
