// SPDX-License-Identifier: MIT
#include "slurm_batch.hpp"

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "halemu/emu/app/run_options.hpp"
#include "halemu/emu/log.hpp"

namespace halemu::emu::slurm_batch {

namespace {

std::string Halemu(const CampaignSlurmOptions& s, const std::string& self) {
  return batch::ShellQuote(s.halemu.empty() ? self : s.halemu);
}

}  // namespace

slurm::ArrayJob Job(const CampaignSlurmOptions& s, const std::string& kind, const std::string& name,
                    const std::string& file, const std::string& out, size_t runs) {
  slurm::ArrayJob job;
  job.kind = kind;
  job.name = name;
  job.file = file;
  job.out_dir = out;
  job.table = kind + ".json";
  job.tasks = static_cast<int>(
      std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(std::max(1, s.array_max)), runs)));
  job.matrix_runs = runs;
  job.cpus_per_task = s.cpus_per_task;
  job.partition = s.partition;
  job.time = s.time;
  job.sbatch_args = s.sbatch_args;
  job.setup = s.setup;
  return job;
}

std::string TaskCommand(const slurm::ArrayJob& job, const CampaignSlurmOptions& s,
                        const std::string& self, const std::string& args, batch::Keep keep,
                        const std::string& firmware) {
  std::string task = Halemu(s, self) + " " + job.kind + " " + batch::ShellQuote(job.file) + args +
                     slurm::ShardArgument(job) + " --out " +
                     batch::ShellQuote(job.out_dir + "/" + job.shard_dir) + " --resume --jobs " +
                     std::to_string(s.cpus_per_task) + " --keep " + batch::KeepName(keep) +
                     " --no-progress";
  if (!firmware.empty()) {
    task += " --firmware " +
            batch::ShellQuote(std::filesystem::absolute(firmware).lexically_normal().string());
  }
  return task;
}

std::string MergeCommand(const slurm::ArrayJob& job, const CampaignSlurmOptions& s,
                         const std::string& self, const std::string& args) {
  return Halemu(s, self) + " " + job.kind + " merge --out " + batch::ShellQuote(job.out_dir) + args;
}

int SubmitAndPrint(const slurm::ArrayJob& job, const CampaignSlurmOptions& s,
                   const std::string& what) {
  slurm::Submission sub;
  std::string error;
  if (!slurm::Submit(job, s.dry_run, &sub, &error)) {
    log::Line(log::Level::kError) << "halemu " << job.kind << ": --slurm: " << error;
    return kExitBadInput;
  }
  const bool resubmit = !job.only_tasks.empty();
  const int tasks = resubmit ? static_cast<int>(job.only_tasks.size()) : job.tasks;
  std::cout << "halemu " << job.kind << ": " << job.name << ": " << what << " in " << tasks
            << (resubmit ? " resubmitted" : "") << " array tasks of " << s.cpus_per_task
            << " CPU(s) -> " << job.out_dir << "\n  " << sub.array_script << "\n  "
            << sub.merge_script << "\n";
  if (s.dry_run) {
    std::cout << "  not submitted (--slurm-dry-run): sbatch " << sub.array_script
              << ", then sbatch --dependency=afterany:<its job id> " << sub.merge_script << "\n";
  } else {
    std::cout << "  submitted: array job " << sub.array_job_id << ", merge job " << sub.merge_job_id
              << " (after it); `halemu " << job.kind << " status " << job.out_dir
              << "` shows the shards\n";
  }
  std::cout.flush();
  return kExitPass;
}

}  // namespace halemu::emu::slurm_batch
