// SPDX-License-Identifier: MIT
// `halemu population merge`: the collect step of a population over its shards' tables (the
// merge job of `--slurm`, docs/cluster.md): population.csv / population.json / report.html /
// population.junit.xml as one unsharded run writes them, the missing shards named and why.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "campaign_internal.hpp"
#include "halemu/emu/app/batch.hpp"
#include "halemu/emu/app/population.hpp"
#include "halemu/emu/app/run.hpp"
#include "halemu/emu/app/slurm.hpp"
#include "halemu/emu/json.hpp"
#include "halemu/emu/json_text.hpp"
#include "halemu/emu/log.hpp"
#include "population_internal.hpp"

namespace halemu::emu {

namespace {

namespace fs = std::filesystem;
using population_detail::MissingShard;
using population_detail::Outcome;
using population_detail::TableInfo;

std::string Absolute(const std::string& path) {
  return fs::absolute(path).lexically_normal().string();
}

std::string RelativeTo(const std::string& path, const std::string& base) {
  const fs::path rel = fs::path(Absolute(path)).lexically_relative(Absolute(base));
  return rel.empty() ? path : rel.generic_string();
}

using json::Json;

/// j[key], or null when j is no object or has no such key.
const Json& At(const Json& j, const std::string& key) {
  static const Json kNull;
  if (!j.is_object()) return kNull;
  const auto it = j.find(key);
  return it == j.end() ? kNull : *it;
}

/// A number; NaN for null (a NaN as written), a missing key or anything else.
double Number(const Json& n) { return n.is_number() ? n.get<double>() : population_detail::kNaN; }

/// A string; "" for a missing key or anything else.
std::string Text(const Json& n) { return n.is_string() ? n.get<std::string>() : std::string(); }

bool True(const Json& n) { return n.is_boolean() && n.get<bool>(); }

/// A bad merge (shards of different populations, a wearer twice): exit 2.
class MergeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One shard's population.json, read.
struct ShardTable {
  std::string dir;
  std::string file, shard;
  uint64_t seed = 0;
  int sampled = 0;
  bool interrupted = false;
  /// The table's rows, shared rather than a member document: clang-tidy's
  /// bugprone-exception-escape finds a throw below nlohmann's move, which a Json member puts
  /// in this struct's implicitly noexcept move constructor.
  std::shared_ptr<const Json> wearers;
};

ShardTable ReadTable(const std::string& dir, const Json& j) {
  ShardTable t;
  t.dir = dir;
  const std::string path = dir + "/population.json";
  if (!j.is_object() || !j.contains("file") || !j.contains("seed") ||
      !At(j, "wearers").is_array()) {
    throw MergeError(path + ": not a population table (file, seed, wearers)");
  }
  t.file = Text(j["file"]);
  t.seed = j["seed"].get<uint64_t>();
  // tables before shards had none of these: the whole population in one
  t.sampled =
      j.contains("sampled") ? j["sampled"].get<int>() : static_cast<int>(j["wearers"].size());
  t.shard = j.contains("shard") ? Text(j["shard"]) : "1/1";
  t.interrupted = True(At(j, "interrupted"));
  t.wearers = std::make_shared<const Json>(j["wearers"]);
  return t;
}

// the row of a wearer whose outcome is final (his run complete, or his start not built)
// into o; false for a wearer the shard did not get to
bool ReadRow(const Json& row, Outcome* o) {
  o->start_built = True(At(row, "start_built"));
  o->lower_leg_m = Number(At(row, "lower_leg_m"));
  o->chair_height_m = Number(At(row, "chair_height_m"));
  o->scenario = Text(At(row, "scenario"));
  o->out = Text(At(row, "out"));
  if (o->start_built && o->out.empty()) return false;  // not run (interrupted)
  if (!o->start_built) {
    o->start_error = Text(At(row, "failed"));
    return true;
  }
  o->ran = true;
  o->pass = True(At(row, "pass"));
  o->exit_code = At(row, "exit_code").get<int>();
  o->failed = Text(At(row, "failed"));
  o->replay = Text(At(row, "replay"));
  o->wall_s = std::isnan(Number(At(row, "wall_s"))) ? 0.0 : Number(At(row, "wall_s"));
  population_detail::ReadRun(o->out + "/summary.json", o);
  return true;
}

// the sampled parameters of a row, as population.json writes them, against wearer w's
void CheckSameWearer(const std::string& path, const Json& row, const Population& pop,
                     const Wearer& w) {
  const std::string id = Text(At(row, "wearer"));
  if (id != w.id) {
    throw MergeError(path + ": wearer " + std::to_string(w.index) + " is " + id + ", not " + w.id);
  }
  const Json& params = At(row, "parameters");
  for (size_t k = 0; k < pop.params.size(); ++k) {
    const bool present = params.is_object() && params.contains(pop.params[k].name);
    const Json& v = At(params, pop.params[k].name);
    // the value as WriteOutputs rounds it (6 significant digits); a NaN is written null
    const double want = json::Rounded(w.values[k], 6);
    const double got = Number(v);
    const bool same = v.is_number() ? got == want : v.is_null() && present && std::isnan(want);
    if (!same) {
      std::string message = path;
      message += ": wearer ";
      message += id;
      message += "'s ";
      message += pop.params[k].name;
      message += " is ";
      message += present ? json::Dump(v, -1) : std::string("absent");
      message += ", but ";
      message += pop.source;
      message += " samples ";
      message += json::Num(w.values[k], 6);
      message += " for him: another population or another halemu";
      throw MergeError(message);
    }
  }
}

// a wearer of a shard without a table (killed outright) whose run is complete: his outcome
// from his summary.json and the shard's batch.json, as --resume would take it
bool Recover(const std::string& dir, const Population& pop, const Wearer& w,
             const Json& manifest, Outcome* o) {
  const std::string run_dir = dir + "/runs/" + w.id;
  if (!batch::RunComplete(run_dir)) return false;
  try {
    o->scenario = population_detail::WearerScenario(pop, w, dir + "/wearers", o);
    const Json s = json::ReadFile(run_dir + "/summary.json");
    campaign_detail::RunResult r;
    r.exit_code = True(At(s, "pass")) ? kExitPass : kExitFail;
    campaign_detail::ReadSummary(run_dir + "/summary.json", {}, &r);
    o->start_built = true;
    o->ran = true;
    o->pass = r.pass;
    o->exit_code = r.exit_code;
    o->failed = r.failed;
    o->out = run_dir;
    const double wall_s = Number(At(s, "wall_time_s"));
    o->wall_s = std::isnan(wall_s) ? 0.0 : wall_s;
    const Json& command = At(At(manifest, "commands"), w.id);
    if (!command.is_null()) o->replay = Text(command);
    population_detail::ReadRun(run_dir + "/summary.json", o);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

}  // namespace

int MergePopulations(const std::string& out_arg, const std::vector<std::string>& given,
                     int64_t seed_arg) {
  const std::string out_dir = Absolute(out_arg);
  // the shards: as given, or those slurm.json names (the merge job of --slurm)
  std::vector<std::string> dirs = given;
  std::map<std::string, std::string> reasons;   // shard folder -> what the status says
  std::map<std::string, std::string> shard_of;  // shard folder -> "i/n"
  slurm::Record rec;
  std::string rec_error;
  const bool have_record = slurm::ReadRecord(out_dir, &rec, &rec_error);
  if (dirs.empty()) {
    if (!have_record) {
      log::Line(log::Level::kError)
          << "halemu population merge: no shard folders given and " << rec_error;
      return kExitBadInput;
    }
    std::string error;
    for (const slurm::ShardStatus& s : slurm::BatchStatus(out_dir, true, &error)) {
      const std::string dir = out_dir + "/" + s.dir;
      dirs.push_back(dir);
      reasons[Absolute(dir)] = s.state + ": " + s.detail;
      shard_of[Absolute(dir)] = std::to_string(s.index) + "/" + std::to_string(rec.job.tasks);
    }
  }
  auto reason = [&](const std::string& dir, const std::string& fallback) {
    const auto it = reasons.find(Absolute(dir));
    return it != reasons.end() ? it->second : fallback;
  };
  std::vector<ShardTable> tables;
  std::vector<MissingShard> missing;
  std::vector<std::string> tableless;
  try {
    for (const std::string& dir : dirs) {
      Json j;
      std::string error;
      if (!json::TryReadFile(dir + "/population.json", &j, &error)) {
        missing.push_back({shard_of[Absolute(dir)], RelativeTo(dir, out_dir),
                           reason(dir, "missing: no population.json")});
        tableless.push_back(dir);
        continue;
      }
      tables.push_back(ReadTable(dir, j));
      const ShardTable& t = tables.back();
      if (shard_of[Absolute(dir)].empty()) shard_of[Absolute(dir)] = t.shard;
      if (t.interrupted) {
        missing.push_back({t.shard, RelativeTo(dir, out_dir),
                           reason(dir, "failed: interrupted (a signal stopped it)")});
      }
    }
    // the population: the tables' (all one), else slurm.json's file and N with --seed
    std::string file;
    int sampled = 0;
    int64_t seed = seed_arg;
    for (const ShardTable& t : tables) {
      if (file.empty()) {
        file = t.file;
        sampled = t.sampled;
        if (seed < 0) seed = static_cast<int64_t>(t.seed);
      }
      if (t.file != file || t.sampled != sampled || static_cast<int64_t>(t.seed) != seed) {
        throw MergeError(t.dir + "/population.json: another population (" + t.file + ", n " +
                         std::to_string(t.sampled) + ", seed " + std::to_string(t.seed) +
                         ") than " + file + ", n " + std::to_string(sampled) + ", seed " +
                         std::to_string(seed));
      }
    }
    if (file.empty()) {
      if (!have_record || seed < 0) {
        throw MergeError("none of the " + std::to_string(dirs.size()) +
                         " shard folders has a population.json" +
                         (have_record ? " (give --seed to name the missing wearers)" : ""));
      }
      file = rec.job.file;
      sampled = static_cast<int>(rec.job.matrix_runs);
    }
    Population pop;
    try {
      pop = LoadPopulation(file);
    } catch (const std::exception& e) {
      throw MergeError(std::string("the shards' population file: ") + e.what());
    }
    const std::vector<Wearer> wearers = SampleWearers(pop, sampled, static_cast<uint64_t>(seed));
    std::vector<Outcome> res(wearers.size());
    std::vector<bool> have(wearers.size(), false);
    for (const ShardTable& t : tables) {
      const std::string path = t.dir + "/population.json";
      for (const auto& row : *t.wearers) {
        const int index = At(row, "index").get<int>();
        if (index < 0 || index >= sampled) {
          throw MergeError(path + ": wearer index " + std::to_string(index) + " outside 0.." +
                           std::to_string(sampled - 1));
        }
        CheckSameWearer(path, row, pop, wearers[static_cast<size_t>(index)]);
        Outcome o;
        if (!ReadRow(row, &o)) continue;
        if (have[static_cast<size_t>(index)]) {
          throw MergeError(path + ": wearer " + wearers[static_cast<size_t>(index)].id +
                           " is in two of the shards");
        }
        have[static_cast<size_t>(index)] = true;
        res[static_cast<size_t>(index)] = o;
      }
    }
    // a shard killed before it wrote its table: its complete runs still count
    for (const std::string& dir : tableless) {
      Json manifest;
      std::string error;
      if (!json::TryReadFile(dir + "/batch.json", &manifest, &error)) continue;
      if (!At(manifest, "runs").is_array()) continue;
      std::set<std::string> ids;
      for (const Json& id : manifest["runs"]) ids.insert(Text(id));
      for (size_t i = 0; i < wearers.size(); ++i) {
        if (have[i] || ids.count(wearers[i].id) == 0) continue;
        have[i] = Recover(dir, pop, wearers[i], manifest, &res[i]);
      }
    }
    // the wearers no shard has, with the reason their shard gives
    const int count = have_record ? rec.job.tasks : 0;
    size_t absent = 0;
    for (size_t i = 0; i < wearers.size(); ++i) {
      if (have[i]) continue;
      ++absent;
      std::string why = "in none of the shards' tables";
      if (count > 0) {
        const std::string owner =
            std::to_string(wearers[i].index % count + 1) + "/" + std::to_string(count);
        why = "shard " + owner;
        for (const MissingShard& m : missing) {
          if (m.shard == owner) why += " (" + m.dir + ") " + m.reason;
        }
      }
      res[i].absent = why;
      res[i].start_error = "not run: " + why;
      res[i].failed = res[i].start_error;
    }
    TableInfo info;
    info.seed = static_cast<uint64_t>(seed);
    info.sampled = sampled;
    info.shard = "merged";
    info.missing_shards = missing;
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    population_detail::WriteOutputs(pop, info, out_dir, wearers, res);
    population_detail::WriteJUnitTable(pop, out_dir, wearers, res);
    int passed = 0;
    for (const Outcome& o : res) passed += o.pass ? 1 : 0;
    if (absent > 0) {
      log::Line line(log::Level::kError);
      line << "halemu population merge: " << absent << " of " << wearers.size()
           << " wearers are in none of the shards' tables";
      for (const MissingShard& m : missing) {
        line << "\n  " << (m.shard.empty() ? "" : "shard " + m.shard + " ") << m.dir << ": "
             << m.reason;
      }
    }
    std::cout << "halemu population merge: " << pop.name << ": " << passed << " of "
              << wearers.size() << " passed, " << absent << " missing, from " << dirs.size()
              << " shards -> " << out_dir << "/population.csv, population.json, "
              << "population.junit.xml, report.html" << std::endl;
    return passed == static_cast<int>(wearers.size()) ? kExitPass : kExitFail;
  } catch (const MergeError& e) {
    log::Line(log::Level::kError) << "halemu population merge: " << e.what();
    return kExitBadInput;
  } catch (const nlohmann::json::exception& e) {
    log::Line(log::Level::kError) << "halemu population merge: not a population.json: " << e.what();
    return kExitBadInput;
  }
}

}  // namespace halemu::emu
