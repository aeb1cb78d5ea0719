// SPDX-License-Identifier: MIT
#include "halemu/emu/app/campaign.hpp"

#include <signal.h>
#include <time.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "halemu/emu/app/child_process.hpp"
#include "halemu/emu/app/run.hpp"
#include "halemu/emu/json_text.hpp"
#include "halemu/emu/report/report.hpp"
#include "halemu/emu/scenario.hpp"
#include "halemu/emu/schema_versions.hpp"

namespace halemu::emu {

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kTriggerKeys[] = {"at_s",  "on_phase",  "after_s",
                                    "joint", "below_deg", "above_deg"};

std::string At(const std::string& source, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? source : source + ":" + std::to_string(m.line + 1);
}

[[noreturn]] void Fail(const std::string& source, const YAML::Node& n, const std::string& key,
                       const std::string& what) {
  throw CampaignError(At(source, n) + ": " + key + ": " + what);
}

std::string Scalar(const std::string& source, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) Fail(source, n, key, "expected a single value");
  return n.Scalar();
}

using TriggerForms = std::vector<std::vector<std::pair<std::string, std::string>>>;

/// A list of trigger forms, each a map of trigger keys.
TriggerForms ParseTriggers(const std::string& source, const YAML::Node& list,
                           const std::string& at) {
  if (!list.IsSequence()) Fail(source, list, at, "expected a list");
  TriggerForms forms;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node t = list[i];
    const std::string key = at + "[" + std::to_string(i) + "]";
    if (!t.IsMap()) Fail(source, t, key, "expected a map such as {on_phase: 1, after_s: 0.4}");
    std::vector<std::pair<std::string, std::string>> form;
    for (const auto& kv : t) {
      const std::string k = kv.first.Scalar();
      if (std::find(std::begin(kTriggerKeys), std::end(kTriggerKeys), k) ==
          std::end(kTriggerKeys)) {
        Fail(source, kv.first, key + "." + k,
             "not a trigger key (at_s, on_phase, after_s, joint, below_deg, above_deg)");
      }
      form.emplace_back(k, Scalar(source, kv.second, key + "." + k));
    }
    forms.push_back(form);
  }
  return forms;
}

/// A fault map: each value a scalar or a list of scalars (an axis); `scenarios` restricts
/// the entry to some of the campaign's scenarios.
CampaignFault ParseFaultEntry(const std::string& source, const YAML::Node& n,
                              const std::string& key,
                              const std::vector<std::string>& /*scenarios*/) {
  if (!n.IsMap()) Fail(source, n, key, "expected a map such as {id: S2, target: knee_l}");
  CampaignFault f;
  f.line = n.Mark().is_null() ? 0 : n.Mark().line + 1;
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string k = kv.first.Scalar();
    if (!seen.insert(k).second) Fail(source, kv.first, key + "." + k, "duplicate key");
    if (k == "scenarios") {
      // relative to the campaign file, and one of the campaign's scenarios
      const fs::path dir = fs::path(source).parent_path();
      const YAML::Node list =
          kv.second.IsSequence()
              ? kv.second
              : YAML::Node(std::vector<std::string>{Scalar(source, kv.second, key + ".scenarios")});
      for (const auto& v : list) {
        fs::path p(Scalar(source, v, key + ".scenarios"));
        if (p.is_relative()) p = dir / p;
        if (!fs::is_regular_file(p))
          Fail(source, v, key + ".scenarios", "file '" + p.string() + "' does not exist");
        f.only_scenarios.push_back(fs::absolute(p).lexically_normal().string());
      }
      continue;
    }
    std::vector<std::string> values;
    if (kv.second.IsSequence()) {
      if (kv.second.size() == 0) Fail(source, kv.second, key + "." + k, "an empty list");
      for (const auto& v : kv.second) values.push_back(Scalar(source, v, key + "." + k));
    } else {
      values.push_back(Scalar(source, kv.second, key + "." + k));
    }
    f.keys.emplace_back(k, values);
  }
  return f;
}

bool HasTrigger(const CampaignFault& f) {
  for (const auto& kv : f.keys) {
    for (const char* t : kTriggerKeys) {
      if (kv.first == t) return true;
    }
  }
  return false;
}

/// Every combination of a fault entry's values, as key=value,... texts.
std::vector<std::string> Combinations(const CampaignFault& f) {
  std::vector<std::string> out{""};
  for (const auto& kv : f.keys) {
    std::vector<std::string> next;
    for (const std::string& prefix : out) {
      for (const std::string& v : kv.second) {
        next.push_back(prefix + (prefix.empty() ? "" : ",") + kv.first + "=" + v);
      }
    }
    out.swap(next);
  }
  return out;
}

