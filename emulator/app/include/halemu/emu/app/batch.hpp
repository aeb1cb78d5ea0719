// SPDX-License-Identifier: MIT
#pragma once

#include <functional>
#include <string>
#include <vector>

/// A batch: a fixed list of isolated `halemu run` children (a campaign's matrix, a
/// population's wearers) that can be cut into shards, run in parallel, resumed, listed,
/// thinned out (--keep) and reported as JUnit; the Slurm side (job arrays, status) is in
/// slurm.hpp. Nothing here knows what a run means: the caller builds the runs' arguments,
/// judges each finished run from its summary.json and writes its own table (docs/cluster.md,
/// "Using the batch unit").
///
/// How a command uses it (halemu campaign does exactly this, emulator/app/src/campaign_run.cpp):
///  1. build `std::vector<BatchRun>` for the whole list (index 0.., id, args without --out);
///  2. ResolveShard(text, had_value, SystemEnvironment(), &shard, &error) for `--shard`;
///     SelectShardRuns(all, shard);
///  3. `--list`: print ReplayCommand(self, run, RunDir(out, run)) per run and stop;
///  4. WriteManifest(out, ...) then ExecuteRuns(runs, options, on_done): on_done gets every
///     run, the resumed ones (summary.json already in place, not re-run) included; the
///     caller judges it, then ApplyKeep(outcome, pass, keep);
///  5. the caller's table, plus WriteJUnit(out + "/<command>.junit.xml", ...).
namespace halemu::emu::batch {

/// One run of a batch.
struct BatchRun {
  int index = 0;  ///< position in the whole (unsharded) list, from 0; picks the shard
  std::string id;  ///< folder name under runs/, unique in the batch ("r0007")
  /// halemu's arguments (argv without argv[0]), `run` first; `--out` is added by the
  /// batch (RunDir), so it must not be among them.
  std::vector<std::string> args;
};

/// This process's share of a batch: shard `index` of `count` (1 <= index <= count) takes the
/// runs whose index % count == index - 1.
struct Shard {
  int index = 1;
  int count = 1;
  bool from_slurm = false;  ///< derived from a Slurm array task's environment
  std::string Text() const { return std::to_string(index) + "/" + std::to_string(count); }
};

/// Reads an environment variable (nullptr: unset); SystemEnvironment() is getenv.
using Environment = std::function<const char*(const char*)>;
Environment SystemEnvironment();

/// Parses "i/n" (1 <= i <= n <= 10000); false with *error naming --shard otherwise.
bool ParseShardText(const std::string& text, Shard* shard, std::string* error);

/// The shard of a Slurm array task: SLURM_ARRAY_TASK_ID, _TASK_MIN, _TASK_STEP (default 1)
/// and _TASK_COUNT give index = (ID - MIN) / STEP + 1, count = COUNT. Indices need not start
/// at 0 (--array=1-20) nor be contiguous when stepped (--array=0-38:2). False with *error
/// naming the variable when one is missing, not a whole number, or the index falls outside
/// 1..count.
bool ShardFromSlurm(const Environment& env, Shard* shard, std::string* error);

/// `--shard` as given: `text` "i/n" when `has_value`, else (a bare --shard) the Slurm array
/// task's shard.
bool ResolveShard(const std::string& text, bool has_value, const Environment& env, Shard* shard,
                  std::string* error);

/// The runs of `all` in `shard`, in index order. Every run is in exactly one shard.
std::vector<BatchRun> SelectShardRuns(const std::vector<BatchRun>& all, const Shard& shard);

/// `pattern` with `{shard}` replaced by the shard's index, zero-padded to the width of its
/// count ("shards/{shard}" -> "shards/07" for 7/20).
std::string ExpandShardPattern(const std::string& pattern, const Shard& shard);

/// The folder of a run: OUT/runs/<id>; its halemu output goes to RunDir(...) + ".log".
std::string RunDir(const std::string& out_dir, const BatchRun& run);

/// `text` quoted for a POSIX shell when it needs it ('...' with ' as '\'').
std::string ShellQuote(const std::string& text);

/// The exact command line the batch runs for `run` (self, its args, --out dir), quoted for
/// a shell: pasted into one, it repeats the run.
std::string ReplayCommand(const std::string& self_path, const BatchRun& run,
                          const std::string& run_dir);

/// A run is complete when its summary.json is in place (halemu run writes it last, by
/// rename) and does not say `"interrupted": true` (a run stopped by a signal).
bool RunComplete(const std::string& run_dir);

/// What to keep of a finished run besides summary.json, which is always kept (resume and
/// the tables need it): trace.csv, can.log, report.html, the firmware's files and the run's
/// log.
enum class Keep {
  kAll,      ///< everything (the default)
  kFailing,  ///< everything of the runs that failed, only summary.json of the others
  kNone,     ///< only summary.json (and firmware.yaml), of every run
};

/// Parses failing | all | none; false with *error otherwise.
bool ParseKeep(const std::string& text, Keep* keep, std::string* error);
const char* KeepName(Keep keep);

/// Removes what `keep` does not keep of a finished run in run_dir (and run_dir + ".log").
void ApplyKeep(const std::string& run_dir, bool pass, Keep keep);

/// What became of one run.
struct RunOutcome {
  const BatchRun* run = nullptr;
  std::string dir;  ///< RunDir
  std::string log;  ///< dir + ".log": halemu's stdout and stderr
  int exit_code = -1;  ///< halemu's exit code, -1 if killed by a signal or never started
  double wall_s = 0.0;  ///< wall time of the child (resumed: the run's own wall_time_s)
  bool resumed = false;  ///< complete before this execution: not run again
  std::string start_error;  ///< non-empty: the child could not be started
  std::string command;  ///< ReplayCommand
};

/// How ExecuteRuns runs.
struct ExecuteOptions {
  std::string self_path;  ///< the halemu executable
  std::string out_dir;    ///< runs go to OUT/runs/<id>
  int jobs = 1;           ///< children at a time
  bool resume = false;    ///< skip complete runs (RunComplete): on_done with resumed = true
  bool progress = true;   ///< "done/total, failed, ETA" on stderr every 2 s
  std::string label = "halemu batch";  ///< prefix of the progress lines
  /// Counted as failed in the progress line (the caller's judgement of an outcome).
  std::function<bool(const RunOutcome&)> failed;
};

/// Runs `runs` (children in parallel, at most options.jobs), calling on_done for each as it
/// finishes (resumed ones first, in order). SIGINT / SIGTERM stop the children (SIGTERM,
/// 5 s grace, SIGKILL): the runs that had finished are reported, the others not. Returns
/// false when a signal stopped it.
bool ExecuteRuns(const std::vector<BatchRun>& runs, const ExecuteOptions& options,
                 const std::function<void(const RunOutcome&)>& on_done);

/// OUT/batch.json, written before the runs start: what this folder should end up holding
/// (kind "campaign" | "population", name, the input file, the shard, the matrix size, the
/// process id, the run ids and, per id, its ReplayCommand), read by `status` while the runs
/// are under way and by a merge that finds no table (a task killed outright).
void WriteManifest(const std::string& out_dir, const std::string& kind, const std::string& name,
                   const std::string& file, const Shard& shard, size_t matrix_runs,
                   const std::vector<BatchRun>& runs, const std::string& self_path);

/// What a campaign or a population runs locally through DriveBatch.
struct BatchDrive {
  std::string kind;        ///< "campaign" | "population" (WriteManifest)
  std::string name;        ///< the campaign's or the population's name
  std::string file;        ///< its file, absolute
  Shard shard;             ///< this folder's shard
  size_t matrix_runs = 0;  ///< the runs (wearers) of all shards together
  Keep keep = Keep::kAll;  ///< what of a finished run stays (ApplyKeep)
  ExecuteOptions execute;  ///< how the runs run; its `failed` is DriveBatch's `passes`, negated
};

/// The drive of a command's options (CampaignOptions, PopulationOptions: their self_path,
/// jobs, resume, progress and keep) into out_dir, its progress lines labelled "halemu
/// <kind>"; the caller adds name, file, shard and matrix_runs.
template <typename Options>
BatchDrive LocalDrive(const Options& opt, const std::string& kind, const std::string& out_dir) {
  BatchDrive d;
  d.kind = kind;
  d.keep = opt.keep;
  d.execute.self_path = opt.self_path;
  d.execute.out_dir = out_dir;
  d.execute.jobs = opt.jobs;
  d.execute.resume = opt.resume;
  d.execute.progress = opt.progress;
  d.execute.label = "halemu " + kind;
  return d;
}

/// A batch's local execution as `halemu campaign` and `halemu population` drive it:
/// OUT/batch.json (WriteManifest); the run report's script once for the folder
/// (OUT/assets/report.js, report::kSharedScriptEnv set while the runs run; not with keep
/// none); `runs` executed (ExecuteRuns), `passes` judging an outcome for the progress line
/// and `record` taking each as it finishes (true if it passed); then what `keep` does not
/// keep of it removed. Returns ExecuteRuns' result (false: a signal stopped it).
bool DriveBatch(const std::vector<BatchRun>& runs, const BatchDrive& drive,
                const std::function<bool(const RunOutcome&)>& passes,
                const std::function<bool(const RunOutcome&)>& record);

/// One test case of a JUnit report.
struct JUnitCase {
  std::string name;        ///< the run id
  std::string classname;   ///< e.g. "campaign.ci.S2"
  double time_s = 0.0;
  enum class Result { kPass, kFailure, kError } result = Result::kPass;
  std::string message;  ///< failure / error: one line (the failed verdicts, "not run: ...")
  std::string text;     ///< failure / error body: the reason and the replay command
};

/// The JUnit XML text (one <testsuites> with one <testsuite name=suite>), as Jenkins,
/// GitLab and GitHub's test reporters read it: failures for runs that failed their
/// verdicts, errors for runs that did not run or did not finish.
std::string JUnitXml(const std::string& suite, const std::vector<JUnitCase>& cases);
/// Writes JUnitXml to path (via path.part, renamed); false if it cannot.
bool WriteJUnit(const std::string& path, const std::string& suite,
                const std::vector<JUnitCase>& cases);

}  // namespace halemu::emu::batch
