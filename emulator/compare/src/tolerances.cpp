// SPDX-License-Identifier: MIT
// Tolerance files (worlds/compare/tolerances.yaml, a scenario's compare.tolerances,
// --tolerances): strict YAML, degrees where people edit them, SI inside.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "halemu/emu/compare/comparison.hpp"

namespace halemu::emu::compare {

namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Where(const std::string& source, const YAML::Mark& mark) {
  if (mark.is_null()) return source;
  return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

[[noreturn]] void Fail(const std::string& source, const YAML::Mark& mark, const std::string& key,
                       const std::string& what) {
  throw CompareError(Where(source, mark) + ": " + key + ": " + what);
}

/// Checks that `node` is a map whose keys are all in `allowed`.
void CheckMap(const std::string& source, const YAML::Node& node, const std::string& path,
              const std::set<std::string>& allowed) {
  if (!node.IsMap()) {
    const std::string shown =
        !path.empty() && path.back() == '.' ? path.substr(0, path.size() - 1) : path;
    Fail(source, node.Mark(), shown.empty() ? "<top level>" : shown, "expected a map");
  }
  std::set<std::string> seen;
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    if (!seen.insert(key).second) Fail(source, kv.first.Mark(), path + key, "duplicate key");
    if (allowed.count(key) == 0) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(source, kv.first.Mark(), path + key, "unknown key (allowed: " + list + ")");
    }
  }
}

/// A number in [lo, hi] at map[key]; absent: nullopt, or an error if required.
std::optional<double> Number(const std::string& source, const YAML::Node& map,
                             const std::string& key, const std::string& path, double lo, double hi,
                             const std::string& unit, bool required) {
  const YAML::Node n = map[key];
  if (!n) {
    if (required) Fail(source, map.Mark(), path + key, "missing (every key is required here)");
    return std::nullopt;
  }
  const std::string range = "[" + Num(lo) + ", " + Num(hi) + "] " + unit;
  double v = 0.0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(source, n.Mark(), path + key, "expected a number in " + range);
  }
  if (!std::isfinite(v) || v < lo || v > hi) {
    Fail(source, n.Mark(), path + key, n.Scalar() + " out of range " + range);
  }
  return v;
}

std::string Line(const std::string& source, const YAML::Node& n) {
  return n.Mark().is_null() ? source : source + ":" + std::to_string(n.Mark().line + 1);
}

/// Applies one parsed tolerance document.
void ApplyNode(const YAML::Node& doc, const std::string& source, const std::string& prefix,
               bool require_complete, Tolerances* tol) {
  CheckMap(source, doc, prefix, {"floor_factor", "spread_sigmas", "events", "signals"});
  if (auto v = Number(source, doc, "floor_factor", prefix, 0.0, 100.0, "", require_complete)) {
    tol->floor_factor = *v;
    tol->origin["floor_factor"] = Line(source, doc["floor_factor"]);
  }
  if (auto v = Number(source, doc, "spread_sigmas", prefix, 0.0, 10.0, "", require_complete)) {
    tol->spread_sigmas = *v;
    tol->origin["spread_sigmas"] = Line(source, doc["spread_sigmas"]);
  }
  // events
  const YAML::Node events = doc["events"];
  if (!events && require_complete) Fail(source, doc.Mark(), prefix + "events", "missing");
  if (events) {
    CheckMap(source, events, prefix + "events.", {"time_s"});
    if (auto v = Number(source, events, "time_s", prefix + "events.", 0.0, 60.0, "s",
                        require_complete)) {
      tol->event_time_s = *v;
      tol->origin["events.time_s"] = Line(source, events["time_s"]);
    }
  }
  // signals: one {rms, max} per quantity, in the file's units
  const YAML::Node signals = doc["signals"];
  if (!signals && require_complete) Fail(source, doc.Mark(), prefix + "signals", "missing");
  if (!signals) return;
  std::set<std::string> keys;
  for (const QuantitySpec& q : Quantities()) keys.insert(q.file_key);
  CheckMap(source, signals, prefix + "signals.", keys);
  for (const QuantitySpec& q : Quantities()) {
    const YAML::Node one = signals[q.file_key];
    const std::string path = prefix + "signals." + q.file_key;
    if (!one) {
      if (require_complete) Fail(source, signals.Mark(), path, "missing");
      continue;
    }
    CheckMap(source, one, path + ".", {"rms", "max"});
    const std::string unit = q.file_key.substr(q.file_key.rfind('_') + 1);
    Tolerance& t = tol->signals[q.name];
    if (auto v = Number(source, one, "rms", path + ".", 0.0, q.file_max, unit, require_complete)) {
      t.rms = *v * q.file_scale;
      tol->origin[q.name + ".rms"] = Line(source, one["rms"]);
    }
    if (auto v = Number(source, one, "max", path + ".", 0.0, q.file_max, unit, require_complete)) {
      t.max = *v * q.file_scale;
      tol->origin[q.name + ".max"] = Line(source, one["max"]);
    }
  }
}

YAML::Node LoadYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw CompareError(Where(source, e.mark) + ": YAML syntax error: " + e.msg);
  }
}

std::string ReadFile(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw CompareError(path + ": cannot open the " + what);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

const std::vector<QuantitySpec>& Quantities() {
  static const std::vector<QuantitySpec> kQuantities = {
      {"joint_angle", "joint_angle_deg", "rad", kRadPerDeg, 90.0},
      {"torque", "torque_Nm", "N m", 1.0, 500.0},
      {"cop", "cop_m", "m", 1.0, 1.0},
      {"pad_force", "pad_force_N", "N", 1.0, 5000.0},
      {"seat_force", "seat_force_N", "N", 1.0, 5000.0},
      {"trunk_angle", "trunk_angle_deg", "rad", kRadPerDeg, 90.0},
      {"com", "com_m", "m", 1.0, 1.0},
  };
  return kQuantities;
}

void ApplyTolerances(const std::string& yaml_text, const std::string& source_name,
                     bool require_complete, Tolerances* tol) {
  const YAML::Node doc = LoadYaml(yaml_text, source_name);
  if (!doc || doc.IsNull()) {
    if (require_complete) throw CompareError(source_name + ": empty tolerance file");
    return;
  }
  ApplyNode(doc, source_name, "", require_complete, tol);
  tol->sources.push_back(source_name);
}

void ApplyTolerancesFile(const std::string& path, bool require_complete, Tolerances* tol) {
  ApplyTolerances(ReadFile(path, "tolerance file"), path, require_complete, tol);
}

void ApplyScenarioTolerances(const std::string& scenario_path, Tolerances* tol) {
  const std::string text = ReadFile(scenario_path, "scenario");
  const YAML::Node doc = LoadYaml(text, scenario_path);
  if (!doc.IsMap()) return;  // the scenario loader has said what is wrong with it
  const YAML::Node section = doc["compare"];
  if (!section || section.IsNull()) return;
  CheckMap(scenario_path, section, "compare.", {"tolerances"});
  const YAML::Node t = section["tolerances"];
  if (!t || t.IsNull()) return;
  ApplyNode(t, scenario_path, "compare.tolerances.", false, tol);
  tol->sources.push_back(scenario_path + " (compare.tolerances)");
}

}  // namespace halemu::emu::compare