std::string TriggerText(const std::vector<std::pair<std::string, std::string>>& t) {
  std::string s;
  for (const auto& kv : t) s += (s.empty() ? "" : ",") + kv.first + "=" + kv.second;
  return s;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// the shared JSON text (emulator/json); the campaign's figures have 6 significant digits
std::string Json(const std::string& s) { return json::Str(s); }
std::string Num(double v) { return json::Num(v, 6); }

uint64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

std::atomic<int> g_campaign_signal{0};
extern "C" void OnCampaignSignal(int signo) { g_campaign_signal.store(signo); }

/// The outcome of one run, from its summary.json.
struct RunResult {
  CampaignRun run;
  bool pass = false;
  int exit_code = -1;
  std::string failed;                  ///< failed verdicts and failures, "; "-separated
  /// the nominal-only verdicts this (fault) run was not judged by, each "name: pass|fail"
  std::string not_judged;
  double detection_latency_s = kNaN;   ///< the first fault's
  double first_seen_latency_s = kNaN;  ///< the first fault's
  double wall_s = 0.0;
  std::string command;
  std::string out_dir;
};

double NodeNumber(const YAML::Node& n) {
  if (!n || !n.IsScalar() || n.Scalar() == "null") return kNaN;
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    return kNaN;
  }
}

/// Reads a run's summary.json into `r`, judged by JudgeRun.
void ReadSummary(const std::string& path, const std::vector<std::string>& not_judged,
                 RunResult* r) {
  YAML::Node s;
  try {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("no file");
    std::stringstream text;
    text << in.rdbuf();
    const RunJudgement j = JudgeRun(text.str(), r->exit_code, !r->run.faults.empty(), not_judged);
    r->pass = j.pass;
    r->failed = j.failed;
    r->not_judged = j.not_judged;
    s = YAML::Load(text.str());
  } catch (const std::exception&) {
    r->failed = "no summary.json (halemu exit " + std::to_string(r->exit_code) + ", see the log)";
    return;
  }
  if (s["faults"] && s["faults"].IsSequence() && s["faults"].size() > 0) {
    r->detection_latency_s = NodeNumber(s["faults"][0]["detection_latency_s"]);
    r->first_seen_latency_s = NodeNumber(s["faults"][0]["first_seen_latency_s"]);
  }
  if (s["command_line"]) r->command = s["command_line"].Scalar();
}

/// Per group (fault id, trigger): runs, passes, detection latencies.
struct Group {
  int runs = 0;
  int passed = 0;
  std::vector<double> detection_s;
};

std::string FaultIds(const CampaignRun& run) {
  std::string ids;
  for (const std::string& f : run.faults) {
    const size_t a = f.find("id=");
    const std::string id = a == std::string::npos ? "?" : f.substr(a + 3, f.find(',', a) - a - 3);
    ids += (ids.empty() ? "" : "+") + id;
  }
  return ids.empty() ? "nominal" : ids;
}

/// What campaign.json says about the campaign besides its rows.
struct CampaignInfo {
  std::string name;
  std::string file;   ///< the campaign file, absolute
  std::string shard;  ///< "i/n", or "merged"
  size_t total = 0;   ///< runs in the whole matrix
  size_t runs = 0;    ///< runs this table should have
  bool interrupted = false;
};

