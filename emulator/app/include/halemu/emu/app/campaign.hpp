// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "halemu/emu/app/batch.hpp"

/// `halemu campaign CAMPAIGN.yaml`: a matrix of fault runs (scenarios x faults x severities
/// x trigger phases x seeds, and pairs of faults) expanded into isolated `halemu run`
/// children, run in parallel, collected into campaign.csv / campaign.json (docs/faults.md,
/// "Campaigns"). The expansion and the sharding are pure functions (tested); RunCampaign
/// does the I/O.
namespace halemu::emu {

/// Bad campaign input: file, line, key and what is allowed.
class CampaignError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One fault entry of the matrix: key -> the values it takes (one value: fixed; several:
/// an axis of the matrix, e.g. severities), keys in file order.
struct CampaignFault {
  std::vector<std::pair<std::string, std::vector<std::string>>> keys;
  /// `scenarios:` of the entry: it runs only in these (absolute paths), instead of the
  /// campaign's; empty: in the campaign's.
  std::vector<std::string> only_scenarios;
  int line = 0;
};

/// A parsed campaign file.
struct Campaign {
  std::string name;
  std::string source;                  ///< the file
  std::vector<std::string> scenarios;  ///< absolute paths
  std::vector<uint64_t> seeds{1};
  std::vector<CampaignFault> faults;
  std::vector<std::vector<CampaignFault>> pairs;  ///< double faults (two entries each)
  /// Trigger forms applied to every fault entry without a trigger of its own (each a set of
  /// key=value trigger keys: at_s; on_phase + after_s; joint + below_deg / above_deg).
  std::vector<std::vector<std::pair<std::string, std::string>>> triggers;
  /// A scenario's own trigger forms (scenarios: [{file: F, triggers: [...]}]), instead of
  /// `triggers` (key: absolute path).
  std::map<std::string, std::vector<std::vector<std::pair<std::string, std::string>>>>
      scenario_triggers;
  bool nominal = false;               ///< also one fault-free run per scenario and seed
  std::vector<std::string> run_args;  ///< extra `halemu run` arguments for every run
  /// Verdicts that state the nominal scenario's expectation (e.g. seated_at_end) and by
  /// which a run with a fault is not judged: its reaction (docs/safety.md, a hold in phases
  /// 1-3) does not finish the transfer. Listed per row as not judged, never dropped silently
  std::vector<std::string> nominal_only_verdicts;
};

/// How one run is judged from its summary.json (docs/faults.md, "Campaigns").
struct RunJudgement {
  bool pass = false;       ///< every judged verdict passed, no other failure
  std::string failed;      ///< the judged verdicts that failed and other failures, "; "
  std::string not_judged;  ///< the nominal-only verdicts of a fault run: "name: pass|fail; ..."
};

/// Judges a run from its summary.json text and halemu's exit code. A run with a fault
/// (`fault_run`) is not judged by the verdicts named in `nominal_only` (the campaign's
/// nominal_only_verdicts), which are listed in not_judged with their outcome; a nominal run
/// is judged by everything. Throws YAML errors on unreadable text.
RunJudgement JudgeRun(const std::string& summary_text, int exit_code, bool fault_run,
                      const std::vector<std::string>& nominal_only);

/// One run of the matrix.
struct CampaignRun {
  int index = 0;         ///< position in the full (unsharded) matrix, from 0
  std::string id;        ///< "r0007"
  std::string scenario;  ///< absolute path
  uint64_t seed = 1;
  std::vector<std::string> faults;  ///< --fault arguments (key=value,...), empty: nominal
  std::string trigger;  ///< the trigger form as text ("at_s=1", "on_phase=1,after_s=0.4")
};

/// Parses a campaign file (YAML); throws CampaignError. Scenario paths are relative to it.
Campaign ParseCampaign(const std::string& yaml_text, const std::string& source_name);
Campaign LoadCampaign(const std::string& path);

/// Every run of the matrix in a fixed order: scenario, then seed, then the nominal run,
/// each fault entry's value combinations (keys' values varied last key fastest) x triggers,
/// then the pairs x triggers.
std::vector<CampaignRun> ExpandCampaign(const Campaign& campaign);

/// The batch runs (batch.hpp) of `runs`: `halemu run SCENARIO --seed S --bus userspace
/// --no-progress [--firmware F] RUN_ARGS... --fault F...` each, ids and indices as the
/// matrix has them; batch::ReplayCommand of one is its exact replay command.
std::vector<batch::BatchRun> CampaignBatch(const Campaign& campaign,
                                           const std::vector<CampaignRun>& runs,
                                           const std::string& firmware_path);

/// Shard `i` of `n` (1 <= i <= n): the runs whose index % n == i - 1. Every run is in
/// exactly one shard, and the shards' union in index order is the whole matrix.
std::vector<CampaignRun> SelectShard(const std::vector<CampaignRun>& runs, int i, int n);

/// Parses "i/n" (1 <= i <= n <= 10000); false with *error otherwise.
bool ParseShard(const std::string& text, int* i, int* n, std::string* error);

/// `halemu campaign FILE --slurm`: the job array's options (docs/cluster.md).
struct CampaignSlurmOptions {
  bool submit = false;    ///< --slurm: write the scripts and sbatch them
  bool dry_run = false;   ///< --slurm-dry-run: only write them
  std::string partition;  ///< --partition
  std::string time;       ///< --time, per array task (Slurm's formats: 30, 1:00:00, 1-0)
  int array_max = 1000;   ///< --array-max: at most this many array tasks (shards)
  int cpus_per_task = 1;  ///< --cpus-per-task: runs in parallel inside a task
  std::vector<std::string> sbatch_args;  ///< --sbatch-arg: more #SBATCH options
  std::vector<std::string> setup;        ///< --slurm-setup: shell lines before halemu
  std::string halemu;  ///< --slurm-halemu: the halemu the tasks run (default: this one)
};

/// Options of `halemu campaign`.
struct CampaignOptions {
  std::string campaign_path;
  int jobs = 1;         ///< parallel runs
  int shard_index = 1;  ///< this shard, 1..shard_count
  int shard_count = 1;
  /// The output folder ("" = campaigns/<name>); `{shard}` is replaced by the shard's index
  /// (batch::ExpandShardPattern), as each Slurm array task's folder is.
  std::string out_dir;
  std::string self_path;      ///< the halemu executable (children run it)
  std::string firmware_path;  ///< passed on as --firmware when set
  bool progress = true;
  bool resume = false;  ///< --resume: runs with summary.json in place are not run again
  bool list = false;    ///< --list: print the shard's runs and replay commands, run nothing
  batch::Keep keep = batch::Keep::kAll;  ///< --keep: what of each finished run stays
  CampaignSlurmOptions slurm;
  /// If set: receives the absolute output folder once it is known (`--json`).
  std::string* out_dir_result = nullptr;
};

/// Runs a campaign (or, with options.list, lists it; with options.slurm.submit or dry_run,
/// writes and submits its job array): exit 0 when every run passed, 1 when one failed, 2 for
/// bad input.
int RunCampaign(const CampaignOptions& options);

/// `halemu campaign merge`: the rows of the shards' campaign.json files (dirs) into one
/// table in out_dir, as one unsharded run would have written it. With no dirs, out_dir's
/// slurm.json names the shards (the merge job of `--slurm`). A shard without its table (or
/// with an interrupted one) is listed under `missing_shards` with the reason the status
/// gives (Slurm's state and reason where the scheduler knows it); its runs are errors in
/// campaign.junit.xml. Exit 0 when every run of the matrix is there and passed, 1 otherwise,
/// 2 when the shards are not of one matrix.
int MergeCampaigns(const std::string& out_dir, const std::vector<std::string>& dirs);

/// `halemu campaign status DIR` (slurm::PrintStatus): done / running / failed / missing per
/// shard and overall.
int CampaignStatus(const std::string& dir, bool query_scheduler);

/// p-quantile (0..1) of values by linear interpolation between order statistics (NaN if
/// empty).
double Quantile(std::vector<double> values, double p);

}  // namespace halemu::emu
