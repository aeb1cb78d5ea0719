// SPDX-License-Identifier: MIT
#pragma once

#include <map>
#include <string>
#include <vector>

/// A batch (batch.hpp) on a Slurm cluster (docs/cluster.md): one job array whose task i runs
/// shard i/N of the batch into OUT/shards/<i> on the shared folder, a dependent job
/// (--dependency=afterany) that merges the shards' tables, the scheduler's view of each task
/// (squeue, sacct, scontrol) and the status of a batch folder from its files and that view.
/// Nothing here knows what a run is: the caller gives the commands and the table's name.
namespace halemu::emu::slurm {

/// A job array and its merge job.
struct ArrayJob {
  std::string kind = "campaign";  ///< the halemu command ("campaign", "population")
  std::string name;               ///< the batch's name (job names halemu-<name>, halemu-<name>-merge)
  std::string file;               ///< the batch's input file, absolute
  std::string out_dir;            ///< OUT, absolute, on a folder every node sees
  std::string shard_dir = "shards/{shard}";  ///< shard i's folder under OUT (ExpandShardPattern)
  std::string table = "campaign.json";       ///< what a finished shard leaves in its folder
  int tasks = 1;                             ///< array tasks = shards, 1..10000
  size_t matrix_runs = 0;                    ///< runs of the whole batch
  int cpus_per_task = 1;                     ///< each task runs this many runs at a time
  std::string partition;                     ///< --partition ("" = the cluster's default)
  std::string time;                          ///< --time of each task ("" = the partition's)
  std::vector<std::string> sbatch_args;      ///< more #SBATCH options (--account=..., --qos=...)
  std::vector<std::string> setup;  ///< shell lines before the command (module load halemu)
  /// Only these tasks (a resubmission of the shards not done, `--slurm --resume`); empty:
  /// 1..tasks. The task ids stay the shard indices, so task_command must then name its
  /// shard as "$SLURM_ARRAY_TASK_ID/<tasks>" (the array's own count is smaller).
  std::vector<int> only_tasks;
  std::string task_command;   ///< the shell command of every task (reads the array's env)
  std::string merge_command;  ///< the shell command of the merge job
};

/// OUT/slurm/array.sbatch: the array's batch script (#SBATCH lines, setup, exec command).
std::string ArrayScript(const ArrayJob& job);
/// OUT/slurm/merge.sbatch: the merge job's script (submitted with --dependency=afterany).
std::string MergeScript(const ArrayJob& job);

/// What Submit did.
struct Submission {
  std::string array_script, merge_script;  ///< paths
  std::string array_job_id, merge_job_id;  ///< "" when not submitted (dry run)
};

/// Writes both scripts (a resubmission: array-resume.sbatch) and OUT/slurm.json; unless
/// dry_run, submits the array with `sbatch --parsable` and the merge job depending on it
/// (afterany), recording their ids in slurm.json (a resubmission is appended to its
/// `submissions`). False with *error (sbatch's own message) when a submission fails.
bool Submit(const ArrayJob& job, bool dry_run, Submission* submission, std::string* error);

/// `--slurm --resume`: the shards of job.out_dir's earlier submission that are not done go
/// into job->only_tasks (empty: all done, nothing to submit). False with *error when OUT has
/// another batch (other file or task count) or a shard still runs. Without an earlier
/// slurm.json, job is left as it is (a first submission).
bool PlanResubmission(ArrayJob* job, std::string* error);

/// The task command's shard argument: " --shard" (the array's own position) for a first
/// submission, ' --shard "$SLURM_ARRAY_TASK_ID/<tasks>"' for a resubmission of some tasks.
std::string ShardArgument(const ArrayJob& job);

/// OUT/slurm.json read back (the ArrayJob's figures and the job ids).
struct Record {
  ArrayJob job;
  std::string array_job_id, merge_job_id;  ///< the latest submission's
  /// Every submission in order: array job id and the task ids it ran ("1-20", "2,7").
  std::vector<std::pair<std::string, std::string>> submissions;
};
/// False with *error when OUT/slurm.json is missing or malformed.
bool ReadRecord(const std::string& out_dir, Record* record, std::string* error);

/// The scheduler's word on one array task.
struct TaskState {
  std::string state;      ///< Slurm's JobState (PENDING, RUNNING, COMPLETED, CANCELLED, ...)
  std::string reason;     ///< Slurm's Reason or "" (None)
  std::string exit_code;  ///< "0:0", "0:15" (exit status : signal)
  std::string source;     ///< the tool that said so: squeue, sacct, scontrol
};

/// Every task of array job `job_id` the scheduler still knows, by task id: squeue (queued
/// and running tasks), then sacct (accounting, if the cluster keeps it), then scontrol (the
/// controller's memory of recent jobs). Empty when none of them answers.
std::map<int, TaskState> QueryArray(const std::string& job_id);

/// Parses `scontrol show job -o` text (one record a line) into task id -> state; pending
/// array records ("ArrayTaskId=3-20%4", "1,4-6") give every task of their range.
std::map<int, TaskState> ParseScontrol(const std::string& text);

/// The state of one shard of a batch folder.
struct ShardStatus {
  int index = 0;           ///< 1..tasks
  std::string dir;         ///< relative to OUT
  std::string state;       ///< done | running | failed | missing
  std::string detail;      ///< what says so ("12 runs, 1 failed", "CANCELLED by scancel", ...)
  int runs = 0;            ///< runs of the shard (from its batch.json, 0 if unknown)
  int complete = 0;        ///< of them with summary.json in place
};

/// The shards of OUT: from slurm.json (a submitted array) or, without one, OUT itself as one
/// shard. A shard is done when its table is there and says it was not interrupted, running
/// while the scheduler (or, without one, its process) still runs it, failed when it ended
/// without a complete table (the scheduler's state and reason, or the table's
/// `interrupted`), missing when there is no table and nothing knows why (never started, or
/// the scheduler forgot it). `query` false: files only.
std::vector<ShardStatus> BatchStatus(const std::string& out_dir, bool query,
                                     std::string* error);

/// `halemu <kind> status DIR`: the table of BatchStatus and the overall counts on stdout.
/// Exit 0 when every shard is done, 1 while one runs or when one failed or is missing, 2 when
/// DIR is not a batch folder.
int PrintStatus(const std::string& out_dir, bool query);

}  // namespace halemu::emu::slurm