/// campaign.csv, campaign.json and report.md for `results` (sorted by index) in `out`;
/// prints the report; returns true when every run passed and none is missing.
bool WriteCampaignOutputs(const std::string& out, const CampaignInfo& info,
                          const std::vector<RunResult>& results) {
  // campaign.csv: one row per run
  {
    std::ofstream csv(out + "/campaign.csv");
    csv << "run,index,scenario,seed,faults,fault_ids,trigger,pass,exit_code,failed_verdicts,"
           "detection_latency_s,first_seen_latency_s,wall_s,out,command,not_judged\n";
    for (const RunResult& r : results) {
      std::string faults;
      for (const std::string& f : r.run.faults) faults += (faults.empty() ? "" : " + ") + f;
      csv << r.run.id << "," << r.run.index << ","
          << CsvField(fs::path(r.run.scenario).filename().string()) << "," << r.run.seed << ","
          << CsvField(faults) << "," << FaultIds(r.run) << "," << CsvField(r.run.trigger) << ","
          << (r.pass ? "true" : "false") << "," << r.exit_code << "," << CsvField(r.failed) << ","
          << Num(r.detection_latency_s) << "," << Num(r.first_seen_latency_s) << ","
          << Num(r.wall_s) << "," << CsvField(r.out_dir) << "," << CsvField(r.command) << ","
          << CsvField(r.not_judged) << "\n";
    }
  }
  // groups: pass rate per fault class and per trigger, detection distributions
  std::map<std::string, Group> by_fault, by_trigger;
  for (const RunResult& r : results) {
    for (Group* g :
         {&by_fault[FaultIds(r.run)], &by_trigger[r.run.trigger.empty() ? "-" : r.run.trigger]}) {
      ++g->runs;
      g->passed += r.pass ? 1 : 0;
      g->detection_s.push_back(r.detection_latency_s);
    }
  }
  auto groups_json = [](const std::map<std::string, Group>& groups) {
    std::string s = "{";
    bool first = true;
    for (const auto& [name, g] : groups) {
      s += std::string(first ? "" : ",") + "\n    " + Json(name) +
           ": {\"runs\": " + std::to_string(g.runs) + ", \"passed\": " + std::to_string(g.passed) +
           ", \"detection_p50_s\": " + Num(Quantile(g.detection_s, 0.5)) +
           ", \"detection_p99_s\": " + Num(Quantile(g.detection_s, 0.99)) +
           ", \"detection_max_s\": " + Num(Quantile(g.detection_s, 1.0)) + "}";
      first = false;
    }
    return s + "\n  }";
  };
  int failed = 0;
  for (const RunResult& r : results) failed += r.pass ? 0 : 1;
  const bool all_pass = failed == 0 && results.size() == info.runs && !info.interrupted;
  {
    std::ofstream js(out + "/campaign.json");
    js << "{\n  \"schema_version\": " << kCampaignSchemaVersion
       << ",\n  \"name\": " << Json(info.name) << ",\n  \"campaign_file\": " << Json(info.file)
       << ",\n  \"shard\": " << Json(info.shard) << ",\n  \"matrix_runs\": " << info.total
       << ",\n  \"runs\": " << info.runs << ",\n  \"completed\": " << results.size()
       << ",\n  \"failed\": " << failed
       << ",\n  \"interrupted\": " << (info.interrupted ? "true" : "false")
       << ",\n  \"pass\": " << (all_pass ? "true" : "false")
       << ",\n  \"by_fault\": " << groups_json(by_fault)
       << ",\n  \"by_trigger\": " << groups_json(by_trigger) << ",\n  \"rows\": [";
    for (size_t i = 0; i < results.size(); ++i) {
      const RunResult& r = results[i];
      std::string faults = "[";
      for (size_t k = 0; k < r.run.faults.size(); ++k)
        faults += (k ? ", " : "") + Json(r.run.faults[k]);
      js << (i ? "," : "") << "\n    {\"run\": " << Json(r.run.id) << ", \"index\": " << r.run.index
         << ", \"scenario\": " << Json(r.run.scenario) << ", \"seed\": " << r.run.seed
         << ", \"faults\": " << faults << "], \"trigger\": " << Json(r.run.trigger)
         << ", \"pass\": " << (r.pass ? "true" : "false") << ", \"exit_code\": " << r.exit_code
         << ", \"failed\": " << Json(r.failed)
         << ", \"detection_latency_s\": " << Num(r.detection_latency_s)
         << ", \"first_seen_latency_s\": " << Num(r.first_seen_latency_s)
         << ", \"wall_s\": " << Num(r.wall_s) << ", \"out\": " << Json(r.out_dir)
         << ", \"command\": " << Json(r.command)
         << ", \"not_judged\": " << Json(r.not_judged) << "}";
    }
    js << "\n  ]\n}\n";
  }
  // the report: failing runs first, then the pass rates and detection times
  std::ostringstream rep;
  rep << "# Campaign " << info.name << "\n\n"
      << results.size() << " runs (shard " << info.shard << " of " << info.total << "), " << failed
      << " failed.\n\n";
  if (failed > 0) {
    rep << "## Failing runs\n\n| run | faults | trigger | failed | replay "
           "|\n|---|---|---|---|---|\n";
    for (const RunResult& r : results) {
      if (r.pass) continue;
      std::string faults;
      for (const std::string& f : r.run.faults) faults += (faults.empty() ? "" : " + ") + f;
      rep << "| " << r.run.id << " | " << (faults.empty() ? "nominal" : faults) << " | "
          << r.run.trigger << " | " << r.failed << " | `" << r.command << "` |\n";
    }
    rep << "\n";
  }
  // the fault runs judged without the nominal-only verdicts, shown row by row
  {
    int rows = 0, only = 0;
    std::string table;
    for (const RunResult& r : results) {
      if (r.not_judged.empty()) continue;
      ++rows;
      if (r.not_judged.find(": fail") != std::string::npos) ++only;
      std::string faults;
      for (const std::string& f : r.run.faults) faults += (faults.empty() ? "" : " + ") + f;
      table += "| " + r.run.id + " | " + faults + " | " + r.run.trigger + " | " + r.not_judged +
               " | " + (r.pass ? "pass" : "FAIL") + " |\n";
    }
    if (rows > 0) {
      rep << "## Fault runs not judged by nominal-only verdicts\n\n" << rows
          << " fault runs are judged by the safety verdicts and their reaction's end state, not "
             "by the scenario's nominal_only_verdicts (campaign file; docs/faults.md); in "
          << only << " of them such a verdict failed.\n\n| run | faults | trigger | not judged "
             "| pass |\n|---|---|---|---|---|\n"
          << table << "\n";
    }
  }
  for (const auto& [title, groups] :
       {std::make_pair("fault class", &by_fault), std::make_pair("trigger", &by_trigger)}) {
    rep << "## Pass rate per " << title << "\n\n| " << title
        << " | runs | passed | detection p50 (s) | p99 (s) | max (s) "
           "|\n|---|---:|---:|---:|---:|---:|\n";
    for (const auto& [name, g] : *groups) {
      rep << "| " << name << " | " << g.runs << " | " << g.passed << " | "
          << Num(Quantile(g.detection_s, 0.5)) << " | " << Num(Quantile(g.detection_s, 0.99))
          << " | " << Num(Quantile(g.detection_s, 1.0)) << " |\n";
    }
    rep << "\n";
  }
  {
    std::ofstream md(out + "/report.md");
    md << rep.str();
  }
  // the page: the pass-rate matrix with links to each run's report (from campaign.json)
  std::cout << rep.str();
  const bool page = report::WriteCampaignReport(out, std::cout, std::cerr);
  std::cout << "halemu campaign: " << (all_pass ? "PASS" : "FAIL") << " -> " << out
            << "/campaign.csv, campaign.json, report.md" << (page ? ", report.html" : "")
            << std::endl;
  return all_pass;
}

}  // namespace

