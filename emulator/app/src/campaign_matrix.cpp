// SPDX-License-Identifier: MIT
// The campaign file and its matrix (campaign.hpp): parsing with file:line errors, the
// expansion into runs, the shards, the judgement of one run from its summary.json.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "halemu/emu/app/batch.hpp"
#include "halemu/emu/app/campaign.hpp"
#include "halemu/emu/json.hpp"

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
  // (a text that is not JSON throws json::JsonError, a std::runtime_error)
  const json::Json s = json::Parse(summary_text, "summary.json");
  auto is_true = [](const json::Json& o, const char* key) {
    const auto it = o.find(key);
    return it != o.end() && it->is_boolean() && it->get<bool>();
  };
  auto text = [](const json::Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
  RunJudgement j;
  j.pass = s.is_object() && is_true(s, "pass") && exit_code == 0;
  const auto excluded = [&](const std::string& name) {
    return fault_run &&
           std::find(nominal_only.begin(), nominal_only.end(), name) != nominal_only.end();
  };
  bool judged_ok = true;
  const json::Json none = json::Json::array();
  const json::Json& verdicts = s.is_object() && s.contains("verdicts") ? s["verdicts"] : none;
  const json::Json& failures = s.is_object() && s.contains("failures") ? s["failures"] : none;
  // the verdicts: a fault run's nominal-only ones are listed with their outcome, not judged
  for (const auto& v : verdicts) {
    if (!v.is_object()) continue;
    const std::string name = v.contains("name") ? text(v["name"]) : std::string("?");
    const bool ok = !v.contains("pass") || is_true(v, "pass");
    if (excluded(name)) {
      j.not_judged += (j.not_judged.empty() ? "" : "; ") + name + (ok ? ": pass" : ": fail");
      continue;
    }
    if (!ok) {
      j.failed += (j.failed.empty() ? "" : "; ") + name;
      judged_ok = false;
    }
  }
  // failures other than verdicts (deadline misses, a firmware that died) always judge
  for (const auto& f : failures) {
    const std::string t = text(f);
    if (t.rfind("verdict ", 0) == 0) continue;  // listed above
    j.failed += (j.failed.empty() ? "" : "; ") + t.substr(0, t.find('\n'));
    judged_ok = false;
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
  batch::Shard shard;
  if (!batch::ParseShardText(text, &shard, error)) return false;
  *i = shard.index;
  *n = shard.count;
  return true;
}

std::vector<batch::BatchRun> CampaignBatch(const Campaign& campaign,
                                           const std::vector<CampaignRun>& runs,
                                           const std::string& firmware_path) {
  // each run on a bus of its own: the shared-memory bus in lockstep (a memfd per run, the
  // cheapest wake: docs/performance.md), the userspace hub in its run folder in realtime
  bool realtime = false;
  for (size_t i = 0; i < campaign.run_args.size(); ++i) {
    const std::string& a = campaign.run_args[i];
    if (a == "--mode=realtime" || (a == "--mode" && i + 1 < campaign.run_args.size() &&
                                   campaign.run_args[i + 1] == "realtime")) {
      realtime = true;
    }
  }
  const char* bus = realtime ? "userspace" : "shm";
  // a lockstep pair per job on a core of its own: both processes on the core others left
  // most idle when the run set up (docs/performance.md, "Campaigns: a core per job"), unless
  // the campaign's run_args place them otherwise
  bool placed = false;
  for (const std::string& a : campaign.run_args) placed = placed || a.rfind("--cpu", 0) == 0;
  std::vector<batch::BatchRun> out;
  for (const CampaignRun& r : runs) {
    batch::BatchRun b;
    b.index = r.index;
    b.id = r.id;
    b.args = {"run", r.scenario, "--seed", std::to_string(r.seed), "--bus", bus, "--no-progress"};
    if (!realtime && !placed) {
      b.args.push_back("--cpu");
      b.args.push_back("same");
    }
    if (!firmware_path.empty()) {
      b.args.push_back("--firmware");
      b.args.push_back(fs::absolute(firmware_path).lexically_normal().string());
    }
    b.args.insert(b.args.end(), campaign.run_args.begin(), campaign.run_args.end());
    for (const std::string& f : r.faults) {
      b.args.push_back("--fault");
      b.args.push_back(f);
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace halemu::emu
