// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <string>

#include "halemu/emu/app/batch.hpp"
#include "halemu/emu/app/campaign.hpp"
#include "halemu/emu/app/slurm.hpp"

/// What `halemu campaign --slurm` and `halemu population --slurm` share: the job array of a
/// batch from its --slurm options, the command every task runs, and the submission with
/// what it prints (docs/cluster.md). The batch's own parts (its file's arguments, its
/// --resume checks) stay with the command.
namespace halemu::emu::slurm_batch {

/// The job of a batch of `runs` runs: kind ("campaign", "population"), its name, its input
/// file (absolute), OUT (absolute), at most s.array_max array tasks and every #SBATCH
/// option the user gave.
slurm::ArrayJob Job(const CampaignSlurmOptions& s, const std::string& kind, const std::string& name,
                    const std::string& file, const std::string& out, size_t runs);

/// Every task's command: `HALEMU KIND FILE ARGS SHARD --out OUT/SHARD_DIR --resume --jobs C
/// --keep K --no-progress [--firmware F]`, HALEMU being --slurm-halemu or `self`, every
/// path quoted for the shell. `args` are the batch's own (" --n 50 --seed 1"), quoted.
std::string TaskCommand(const slurm::ArrayJob& job, const CampaignSlurmOptions& s,
                        const std::string& self, const std::string& args, batch::Keep keep,
                        const std::string& firmware);

/// The merge job's command: `HALEMU KIND merge --out OUT` + args.
std::string MergeCommand(const slurm::ArrayJob& job, const CampaignSlurmOptions& s,
                         const std::string& self, const std::string& args);

/// Writes the scripts and (unless --slurm-dry-run) submits them, then prints what it did:
/// `halemu KIND: NAME: WHAT in T array tasks of C CPU(s) -> OUT`, the two scripts and either
/// the sbatch commands to run or the job ids. `what` names the runs ("120 runs", "50
/// wearers"). Exit 0, or 2 (the error logged) when sbatch refuses.
int SubmitAndPrint(const slurm::ArrayJob& job, const CampaignSlurmOptions& s,
                   const std::string& what);

}  // namespace halemu::emu::slurm_batch