double Quantile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

Campaign ParseCampaign(const std::string& text, const std::string& source) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw CampaignError(source + ":" + std::to_string(e.mark.line + 1) +
                        ": YAML syntax error: " + e.msg);
  }
  if (!doc.IsMap()) throw CampaignError(source + ": expected a map (name, scenarios, faults, ...)");
  Campaign c;
  c.source = source;
  c.name = fs::path(source).stem().string();
  const fs::path dir = fs::path(source).parent_path();
  const std::set<std::string> known{"name",     "description",          "scenarios",
                                    "seeds",    "faults",               "pairs",
                                    "triggers", "nominal",              "run_args",
                                    "nominal_only_verdicts"};
  for (const auto& kv : doc) {
    const std::string k = kv.first.Scalar();
    if (known.count(k) == 0) {
      Fail(source, kv.first, k,
           "unknown key (allowed: name, description, scenarios, seeds, faults, pairs, triggers, "
           "nominal, run_args, nominal_only_verdicts)");
    }
  }
  if (doc["name"]) c.name = Scalar(source, doc["name"], "name");
  // verdicts of the nominal scenario a fault run is not judged by (only these may be listed:
  // the safety verdicts, the oracle's falls and the fault's own checks always judge)
  if (doc["nominal_only_verdicts"]) {
    const YAML::Node n = doc["nominal_only_verdicts"];
    if (!n.IsSequence()) Fail(source, n, "nominal_only_verdicts", "expected a list of verdict names");
    for (const auto& v : n) {
      const std::string name = Scalar(source, v, "nominal_only_verdicts");
      if (name != "seated_at_end" && name != "standing_reached_by_s") {
        Fail(source, v, "nominal_only_verdicts",
             "'" + name + "' is not a nominal-only verdict (allowed: seated_at_end, "
             "standing_reached_by_s)");
      }
      c.nominal_only_verdicts.push_back(name);
    }
  }
  // scenarios, relative to the campaign file
  const YAML::Node sc = doc["scenarios"];
  if (!sc || !sc.IsSequence() || sc.size() == 0) {
    throw CampaignError(source + ": scenarios: required, a list of scenario files");
  }
  for (const auto& s : sc) {
    // a file, or {file: F, triggers: [...]}: that scenario's own trigger phases
    const bool with_triggers = s.IsMap();
    if (with_triggers) {
      for (const auto& kv : s) {
        if (kv.first.Scalar() != "file" && kv.first.Scalar() != "triggers") {
          Fail(source, kv.first, "scenarios." + kv.first.Scalar(),
               "unknown key (allowed: file, triggers)");
        }
      }
      if (!s["file"]) Fail(source, s, "scenarios.file", "missing");
    }
    const YAML::Node file = with_triggers ? s["file"] : s;
    fs::path p(Scalar(source, file, "scenarios"));
    if (p.is_relative()) p = dir / p;
    if (!fs::is_regular_file(p))
      Fail(source, file, "scenarios", "file '" + p.string() + "' does not exist");
    c.scenarios.push_back(fs::absolute(p).lexically_normal().string());
    if (with_triggers && s["triggers"]) {
      c.scenario_triggers[c.scenarios.back()] =
          ParseTriggers(source, s["triggers"], "scenarios.triggers");
    }
  }
  // seeds
  if (doc["seeds"]) {
    c.seeds.clear();
    if (!doc["seeds"].IsSequence())
      Fail(source, doc["seeds"], "seeds", "expected a list of whole numbers");
    for (const auto& s : doc["seeds"]) {
      try {
        c.seeds.push_back(s.as<uint64_t>());
      } catch (const YAML::Exception&) {
        Fail(source, s, "seeds", "expected a whole number in [0, 2^64-1]");
      }
    }
    if (c.seeds.empty()) Fail(source, doc["seeds"], "seeds", "an empty list");
  }
  // faults, pairs, triggers
  if (doc["faults"]) {
    if (!doc["faults"].IsSequence()) Fail(source, doc["faults"], "faults", "expected a list");
    for (size_t i = 0; i < doc["faults"].size(); ++i) {
      c.faults.push_back(ParseFaultEntry(source, doc["faults"][i],
                                         "faults[" + std::to_string(i) + "]", c.scenarios));
    }
  }
  if (doc["pairs"]) {
    if (!doc["pairs"].IsSequence()) Fail(source, doc["pairs"], "pairs", "expected a list of pairs");
    for (size_t i = 0; i < doc["pairs"].size(); ++i) {
      const YAML::Node p = doc["pairs"][i];
      const std::string key = "pairs[" + std::to_string(i) + "]";
      if (!p.IsSequence() || p.size() != 2) Fail(source, p, key, "expected two fault maps");
      c.pairs.push_back({ParseFaultEntry(source, p[0], key + "[0]", c.scenarios),
                         ParseFaultEntry(source, p[1], key + "[1]", c.scenarios)});
    }
  }
  if (doc["triggers"]) c.triggers = ParseTriggers(source, doc["triggers"], "triggers");
  if (doc["nominal"]) {
    const std::string v = Scalar(source, doc["nominal"], "nominal");
    if (v != "true" && v != "false")
      Fail(source, doc["nominal"], "nominal", "expected true or false");
    c.nominal = v == "true";
  }
  if (doc["run_args"]) {
    if (!doc["run_args"].IsSequence())
      Fail(source, doc["run_args"], "run_args", "expected a list of arguments");
    for (const auto& a : doc["run_args"]) {
      const std::string arg = Scalar(source, a, "run_args");
      for (const char* reserved : {"--out", "--seed", "--bus", "--fault", "--firmware"}) {
        if (arg == reserved)
          Fail(source, a, "run_args", arg + " is set by the campaign for each run");
      }
      c.run_args.push_back(arg);
    }
  }
  if (c.faults.empty() && c.pairs.empty() && !c.nominal) {
    throw CampaignError(source + ": nothing to run (no faults, no pairs, nominal: false)");
  }
  return c;
}

