// SPDX-License-Identifier: MIT
// `halemu population` as a batch (batch.hpp, docs/cluster.md): the whole population sampled,
// this shard's wearers prepared (population_run.cpp) and listed (--list), submitted as a
// Slurm job array (--slurm) or run with --resume / --keep; population.junit.xml; the shards'
// tables merged; the status of a population folder.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "campaign_internal.hpp"
#include "halemu/emu/app/batch.hpp"
#include "halemu/emu/app/population.hpp"
#include "halemu/emu/app/run.hpp"
#include "halemu/emu/app/slurm.hpp"
#include "halemu/emu/json.hpp"
#include "halemu/emu/json_text.hpp"
#include "halemu/emu/log.hpp"
#include "halemu/emu/plant.hpp"
#include "halemu/emu/scenario.hpp"
#include "population_internal.hpp"
#include "slurm_batch.hpp"

namespace halemu::emu {

namespace {

namespace fs = std::filesystem;
using population_detail::MissingShard;
using population_detail::Outcome;
using population_detail::TableInfo;

std::string Absolute(const std::string& path) {
  return fs::absolute(path).lexically_normal().string();
}

// the wearers of `all` in `shard` (index % count == index - 1), as SelectShardRuns cuts runs
std::vector<Wearer> ShardWearers(const std::vector<Wearer>& all, const batch::Shard& shard) {
  std::vector<Wearer> mine;
  for (const Wearer& w : all) {
    if (w.index % shard.count == shard.index - 1) mine.push_back(w);
  }
  return mine;
}

// wearer w's run: `halemu run HIS_SCENARIO --seed S --bus userspace --no-progress [--firmware F]`,
// the arguments a campaign gives a nominal run (CampaignBatch)
batch::BatchRun WearerRun(const Wearer& w, const std::string& scenario, uint64_t seed,
                          const std::string& firmware_path) {
  batch::BatchRun b;
  b.index = w.index;
  b.id = w.id;
  b.args = {"run", scenario, "--seed", std::to_string(seed), "--bus", "userspace", "--no-progress"};
  if (!firmware_path.empty()) {
    b.args.push_back("--firmware");
    b.args.push_back(Absolute(firmware_path));
  }
  return b;
}

// a finished run's outcome: judged from its summary.json as a campaign judges a nominal run
void Judge(const batch::RunOutcome& r, Outcome* o) {
  campaign_detail::RunResult res;
  res.exit_code = r.exit_code;
  if (!r.start_error.empty()) {
    res.failed = r.start_error;
  } else {
    campaign_detail::ReadSummary(r.dir + "/summary.json", {}, &res);
  }
  o->ran = true;
  o->pass = res.pass;
  o->exit_code = r.exit_code;
  o->failed = res.failed;
  o->out = r.dir;
  o->replay = r.command;
  o->wall_s = r.wall_s;
  o->resumed = r.resumed;
  population_detail::ReadRun(r.dir + "/summary.json", o);
}

// --slurm: the job array (a task per shard) and the merge job, on the shared folder `out`
int SubmitSlurm(const PopulationOptions& opt, const Population& pop, const std::string& out) {
  const CampaignSlurmOptions& s = opt.slurm;
  slurm::ArrayJob job = slurm_batch::Job(s, "population", pop.name, Absolute(opt.path), out,
                                         static_cast<size_t>(opt.n));
  if (opt.resume) {
    std::string error;
    slurm::Record before;
    const bool had = slurm::ReadRecord(out, &before, &error);
    if (had && before.job.matrix_runs != job.matrix_runs) {
      log::Line(log::Level::kError)
          << "halemu population: --slurm --resume: " << out << " holds a population of "
          << before.job.matrix_runs << " wearers, not --n " << opt.n;
      return kExitBadInput;
    }
    // the shards' tables must be of this seed (the record names file, tasks and N only)
    for (const slurm::ShardStatus& st :
         had ? slurm::BatchStatus(out, false, &error) : std::vector<slurm::ShardStatus>{}) {
      const std::string table = out + "/" + st.dir + "/population.json";
      json::Json t;
      std::string unread;
      if (!json::TryReadFile(table, &t, &unread) || !t.is_object()) continue;  // no table yet
      const auto seed = t.find("seed");
      if (seed != t.end() && seed->is_number_unsigned() && seed->get<uint64_t>() != opt.seed) {
        log::Line(log::Level::kError)
            << "halemu population: --slurm --resume: " << table << " is of --seed "
            << json::Dump(*seed, -1) << ", not " << opt.seed;
        return kExitBadInput;
      }
    }
    if (!slurm::PlanResubmission(&job, &error)) {
      log::Line(log::Level::kError) << "halemu population: --slurm --resume: " << error;
      return kExitBadInput;
    }
    if (had && job.only_tasks.empty()) {
      std::cout << "halemu population: every shard of " << out
                << " is done; nothing to resubmit (halemu population merge --out " << out << ")"
                << std::endl;
      return kExitPass;
    }
  }
  job.task_command = slurm_batch::TaskCommand(
      job, s, opt.self_path,
      " --n " + std::to_string(opt.n) + " --seed " + std::to_string(opt.seed), opt.keep,
      opt.firmware_path);
  job.merge_command =
      slurm_batch::MergeCommand(job, s, opt.self_path, " --seed " + std::to_string(opt.seed));
  return slurm_batch::SubmitAndPrint(job, s, std::to_string(opt.n) + " wearers");
}

// --list: one line per wearer, tab-separated: id, index, mass, the sampled parameters
// (name=value), the replay command (or why his start was not built)
void ListWearers(const Population& pop, const std::vector<Wearer>& wearers,
                 const std::vector<Outcome>& res, const std::vector<batch::BatchRun>& runs,
                 const std::string& self, const std::string& out) {
  size_t r = 0;
  for (size_t i = 0; i < wearers.size(); ++i) {
    const Wearer& w = wearers[i];
    std::cout << w.id << "\t" << w.index << "\t" << json::Num(w.mass_kg, 6) << "\t";
    for (size_t k = 0; k < pop.params.size(); ++k) {
      std::cout << (k ? " " : "") << pop.params[k].name << "=" << json::Num(w.values[k], 6);
    }
    std::cout << "\t";
    if (res[i].start_built) {
      std::cout << batch::ReplayCommand(self, runs[r], batch::RunDir(out, runs[r]));
      ++r;
    } else {
      std::cout << res[i].start_error;
    }
    std::cout << "\n";
  }
  std::cout.flush();
}

int Passed(const std::vector<Outcome>& res) {
  int passed = 0;
  for (const Outcome& o : res) passed += o.pass ? 1 : 0;
  return passed;
}

}  // namespace

namespace population_detail {

void WriteJUnitTable(const Population& pop, const std::string& out,
                     const std::vector<Wearer>& wearers, const std::vector<Outcome>& res) {
  std::vector<batch::JUnitCase> cases;
  for (size_t i = 0; i < wearers.size(); ++i) {
    const Outcome& o = res[i];
    batch::JUnitCase c;
    c.name = wearers[i].id;
    c.classname = "population." + pop.name;
    c.time_s = o.wall_s;
    if (!o.absent.empty()) {
      c.result = batch::JUnitCase::Result::kError;
      c.message = "not run: " + o.absent;
      c.text = c.message;
    } else if (!o.start_built) {
      c.result = batch::JUnitCase::Result::kError;
      c.message = o.start_error;
      c.text = o.start_error + "\nscenario: " + o.scenario;
    } else if (!o.pass) {
      c.result = o.ran && !o.out.empty() ? batch::JUnitCase::Result::kFailure
                                         : batch::JUnitCase::Result::kError;
      c.message = o.failed;
      c.text = o.failed + "\nreplay: " + o.replay;
    }
    cases.push_back(c);
  }
  batch::WriteJUnit(out + "/population.junit.xml", "population." + pop.name, cases);
}

}  // namespace population_detail

int RunPopulation(const PopulationOptions& opt) {
  Population pop;
  try {
    pop = LoadPopulation(opt.path);
    LoadScenario(pop.scenario);  // the base must be valid before anything is generated
  } catch (const PopulationError& e) {
    log::Line(log::Level::kError) << "halemu population: " << e.what();
    return kExitBadInput;
  } catch (const ScenarioError& e) {
    log::Line(log::Level::kError) << "halemu population: bad base scenario: " << e.what();
    return kExitBadInput;
  }
  if (opt.n < 1 || opt.jobs < 1) {
    log::Line(log::Level::kError) << "halemu population: --n and --jobs must be >= 1";
    return kExitBadInput;
  }
  const batch::Shard& shard = opt.shard;
  const std::string out = Absolute(batch::ExpandShardPattern(
      opt.out_dir.empty() ? "populations/" + pop.name : opt.out_dir, shard));
  if (opt.out_dir_result != nullptr) *opt.out_dir_result = out;
  if (opt.slurm.submit || opt.slurm.dry_run) return SubmitSlurm(opt, pop, out);
  std::error_code ec;
  fs::create_directories(out + "/wearers", ec);
  if (ec) {
    log::Line(log::Level::kError) << "halemu population: cannot create " << out << ": "
                                  << ec.message();
    return kExitBadInput;
  }
  // the whole population, then this shard's share: a wearer is the same in every shard
  const std::vector<Wearer> wearers = ShardWearers(SampleWearers(pop, opt.n, opt.seed), shard);
  std::vector<Outcome> res(wearers.size());
  std::vector<batch::BatchRun> runs;
  std::map<int, size_t> position;  // wearer index -> position in wearers
  for (size_t i = 0; i < wearers.size(); ++i) {
    Outcome& o = res[i];
    position[wearers[i].index] = i;
    try {
      o.scenario = population_detail::WearerScenario(pop, wearers[i], out + "/wearers", &o);
      // his start posture, built as the run will build it (a failure here is the start
      // builder's, reported per wearer, never an exit 2 of the population)
      const Scenario sc = LoadScenario(o.scenario);
      Plant plant(sc, "bullet");
      o.start_built = true;
      runs.push_back(WearerRun(wearers[i], o.scenario, opt.seed, opt.firmware_path));
    } catch (const std::exception& e) {
      o.start_error = std::string("start not built: ") + e.what();
    }
  }
  if (opt.list) {
    ListWearers(pop, wearers, res, runs, opt.self_path, out);
    return kExitPass;
  }
  std::cout << "halemu population: " << pop.name << ": " << wearers.size() << " of " << opt.n
            << " wearers (shard " << shard.Text() << "), " << runs.size() << " started, "
            << opt.jobs << " in parallel" << (opt.resume ? ", resuming" : "") << ", keep "
            << batch::KeepName(opt.keep) << " -> " << out << std::endl;
  batch::BatchDrive drive = batch::LocalDrive(opt, "population", out);
  drive.name = pop.name;
  drive.file = Absolute(opt.path);
  drive.shard = shard;
  drive.matrix_runs = static_cast<size_t>(opt.n);
  const bool finished = batch::DriveBatch(
      runs, drive,
      [](const batch::RunOutcome& r) {
        Outcome o;
        Judge(r, &o);
        return o.pass;
      },
      [&](const batch::RunOutcome& r) {
        Outcome& o = res[position.at(r.run->index)];
        Judge(r, &o);
        return o.pass;
      });
  for (Outcome& o : res) {
    if (o.start_built && !o.ran) {
      o.absent = "interrupted before it finished";
      o.failed = "not run: " + o.absent;
    }
  }
  TableInfo info;
  info.seed = opt.seed;
  info.sampled = opt.n;
  info.shard = shard.Text();
  info.interrupted = !finished;
  info.keep = batch::KeepName(opt.keep);
  population_detail::WriteOutputs(pop, info, out, wearers, res);
  population_detail::WriteJUnitTable(pop, out, wearers, res);
  const int passed = Passed(res);
  std::cout << "halemu population: " << passed << " of " << wearers.size() << " passed -> " << out
            << "/population.csv, population.json, population.junit.xml, report.html" << std::endl;
  return passed == static_cast<int>(wearers.size()) ? kExitPass : kExitFail;
}

int PopulationStatus(const std::string& dir, bool query_scheduler) {
  return slurm::PrintStatus(dir, query_scheduler);
}

}  // namespace halemu::emu
