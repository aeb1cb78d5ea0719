// SPDX-License-Identifier: MIT
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <string>
#include <thread>

/// The `halemu` command line is one CLI11 app with a subcommand per job. Each subcommand
/// lives in its own cli_<name>.cpp and is registered by an Add<Name>Command function that
/// main() calls; the subcommand stores its exit code in the shared CliContext when it runs.
namespace halemu::emu {
struct CampaignSlurmOptions;
}  // namespace halemu::emu

namespace halemu::emu::cli {

/// What every subcommand may read and must write.
struct CliContext {
  std::string self_path;  ///< the halemu executable (/proc/self/exe)
  int exit_code = 0;      ///< set by the subcommand that ran
};

/// `halemu run SCENARIO ...` (docs/running.md).
void AddRunCommand(CLI::App& app, CliContext& ctx);

/// `halemu compare SCENARIO ...` (docs/engines.md).
void AddCompareCommand(CLI::App& app, CliContext& ctx);
/// `halemu view DIR ...` (docs/report.md): a finished run in the monitor page.
void AddViewCommand(CLI::App& app, CliContext& ctx);
/// `halemu bench [SCENARIO] ...` (docs/performance.md).
void AddBenchCommand(CLI::App& app, CliContext& ctx);
/// `halemu campaign CAMPAIGN.yaml ...` (docs/faults.md, "Campaigns").
void AddCampaignCommand(CLI::App& app, CliContext& ctx);
/// `halemu export mcap RUN_DIR ...` (docs/tools.md).
void AddExportCommand(CLI::App& app, CliContext& ctx);
/// `halemu population POPULATION.yaml --n N ...` (docs/patient.md, "A population").
void AddPopulationCommand(CLI::App& app, CliContext& ctx);

/// `--slurm`, `--slurm-dry-run`, `--partition`, `--time`, `--array-max`, `--cpus-per-task`,
/// `--sbatch-arg`, `--slurm-setup`, `--slurm-halemu` on `c` (docs/cluster.md), the same for
/// campaign and population; `array_max_bound` ends --array-max's help, e.g. "(shards)".
void AddSlurmOptions(CLI::App* c, CampaignSlurmOptions* slurm, const char* array_max_bound);

/// `--jobs,-j N` on `c`, the same on compare, campaign and population: runs at once, 1..256,
/// default the number of CPUs (set into *jobs, so --help shows it).
template <typename T>
void AddJobsOption(CLI::App* c, T* jobs) {
  *jobs = static_cast<T>(std::max(1U, std::thread::hardware_concurrency()));
  c->add_option("--jobs,-j", *jobs, "runs at once (default: the number of CPUs)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
}

}  // namespace halemu::emu::cli