RunJudgement JudgeRun(const std::string& summary_text, int exit_code, bool fault_run,
                      const std::vector<std::string>& nominal_only) {
  const YAML::Node s = YAML::Load(summary_text);
  RunJudgement j;
  j.pass = s["pass"] && s["pass"].Scalar() == "true" && exit_code == 0;
  const auto excluded = [&](const std::string& name) {
    return fault_run &&
           std::find(nominal_only.begin(), nominal_only.end(), name) != nominal_only.end();
  };
  bool judged_ok = true;
  // the verdicts: a fault run's nominal-only ones are listed with their outcome, not judged
  if (s["verdicts"]) {
    for (const auto& v : s["verdicts"]) {
      const std::string name = v["name"].Scalar();
      const bool ok = !v["pass"] || v["pass"].Scalar() == "true";
      if (excluded(name)) {
        j.not_judged += (j.not_judged.empty() ? "" : "; ") + name + (ok ? ": pass" : ": fail");
        continue;
      }
      if (!ok) {
        j.failed += (j.failed.empty() ? "" : "; ") + name;
        judged_ok = false;
      }
    }
  }
  // failures other than verdicts (deadline misses, a firmware that died) always judge
  if (s["failures"]) {
    for (const auto& f : s["failures"]) {
      const std::string t = f.Scalar();
      if (t.rfind("verdict ", 0) == 0) continue;  // listed above
      j.failed += (j.failed.empty() ? "" : "; ") + t.substr(0, t.find('\n'));
      judged_ok = false;
    }
  }
  // a fault run: exit 1 ("a criterion failed") may be only a verdict it is not judged by
  if (fault_run && !j.not_judged.empty()) {
    j.pass = judged_ok && (exit_code == 0 || exit_code == 1);
  }
  return j;
}

