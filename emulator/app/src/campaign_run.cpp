// SPDX-License-Identifier: MIT
// `halemu campaign`: the matrix checked, then listed (--list), submitted as a Slurm job array
// (--slurm) or run through the batch unit (batch.hpp) with --resume / --keep; the shards'
// tables merged; the status of a campaign folder (docs/faults.md, docs/cluster.md).
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "campaign_internal.hpp"
#include "halemu/emu/app/batch.hpp"
#include "halemu/emu/app/campaign.hpp"
#include "halemu/emu/app/run.hpp"
#include "halemu/emu/app/slurm.hpp"
#include "halemu/emu/log.hpp"
#include "halemu/emu/scenario.hpp"
#include "slurm_batch.hpp"

namespace halemu::emu {

namespace {

namespace fs = std::filesystem;
using campaign_detail::CampaignInfo;
using campaign_detail::MissingShard;
using campaign_detail::RunResult;

std::string Absolute(const std::string& path) {
  return fs::absolute(path).lexically_normal().string();
}

// `path` relative to `base` (both made absolute), for links that survive a moved folder
std::string RelativeTo(const std::string& path, const std::string& base) {
  const fs::path rel = fs::path(Absolute(path)).lexically_relative(Absolute(base));
  return rel.empty() ? path : rel.generic_string();
}

// the campaign and its matrix, every fault checked against its scenario before anything runs;
// throws CampaignError / ScenarioError
void LoadMatrix(const std::string& path, Campaign* campaign, std::vector<CampaignRun>* all) {
  *campaign = LoadCampaign(path);
  *all = ExpandCampaign(*campaign);
  std::map<std::string, Scenario> scenarios;
  for (const CampaignRun& r : *all) {
    if (scenarios.count(r.scenario) == 0) scenarios[r.scenario] = LoadScenario(r.scenario);
  }
  std::set<std::string> checked;
  for (const CampaignRun& r : *all) {
    for (const std::string& fault : r.faults) {
      if (!checked.insert(r.scenario + "|" + fault).second) continue;
      try {
        CheckFaultApplicable(scenarios[r.scenario],
                             ParseFaultArgument(fault, "fault '" + fault + "'"));
      } catch (const ScenarioError& e) {
        throw CampaignError(campaign->source + ": run " + r.id + " (" + r.scenario +
                            "): " + e.what());
      }
    }
  }
}

// --list: one line per run, tab-separated: id, scenario, seed, fault ids, trigger, replay
int ListRuns(const std::vector<CampaignRun>& runs, const std::vector<batch::BatchRun>& batch_runs,
             const std::string& self, const std::string& out) {
  for (size_t i = 0; i < runs.size(); ++i) {
    const CampaignRun& r = runs[i];
    std::cout << r.id << "\t" << fs::path(r.scenario).filename().string() << "\t" << r.seed
              << "\t" << campaign_detail::FaultIds(r) << "\t"
              << (r.trigger.empty() ? "-" : r.trigger) << "\t"
              << batch::ReplayCommand(self, batch_runs[i], batch::RunDir(out, batch_runs[i]))
              << "\n";
  }
  std::cout.flush();
  return kExitPass;
}

// --slurm: the job array (a task per shard) and the merge job, on the shared folder `out`
int SubmitSlurm(const CampaignOptions& opt, const Campaign& campaign, size_t total,
                const std::string& out) {
  const CampaignSlurmOptions& s = opt.slurm;
  slurm::ArrayJob job =
      slurm_batch::Job(s, "campaign", campaign.name, Absolute(opt.campaign_path), out, total);
  // --resume: only the shards not done, their indices kept (the array's own count differs)
  if (opt.resume) {
    std::string error;
    const bool before = fs::exists(out + "/slurm.json");
    if (!slurm::PlanResubmission(&job, &error)) {
      log::Line(log::Level::kError) << "halemu campaign: --slurm --resume: " << error;
      return kExitBadInput;
    }
    if (before && job.only_tasks.empty()) {
      std::cout << "halemu campaign: every shard of " << out
                << " is done; nothing to resubmit (halemu campaign merge --out " << out << ")"
                << std::endl;
      return kExitPass;
    }
  }
  job.task_command =
      slurm_batch::TaskCommand(job, s, opt.self_path, "", opt.keep, opt.firmware_path);
  job.merge_command = slurm_batch::MergeCommand(job, s, opt.self_path, "");
  return slurm_batch::SubmitAndPrint(job, s, std::to_string(total) + " runs");
}

}  // namespace

int RunCampaign(const CampaignOptions& opt) {
  Campaign campaign;
  std::vector<CampaignRun> all;
  try {
    LoadMatrix(opt.campaign_path, &campaign, &all);
  } catch (const CampaignError& e) {
    log::Line(log::Level::kError) << "halemu campaign: " << e.what();
    return kExitBadInput;
  } catch (const ScenarioError& e) {
    log::Line(log::Level::kError) << "halemu campaign: bad scenario: " << e.what();
    return kExitBadInput;
  }
  if (opt.jobs < 1) {
    log::Line(log::Level::kError) << "halemu campaign: --jobs must be >= 1";
    return kExitBadInput;
  }
  batch::Shard shard;
  shard.index = opt.shard_index;
  shard.count = opt.shard_count;
  const std::vector<CampaignRun> runs = SelectShard(all, shard.index, shard.count);
  const std::vector<batch::BatchRun> batch_runs =
      CampaignBatch(campaign, runs, opt.firmware_path);
  const std::string out = Absolute(batch::ExpandShardPattern(
      opt.out_dir.empty() ? "campaigns/" + campaign.name : opt.out_dir, shard));
  if (opt.out_dir_result != nullptr) *opt.out_dir_result = out;
  if (opt.list) return ListRuns(runs, batch_runs, opt.self_path, out);
  if (opt.slurm.submit || opt.slurm.dry_run) return SubmitSlurm(opt, campaign, all.size(), out);

  std::error_code ec;
  fs::create_directories(out + "/runs", ec);
  if (ec) {
    log::Line(log::Level::kError) << "halemu campaign: cannot create " << out << "/runs: " << ec.message();
    return kExitBadInput;
  }
  std::cout << "halemu campaign: " << campaign.name << ": " << runs.size() << " of " << all.size()
            << " runs (shard " << shard.Text() << "), "
            << opt.jobs << " in parallel" << (opt.resume ? ", resuming" : "") << ", keep "
            << batch::KeepName(opt.keep) << " -> " << out << std::endl;
  // every run through the batch unit, judged as it ends
  std::map<int, const CampaignRun*> by_index;
  for (const CampaignRun& r : runs) by_index[r.index] = &r;
  std::vector<RunResult> results;
  auto judge = [&](const batch::RunOutcome& o) {
    RunResult res;
    res.run = *by_index.at(o.run->index);
    res.exit_code = o.exit_code;
    res.wall_s = o.wall_s;
    res.resumed = o.resumed;
    res.command = o.command;
    res.out_dir = RelativeTo(o.dir, out);
    if (!o.start_error.empty()) {
      res.failed = o.start_error;
    } else {
      campaign_detail::ReadSummary(o.dir + "/summary.json", campaign.nominal_only_verdicts, &res);
    }
    return res;
  };
  batch::BatchDrive drive = batch::LocalDrive(opt, "campaign", out);
  drive.name = campaign.name;
  drive.file = Absolute(opt.campaign_path);
  drive.shard = shard;
  drive.matrix_runs = all.size();
  const bool finished = batch::DriveBatch(
      batch_runs, drive, [&](const batch::RunOutcome& o) { return judge(o).pass; },
      [&](const batch::RunOutcome& o) {
        results.push_back(judge(o));
        return results.back().pass;
      });
  std::sort(results.begin(), results.end(),
            [](const RunResult& a, const RunResult& b) { return a.run.index < b.run.index; });

  CampaignInfo info;
  info.name = campaign.name;
  info.file = Absolute(opt.campaign_path);
  info.shard = shard.Text();
  info.total = all.size();
  info.runs = runs.size();
  info.interrupted = !finished;
  info.keep = batch::KeepName(opt.keep);
  std::set<int> done;
  for (const RunResult& r : results) {
    done.insert(r.run.index);
    info.resumed += r.resumed ? 1 : 0;
  }
  for (const CampaignRun& r : runs) {
    if (done.count(r.index) == 0) info.absent.emplace_back(r, "interrupted before it finished");
  }
  return campaign_detail::WriteCampaignOutputs(out, info, results) ? kExitPass : kExitFail;
}

namespace {

// a value of a campaign.json row or a batch.json, as the writer wrote it; a missing key or
// another type than expected is the shard's file being wrong
std::string Text(const json::Json& row, const char* key, const std::string& path) {
  const auto it = row.find(key);
  if (it == row.end() || !it->is_string()) {
    throw CampaignError(path + ": \"" + key + "\" must be a string");
  }
  return it->get<std::string>();
}
template <typename T>
T Whole(const json::Json& row, const char* key, const std::string& path) {
  const auto it = row.find(key);
  if (it == row.end() || !it->is_number_integer()) {
    throw CampaignError(path + ": \"" + key + "\" must be a whole number");
  }
  return it->get<T>();
}
bool IsTrue(const json::Json& row, const char* key) {
  const auto it = row.find(key);
  return it != row.end() && it->is_boolean() && it->get<bool>();
}

// one shard's campaign.json into `results`, its folder relative to the merged table's
void ReadShardTable(const std::string& dir, const std::string& out_dir, const json::Json& j,
                    std::set<int>* seen, std::vector<RunResult>* results) {
  const std::string path = dir + "/campaign.json";
  const auto rows = j.find("rows");
  if (rows == j.end() || !rows->is_array()) throw CampaignError(path + ": no \"rows\" list");
  for (const auto& row : *rows) {
    RunResult r;
    r.run.id = Text(row, "run", path);
    r.run.index = Whole<int>(row, "index", path);
    r.run.scenario = Text(row, "scenario", path);
    r.run.seed = Whole<uint64_t>(row, "seed", path);
    for (const auto& f : row.value("faults", json::Json::array())) {
      if (f.is_string()) r.run.faults.push_back(f.get<std::string>());
    }
    r.run.trigger = Text(row, "trigger", path);
    r.pass = IsTrue(row, "pass");
    r.exit_code = Whole<int>(row, "exit_code", path);
    r.failed = Text(row, "failed", path);
    r.detection_latency_s = campaign_detail::NodeNumber(row.value("detection_latency_s", json::Json()));
    r.first_seen_latency_s = campaign_detail::NodeNumber(row.value("first_seen_latency_s", json::Json()));
    r.wall_s = campaign_detail::NodeNumber(row.value("wall_s", json::Json()));
    const std::string run_out = Text(row, "out", path);
    r.out_dir = run_out.empty() ? run_out
                                : RelativeTo(fs::path(run_out).is_absolute() ? run_out
                                                                             : dir + "/" + run_out,
                                             out_dir);
    r.command = Text(row, "command", path);
    if (row.contains("not_judged")) r.not_judged = Text(row, "not_judged", path);
    r.resumed = IsTrue(row, "resumed");
    if (!seen->insert(r.run.index).second) {
      throw CampaignError(path + ": run " + r.run.id + " is in two of the shards");
    }
    results->push_back(r);
  }
}

// the complete runs of a shard folder without campaign.json, from its batch.json
void RecoverRuns(const std::string& dir, const std::string& out_dir, const Campaign& campaign,
                 const std::vector<CampaignRun>& matrix, std::set<int>* seen,
                 std::vector<RunResult>* results) {
  json::Json manifest;
  if (!json::TryReadFile(dir + "/batch.json", &manifest, nullptr)) return;
  if (!manifest.is_object() || !manifest.contains("runs") || !manifest["runs"].is_array()) return;
  std::map<std::string, const CampaignRun*> by_id;
  for (const CampaignRun& r : matrix) by_id[r.id] = &r;
  const json::Json commands = manifest.value("commands", json::Json::object());
  for (const auto& id_node : manifest["runs"]) {
    if (!id_node.is_string()) continue;
    const std::string id = id_node.get<std::string>();
    const std::string run_dir = dir + "/runs/" + id;
    const auto it = by_id.find(id);
    if (it == by_id.end() || seen->count(it->second->index) != 0 || !batch::RunComplete(run_dir)) {
      continue;
    }
    RunResult r;
    r.run = *it->second;
    json::Json s;
    if (!json::TryReadFile(run_dir + "/summary.json", &s, nullptr) || !s.is_object()) continue;
    r.exit_code = IsTrue(s, "pass") ? kExitPass : kExitFail;
    r.wall_s = s.contains("wall_time_s") && s["wall_time_s"].is_number()
                   ? s["wall_time_s"].get<double>()
                   : 0.0;
    campaign_detail::ReadSummary(run_dir + "/summary.json", campaign.nominal_only_verdicts, &r);
    if (commands.is_object() && commands.contains(id) && commands[id].is_string()) {
      r.command = commands[id].get<std::string>();
    }
    r.out_dir = RelativeTo(run_dir, out_dir);
    seen->insert(r.run.index);
    results->push_back(r);
  }
}

}  // namespace

int MergeCampaigns(const std::string& out_dir, const std::vector<std::string>& given) {
  // the shards: as given, or those slurm.json names (the merge job of --slurm)
  std::vector<std::string> dirs = given;
  std::map<std::string, std::string> reasons;   // shard folder -> what the status says
  std::map<std::string, std::string> shard_of;  // shard folder -> "i/n" (slurm.json)
  int shard_count = 0;
  if (dirs.empty()) {
    slurm::Record rec;
    std::string error;
    if (!slurm::ReadRecord(out_dir, &rec, &error)) {
      log::Line(log::Level::kError) << "halemu campaign merge: no shard folders given and " << error;
      return kExitBadInput;
    }
    shard_count = rec.job.tasks;
    for (const slurm::ShardStatus& s : slurm::BatchStatus(out_dir, true, &error)) {
      const std::string dir = out_dir + "/" + s.dir;
      dirs.push_back(dir);
      reasons[Absolute(dir)] = s.state + ": " + s.detail;
      shard_of[Absolute(dir)] = std::to_string(s.index) + "/" + std::to_string(shard_count);
    }
  }
  CampaignInfo info;
  info.shard = "merged";
  std::vector<RunResult> results;
  std::set<int> seen;
  std::vector<std::pair<std::string, std::string>> unfinished;  // folder, why
  std::vector<std::string> tableless;  // folders of shards killed before their table
  try {
    for (const std::string& dir : dirs) {
      const std::string path = dir + "/campaign.json";
      json::Json j;
      if (!json::TryReadFile(path, &j, nullptr)) {
        // a shard that did not finish: its runs are missing, the status says why
        const auto it = reasons.find(Absolute(dir));
        unfinished.emplace_back(dir, it != reasons.end() ? it->second
                                                          : "missing: no campaign.json");
        tableless.push_back(dir);
        continue;
      }
      if (!j.is_object()) throw CampaignError(path + ": not a JSON object");
      const std::string name = Text(j, "name", path), file = Text(j, "campaign_file", path);
      const size_t total = Whole<size_t>(j, "matrix_runs", path);
      if (info.name.empty()) {
        info.name = name;
        info.file = file;
        info.total = total;
      } else if (name != info.name || file != info.file || total != info.total) {
        throw CampaignError(path + ": another campaign (" + name + ", " + file + ", " +
                            std::to_string(total) + " runs) than " + dirs.front() + "'s");
      }
      const std::string shard = Text(j, "shard", path);
      if (shard_count == 0 && shard.find('/') != std::string::npos) {
        shard_count = std::atoi(shard.c_str() + shard.find('/') + 1);
      }
      if (IsTrue(j, "interrupted")) {
        const auto it = reasons.find(Absolute(dir));
        unfinished.emplace_back(dir, it != reasons.end() ? it->second
                                                          : "failed: interrupted (a signal stopped it)");
      }
      ReadShardTable(dir, out_dir, j, &seen, &results);
    }
  } catch (const CampaignError& e) {
    log::Line(log::Level::kError) << "halemu campaign merge: " << e.what();
    return kExitBadInput;
  } catch (const json::Json::exception& e) {
    log::Line(log::Level::kError) << "halemu campaign merge: not a campaign.json: " << e.what();
    return kExitBadInput;
  }
  if (info.name.empty()) {
    // nothing finished: the matrix from slurm.json's campaign file
    slurm::Record rec;
    std::string error;
    if (!slurm::ReadRecord(out_dir, &rec, &error)) {
      log::Line(log::Level::kError) << "halemu campaign merge: none of the " << dirs.size()
                << " shard folders has a campaign.json";
      return kExitBadInput;
    }
    info.name = rec.job.name;
    info.file = rec.job.file;
    info.total = rec.job.matrix_runs;
  }
  std::sort(results.begin(), results.end(),
            [](const RunResult& a, const RunResult& b) { return a.run.index < b.run.index; });
  info.runs = info.total;
  for (const RunResult& r : results) info.resumed += r.resumed ? 1 : 0;
  // the shards not (fully) there, and the runs they owe, each with the reason
  for (const auto& [dir, why] : unfinished) {
    MissingShard m;
    m.dir = RelativeTo(dir, out_dir);
    m.reason = why;
    const auto it = shard_of.find(Absolute(dir));
    if (it != shard_of.end()) m.shard = it->second;
    info.missing_shards.push_back(m);
  }
  std::vector<CampaignRun> matrix;
  Campaign campaign;
  try {
    campaign = LoadCampaign(info.file);
    matrix = ExpandCampaign(campaign);
  } catch (const std::exception& e) {
    log::Line(log::Level::kError) << "halemu campaign merge: the missing runs are not named: " << e.what();
  }
  // a shard killed before it wrote its table (SIGKILL, a node lost): its complete runs
  // still count, read from their summaries as --resume would
  for (const std::string& dir : tableless) {
    RecoverRuns(dir, out_dir, campaign, matrix, &seen, &results);
  }
  std::sort(results.begin(), results.end(),
            [](const RunResult& a, const RunResult& b) { return a.run.index < b.run.index; });
  for (const CampaignRun& r : matrix) {
    if (seen.count(r.index) != 0) continue;
    std::string why = "in none of the shards' tables";
    if (shard_count > 0) {
      const int owner = r.index % shard_count + 1;
      why = "shard " + std::to_string(owner) + "/" + std::to_string(shard_count);
      for (const MissingShard& m : info.missing_shards) {
        if (m.shard == std::to_string(owner) + "/" + std::to_string(shard_count)) {
          why += " (" + m.dir + ") " + m.reason;
        }
      }
    }
    info.absent.emplace_back(r, why);
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (results.size() < info.total) {
    std::string message = "halemu campaign merge: " + std::to_string(info.total - results.size()) +
                          " of " + std::to_string(info.total) +
                          " runs are in none of the shards' tables";
    for (const MissingShard& m : info.missing_shards) {
      message += "\n  " + (m.shard.empty() ? "" : "shard " + m.shard + " ") + m.dir + ": " + m.reason;
    }
    log::Error(message);
  }
  return campaign_detail::WriteCampaignOutputs(out_dir, info, results) ? kExitPass : kExitFail;
}

int CampaignStatus(const std::string& dir, bool query_scheduler) {
  return slurm::PrintStatus(dir, query_scheduler);
}

}  // namespace halemu::emu