Campaign LoadCampaign(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CampaignError(path + ": cannot open the campaign file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseCampaign(text.str(), path);
}

std::vector<CampaignRun> ExpandCampaign(const Campaign& c) {
  std::vector<CampaignRun> runs;
  // one entry x each trigger form (or its own trigger)
  struct Case {
    std::vector<std::string> faults;
    std::string trigger;
    std::vector<std::string> only;  // scenarios it runs in (empty: all)
  };
  auto with_triggers = [&](const std::vector<CampaignFault>& entries, const TriggerForms& triggers,
                           std::vector<Case>* out) {
    std::vector<std::string> only;
    for (const CampaignFault& e : entries)
      only.insert(only.end(), e.only_scenarios.begin(), e.only_scenarios.end());
    // value combinations of each entry, then their cartesian product (pairs)
    std::vector<std::vector<std::string>> sets{{}};
    for (const CampaignFault& e : entries) {
      std::vector<std::vector<std::string>> next;
      for (const auto& set : sets) {
        for (const std::string& combo : Combinations(e)) {
          auto s = set;
          s.push_back(combo);
          next.push_back(s);
        }
      }
      sets.swap(next);
    }
    const bool own = std::all_of(entries.begin(), entries.end(), HasTrigger);
    for (const auto& set : sets) {
      if (own || triggers.empty()) {
        out->push_back(Case{set, own ? "(own)" : "", only});
        continue;
      }
      for (const auto& form : triggers) {
        const std::string t = TriggerText(form);
        std::vector<std::string> faults;
        for (size_t i = 0; i < set.size(); ++i) {
          faults.push_back(HasTrigger(entries[i]) ? set[i] : set[i] + "," + t);
        }
        out->push_back(Case{faults, t, only});
      }
    }
  };
  // the cases with a scenario's trigger forms (its own, else the campaign's)
  auto cases_for = [&](const std::string& scenario) {
    const auto it = c.scenario_triggers.find(scenario);
    const TriggerForms& triggers = it != c.scenario_triggers.end() ? it->second : c.triggers;
    std::vector<Case> cases;
    if (c.nominal) cases.push_back(Case{});
    for (const CampaignFault& f : c.faults) with_triggers({f}, triggers, &cases);
    for (const auto& pair : c.pairs) with_triggers(pair, triggers, &cases);
    return cases;
  };
  // the campaign's scenarios, then those only some entries name
  std::vector<std::string> all = c.scenarios;
  for (const Case& cs : cases_for("")) {
    for (const std::string& s : cs.only) {
      if (std::find(all.begin(), all.end(), s) == all.end()) all.push_back(s);
    }
  }
  for (const std::string& scenario : all) {
    const bool default_scenario =
        std::find(c.scenarios.begin(), c.scenarios.end(), scenario) != c.scenarios.end();
    const std::vector<Case> cases = cases_for(scenario);
    for (uint64_t seed : c.seeds) {
      for (const auto& cs : cases) {
        const bool here =
            cs.only.empty() ? default_scenario
                            : std::find(cs.only.begin(), cs.only.end(), scenario) != cs.only.end();
        if (!here) continue;
        CampaignRun r;
        r.index = static_cast<int>(runs.size());
        char id[16];
        std::snprintf(id, sizeof id, "r%04d", r.index);
        r.id = id;
        r.scenario = scenario;
        r.seed = seed;
        r.faults = cs.faults;
        r.trigger = cs.trigger;
        runs.push_back(r);
      }
    }
  }
  return runs;
}

std::vector<CampaignRun> SelectShard(const std::vector<CampaignRun>& runs, int i, int n) {
  std::vector<CampaignRun> out;
  for (const CampaignRun& r : runs) {
    if (r.index % n == i - 1) out.push_back(r);
  }
  return out;
}

bool ParseShard(const std::string& text, int* i, int* n, std::string* error) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t used = 0;
    *i = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("i");
    *n = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("n");
  } catch (const std::exception&) {
    *error = "--shard " + text + ": expected i/n, e.g. 2/4";
    return false;
  }
  if (*n < 1 || *n > 10000 || *i < 1 || *i > *n) {
    *error = "--shard " + text + ": need 1 <= i <= n <= 10000";
    return false;
  }
  return true;
}

int RunCampaign(const CampaignOptions& opt) {
  // the matrix, checked completely before anything runs
  Campaign campaign;
  std::vector<CampaignRun> runs;
  size_t total = 0;
  try {
    campaign = LoadCampaign(opt.campaign_path);
    const std::vector<CampaignRun> all = ExpandCampaign(campaign);
    total = all.size();
    runs = SelectShard(all, opt.shard_index, opt.shard_count);
    std::map<std::string, Scenario> scenarios;
    for (const CampaignRun& r : all) {
      if (scenarios.count(r.scenario) == 0) scenarios[r.scenario] = LoadScenario(r.scenario);
    }
    std::set<std::string> checked;
    for (const CampaignRun& r : all) {
      for (size_t k = 0; k < r.faults.size(); ++k) {
        if (!checked.insert(r.scenario + "|" + r.faults[k]).second) continue;
        try {
          const FaultSpec f = ParseFaultArgument(r.faults[k], "fault '" + r.faults[k] + "'");
          CheckFaultApplicable(scenarios[r.scenario], f);
        } catch (const ScenarioError& e) {
          throw CampaignError(campaign.source + ": run " + r.id + " (" + r.scenario +
                              "): " + e.what());
        }
      }
    }
  } catch (const CampaignError& e) {
    std::cerr << "halemu campaign: " << e.what() << std::endl;
    return kExitBadInput;
  } catch (const ScenarioError& e) {
    std::cerr << "halemu campaign: bad scenario: " << e.what() << std::endl;
    return kExitBadInput;
  }
  if (opt.jobs < 1) {
    std::cerr << "halemu campaign: --jobs must be >= 1" << std::endl;
    return kExitBadInput;
  }
  const std::string out =
      fs::absolute(opt.out_dir.empty() ? "campaigns/" + campaign.name : opt.out_dir)
          .lexically_normal()
          .string();
  if (opt.out_dir_result != nullptr) *opt.out_dir_result = out;
  std::error_code ec;
  fs::create_directories(out + "/runs", ec);
  if (ec) {
    std::cerr << "halemu campaign: cannot create " << out << "/runs: " << ec.message() << std::endl;
    return kExitBadInput;
  }
  std::cout << "halemu campaign: " << campaign.name << ": " << runs.size() << " of " << total
            << " runs (shard " << opt.shard_index << "/" << opt.shard_count << "), " << opt.jobs
            << " in parallel -> " << out << std::endl;

  // Ctrl-C / SIGTERM: stop the running children, keep what finished
  struct sigaction sa {};
  sa.sa_handler = OnCampaignSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  struct Running {
    CampaignRun run;
    std::unique_ptr<ChildProcess> child;
    uint64_t start_ns = 0;
  };
  std::vector<Running> running;
  std::vector<RunResult> results;
  size_t next = 0;
  int failed = 0;
  const uint64_t t0 = NowNs();
  uint64_t last_progress = 0;
  while ((next < runs.size() || !running.empty())) {
    // start runs while cores are free
    while (g_campaign_signal.load() == 0 && next < runs.size() &&
           running.size() < static_cast<size_t>(opt.jobs)) {
      const CampaignRun& r = runs[next++];
      const std::string dir = out + "/runs/" + r.id;
      std::vector<std::string> args{"run", r.scenario, "--seed",    std::to_string(r.seed), "--out",
                                    dir,   "--bus",    "userspace", "--no-progress"};
      if (!opt.firmware_path.empty()) {
        args.push_back("--firmware");
        args.push_back(opt.firmware_path);
      }
      args.insert(args.end(), campaign.run_args.begin(), campaign.run_args.end());
      for (const std::string& f : r.faults) {
        args.push_back("--fault");
        args.push_back(f);
      }
      Running job;
      job.run = r;
      job.child = std::make_unique<ChildProcess>();
      job.start_ns = NowNs();
      const std::string log = out + "/runs/" + r.id + ".log";
      std::remove(log.c_str());
      std::string error;
      if (!job.child->Start(opt.self_path, args, log, &error)) {
        RunResult res;
        res.run = r;
        res.failed = "cannot start halemu: " + error;
        results.push_back(res);
        ++failed;
        continue;
      }
      running.push_back(std::move(job));
    }
    if (g_campaign_signal.load() != 0) {
      for (auto& j : running) j.child->Stop(5000);
    }
    // collect the runs that ended
    for (auto it = running.begin(); it != running.end();) {
      if (it->child->Running()) {
        ++it;
        continue;
      }
      RunResult res;
      res.run = it->run;
      res.exit_code = it->child->Signal() == 0 ? it->child->ExitCode() : -1;
      res.wall_s = static_cast<double>(NowNs() - it->start_ns) * 1e-9;
      res.out_dir = out + "/runs/" + it->run.id;
      ReadSummary(res.out_dir + "/summary.json", campaign.nominal_only_verdicts, &res);
      if (res.command.empty())
        res.command = "halemu run " + it->run.scenario + " (see " + res.out_dir + ".log)";
      if (!res.pass) ++failed;
      results.push_back(res);
      it = running.erase(it);
    }
    if (g_campaign_signal.load() != 0 && running.empty()) break;
    // progress: done / failed / ETA
    const uint64_t now = NowNs();
    if (opt.progress &&
        (now - last_progress > 2000000000ULL || (next >= runs.size() && running.empty()))) {
      last_progress = now;
      const double elapsed = static_cast<double>(now - t0) * 1e-9;
      const size_t done = results.size();
      const double eta =
          done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(runs.size() - done)
                   : kNaN;
      std::fprintf(
          stderr, "halemu campaign: %zu/%zu done, %d failed, %.0f s elapsed, ETA %s\n", done,
          runs.size(), failed, elapsed,
          std::isfinite(eta) ? (std::to_string(static_cast<int>(eta + 0.5)) + " s").c_str() : "?");
    }
    if (!running.empty()) usleep(20000);
  }
  std::sort(results.begin(), results.end(),
            [](const RunResult& a, const RunResult& b) { return a.run.index < b.run.index; });

  CampaignInfo info;
  info.name = campaign.name;
  info.file = fs::absolute(opt.campaign_path).string();
  info.shard = std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count);
  info.total = total;
  info.runs = runs.size();
  info.interrupted = g_campaign_signal.load() != 0;
  const bool all_pass = WriteCampaignOutputs(out, info, results);
  return all_pass ? kExitPass : kExitFail;
}

int MergeCampaigns(const std::string& out_dir, const std::vector<std::string>& dirs) {
  // every shard's rows, checked to come from one matrix, each run once
  CampaignInfo info;
  info.shard = "merged";
  std::vector<RunResult> results;
  std::set<int> seen;
  try {
    for (const std::string& dir : dirs) {
      const std::string path = dir + "/campaign.json";
      YAML::Node j;
      try {
        j = YAML::LoadFile(path);
      } catch (const std::exception& e) {
        throw CampaignError(path + ": cannot read: " + e.what());
      }
      const std::string name = j["name"].Scalar(), file = j["campaign_file"].Scalar();
      const size_t total = j["matrix_runs"].as<size_t>();
      if (info.name.empty()) {
        info.name = name;
        info.file = file;
        info.total = total;
      } else if (name != info.name || file != info.file || total != info.total) {
        throw CampaignError(path + ": another campaign (" + name + ", " + file + ", " +
                            std::to_string(total) + " runs) than " + dirs.front() + "'s");
      }
      info.interrupted = info.interrupted || j["interrupted"].Scalar() == "true";
      for (const auto& row : j["rows"]) {
        RunResult r;
        r.run.id = row["run"].Scalar();
        r.run.index = row["index"].as<int>();
        r.run.scenario = row["scenario"].Scalar();
        r.run.seed = row["seed"].as<uint64_t>();
        for (const auto& f : row["faults"]) r.run.faults.push_back(f.Scalar());
        r.run.trigger = row["trigger"].Scalar();
        r.pass = row["pass"].Scalar() == "true";
        r.exit_code = row["exit_code"].as<int>();
        r.failed = row["failed"].Scalar();
        r.detection_latency_s = NodeNumber(row["detection_latency_s"]);
        r.first_seen_latency_s = NodeNumber(row["first_seen_latency_s"]);
        r.wall_s = NodeNumber(row["wall_s"]);
        r.out_dir = row["out"].Scalar();
        r.command = row["command"].Scalar();
        if (row["not_judged"]) r.not_judged = row["not_judged"].Scalar();
        if (!seen.insert(r.run.index).second) {
          throw CampaignError(path + ": run " + r.run.id + " is in two of the shards");
        }
        results.push_back(r);
      }
    }
  } catch (const CampaignError& e) {
    std::cerr << "halemu campaign merge: " << e.what() << std::endl;
    return kExitBadInput;
  } catch (const YAML::Exception& e) {
    std::cerr << "halemu campaign merge: not a campaign.json: " << e.what() << std::endl;
    return kExitBadInput;
  }
  std::sort(results.begin(), results.end(),
            [](const RunResult& a, const RunResult& b) { return a.run.index < b.run.index; });
  info.runs = info.total;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (results.size() < info.total) {
    std::cerr << "halemu campaign merge: " << info.total - results.size() << " of " << info.total
              << " runs are in none of the shards" << std::endl;
  }
  return WriteCampaignOutputs(out_dir, info, results) ? kExitPass : kExitFail;
}

}  // namespace halemu::emu
