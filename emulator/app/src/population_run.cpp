// SPDX-License-Identifier: MIT
// `halemu population`: one scenario per sampled wearer (his fitted firmware, his chair and
// start), and the collect step: population.csv / population.json / report.html
// (docs/patient.md, "A population"). The runs, shards, Slurm and merge are in
// population_batch.cpp.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "halemu/emu/app/campaign.hpp"
#include "halemu/emu/app/population.hpp"
#include "halemu/emu/app/run.hpp"
#include "halemu/emu/firmware_fit.hpp"
#include "halemu/emu/json.hpp"
#include "halemu/emu/json_text.hpp"
#include "halemu/emu/log.hpp"
#include "halemu/emu/plant.hpp"
#include "halemu/emu/schema_versions.hpp"
#include "population_internal.hpp"

namespace halemu::emu::population_detail {

namespace fs = std::filesystem;

namespace {

std::string Num(double v) { return json::Num(v, 6); }
std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}
json::Json JsonNum(double v) { return json::Number(v, 6); }
std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

double NodeNum(const YAML::Node& n, double def) {
  if (!n || !n.IsScalar() || n.Scalar() == "null") return def;
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    return def;
  }
}

/// Scales a number at map[key] (or its default when absent).
void Scale(YAML::Node map, const std::string& key, double def, double factor) {
  map[key] = NodeNum(map[key], def) * factor;
}

}  // namespace

/// Wearer w's scenario: the base with his sampled parameters and his fitted firmware.
std::string WearerScenario(const Population& pop, const Wearer& w, const std::string& dir,
                           Outcome* o) {
  YAML::Node doc = YAML::LoadFile(pop.scenario);
  const bool feedback = doc["patient"] && doc["patient"]["model"] &&
                        doc["patient"]["model"].Scalar() == "feedback";
  const double height = std::isnan(WearerValue(pop, w, "height_m"))
                            ? NodeNum(doc["wearer"]["height_m"], 1.60)
                            : WearerValue(pop, w, "height_m");
  doc["name"] = (doc["name"] ? doc["name"].Scalar() : std::string("scenario")) + "-" + pop.name +
                "-" + w.id;
  doc["wearer"]["height_m"] = height;
  doc["wearer"]["mass_kg"] = w.mass_kg;
  // the automatic fit: the firmware gets this wearer's own segment figures
  double lower_leg = kNaN;
  const std::string fit_path = dir + "/" + w.id + "-firmware.yaml";
  {
    std::ofstream f(fit_path);
    f << FitFirmwareForWearer(height, w.mass_kg, "wearer " + w.id + " of " + pop.name, &lower_leg);
  }
  doc["firmware"]["params_file"] = fs::absolute(fit_path).string();
  o->lower_leg_m = lower_leg;
  YAML::Node patient = doc["patient"];
  YAML::Node arms = patient["arms"];
  for (std::size_t k = 0; k < pop.params.size(); ++k) {
    const std::string& name = pop.params[k].name;
    const double v = w.values[k];
    if (name == "arm_strength") {
      Scale(arms, "max_vertical_per_arm_N", 300.0, v);
      Scale(arms, "max_horizontal_per_arm_N", 150.0, v);
      Scale(arms, "max_moment_Nm", 100.0, v);
      for (const char* key : {"max_pull_per_arm_N", "max_push_per_arm_N", "max_up_per_arm_N",
                              "max_down_per_arm_N"}) {
        if (arms[key]) Scale(arms, key, 0.0, v);
      }
    } else if (name == "proprioceptive_delay_s") {
      if (feedback) {
        patient["senses"]["proprioceptive_delay_s"] = v;
      } else {
        patient["feedback_delay_s"] = v;
      }
    } else if (name == "vestibular_delay_s" || name == "visual_delay_s" ||
               name == "feet_belief_sd_m") {
      if (feedback) patient["senses"][name] = v;
    } else if (name == "reaction_time_s") {
      patient["reaction_time_s"] = v;
    } else if (name == "noise_scale") {
      if (feedback) {
        YAML::Node s = patient["senses"];
        Scale(s, "trunk_noise_deg", 0.003 * 180.0 / M_PI, v);
        Scale(s, "trunk_rate_noise_degps", 0.01 * 180.0 / M_PI, v);
        Scale(s, "shoulder_noise_m", 0.003, v);
        Scale(s, "shoulder_speed_noise_mps", 0.01, v);
        Scale(s, "load_noise_N", 2.0, v);
        Scale(s, "cop_read_noise_m", 0.004, v);
      }
    } else if (name == "seat_offset_m") {
      doc["chair"]["front_edge_x_m"] = NodeNum(doc["chair"]["front_edge_x_m"], -0.08) + v;
    } else if (name == "knee_deg") {
      doc["start"]["knee_deg"] = v;
    } else if (name == "chair_height_fraction") {
      o->chair_height_m = std::clamp(v * lower_leg, 0.30, 0.70);
      doc["chair"]["height_m"] = o->chair_height_m;
    } else if (name == "passive_damping_scale") {
      YAML::Node d = doc["wearer"]["passive"]["damping_Nms_per_rad"];
      Scale(d, "hip", 0.5, v);
      Scale(d, "knee", 0.4, v);
      Scale(d, "ankle", 0.3, v);
    } else if (name == "stop_stiffness_Nm_per_rad") {
      doc["wearer"]["passive"]["stop_stiffness_Nm_per_rad"] = v;
    } else if (name == "spasm_rate_per_min") {
      doc["wearer"]["random_spasms"]["rate_per_min"] = v;
    } else if (name == "spasm_torque_max_Nm") {
      doc["wearer"]["random_spasms"]["torque_max_Nm"] = v;
      doc["wearer"]["random_spasms"]["torque_min_Nm"] =
          std::min(NodeNum(doc["wearer"]["random_spasms"]["torque_min_Nm"], 10.0), v);
    }
  }
  if (std::isnan(o->chair_height_m)) o->chair_height_m = NodeNum(doc["chair"]["height_m"], 0.45);
  // the start as built: held there while the run settles him, released at t = 0 to the
  // suit's power-on state (docs/patient.md, "The seated start")
  if (doc["start"] && doc["start"]["posture"] && doc["start"]["posture"].as<std::string>() == "seated") {
    doc["start"]["settle_hold"] = true;
  }
  YAML::Emitter em;
  em << doc;
  const std::string path = dir + "/" + w.id + ".yaml";
  std::ofstream f(path);
  f << "# wearer " << w.id << " of population " << pop.name << " (" << pop.source
    << "), generated by halemu population\n"
    << em.c_str() << "\n";
  return fs::absolute(path).lexically_normal().string();
}

namespace {

/// doc[key] if it is a number, else def (a NaN written as null, a missing key).
double JsonAt(const json::Json& doc, const char* key, double def) {
  if (!doc.is_object()) return def;
  const auto it = doc.find(key);
  return it != doc.end() && it->is_number() ? it->get<double>() : def;
}

}  // namespace

void ReadRun(const std::string& summary_path, Outcome* o) {
  json::Json s;
  std::string error;
  if (!json::TryReadFile(summary_path, &s, &error) || !s.is_object()) return;
  const auto phases = s.find("phases");
  if (phases != s.end() && phases->is_array()) {
    for (const json::Json& p : *phases) {
      const int ph = static_cast<int>(JsonAt(p, "phase", -1));
      if (o->phase_s.count(ph) == 0) o->phase_s[ph] = JsonAt(p, "t", kNaN);
    }
  }
  const auto verdicts = s.find("verdicts");
  if (verdicts != s.end() && verdicts->is_array()) {
    for (const json::Json& v : *verdicts) {
      if (!v.is_object()) continue;
      const auto name = v.find("name");
      const auto pass = v.find("pass");
      o->verdicts.push_back({name != v.end() && name->is_string() ? name->get<std::string>() : "",
                             {pass != v.end() && pass->is_boolean() && pass->get<bool>(),
                              JsonAt(v, "value", kNaN)}});
    }
  }
  const auto oracle = s.find("oracle");
  if (oracle != s.end() && oracle->is_object()) {
    o->first_standing_s = JsonAt(*oracle, "first_standing_s", kNaN);
    o->falls = static_cast<int>(JsonAt(*oracle, "falls", -1));
  }
}

namespace {

double Phase(const Outcome& o, int ph) {
  const auto it = o.phase_s.find(ph);
  return it == o.phase_s.end() ? kNaN : it->second;
}

}  // namespace

void WriteOutputs(const Population& pop, const TableInfo& info, const std::string& out,
                  const std::vector<Wearer>& wearers, const std::vector<Outcome>& res) {
  std::vector<std::string> verdict_names;
  for (const Outcome& o : res) {
    for (const auto& v : o.verdicts) {
      if (std::find(verdict_names.begin(), verdict_names.end(), v.first) == verdict_names.end())
        verdict_names.push_back(v.first);
    }
  }
  auto verdict = [](const Outcome& o, const std::string& name) {
    for (const auto& v : o.verdicts) {
      if (v.first == name) return v.second;
    }
    return std::make_pair(false, kNaN);
  };
  // population.csv
  {
    std::ofstream csv(out + "/population.csv");
    csv << "schema_version,wearer,index";
    for (const auto& q : pop.params) csv << "," << q.name;
    csv << ",mass_kg,lower_leg_m,chair_height_m,start_built,pass,exit_code,failed,"
           "phase1_s,phase2_s,phase3_s,phase4_s,first_standing_s,falls";
    for (const auto& v : verdict_names) csv << "," << v << "_pass," << v << "_value";
    csv << ",scenario,replay\n";
    for (std::size_t i = 0; i < wearers.size(); ++i) {
      const Wearer& w = wearers[i];
      const Outcome& o = res[i];
      csv << kPopulationSchemaVersion << "," << w.id << "," << w.index;
      for (double v : w.values) csv << "," << Num(v);
      csv << "," << Num(w.mass_kg) << "," << Num(o.lower_leg_m) << "," << Num(o.chair_height_m)
          << "," << (o.start_built ? "true" : "false") << "," << (o.pass ? "true" : "false") << ","
          << o.exit_code << "," << Csv(o.start_built ? o.failed : o.start_error);
      for (int ph = 1; ph <= 4; ++ph) csv << "," << Num(Phase(o, ph));
      csv << "," << Num(o.first_standing_s) << "," << o.falls;
      for (const auto& v : verdict_names) {
        const auto r = verdict(o, v);
        csv << "," << (r.first ? "true" : "false") << "," << Num(r.second);
      }
      csv << "," << Csv(o.scenario) << "," << Csv(o.replay) << "\n";
    }
  }
  int passed = 0, completed = 0, absent = 0, resumed = 0;
  for (const Outcome& o : res) {
    passed += o.pass ? 1 : 0;
    completed += o.absent.empty() ? 1 : 0;
    absent += o.absent.empty() ? 0 : 1;
    resumed += o.resumed ? 1 : 0;
  }
  // population.json: the totals one per line, then each wearer's row on one line
  {
    const double n = static_cast<double>(wearers.size());
    json::Json js = json::Json::object();
    js["schema_version"] = kPopulationSchemaVersion;
    js["population"] = pop.name;
    js["file"] = fs::absolute(pop.source).string();
    js["scenario"] = pop.scenario;
    js["seed"] = info.seed;
    js["n"] = wearers.size();
    js["sampled"] = info.sampled;
    js["passed"] = passed;
    js["pass"] = passed == static_cast<int>(wearers.size());
    js["pass_rate"] = JsonNum(wearers.empty() ? kNaN : passed / n);
    js["shard"] = info.shard;
    js["interrupted"] = info.interrupted;
    js["completed"] = completed;
    js["failed"] = static_cast<int>(wearers.size()) - passed;
    js["missing"] = absent;
    js["resumed"] = resumed;
    js["keep"] = info.keep;
    json::Json missing = json::Json::array();
    for (const MissingShard& m : info.missing_shards) {
      missing.push_back({{"shard", m.shard}, {"dir", m.dir}, {"reason", m.reason}});
    }
    js["missing_shards"] = std::move(missing);
    json::Json rows = json::Json::array();
    for (std::size_t i = 0; i < wearers.size(); ++i) {
      const Wearer& w = wearers[i];
      const Outcome& o = res[i];
      json::Json row = json::Json::object();
      row["wearer"] = w.id;
      row["index"] = w.index;
      json::Json params = json::Json::object();
      for (std::size_t k = 0; k < pop.params.size(); ++k) {
        params[pop.params[k].name] = JsonNum(w.values[k]);
      }
      row["parameters"] = std::move(params);
      row["mass_kg"] = JsonNum(w.mass_kg);
      row["lower_leg_m"] = JsonNum(o.lower_leg_m);
      row["chair_height_m"] = JsonNum(o.chair_height_m);
      row["start_built"] = o.start_built;
      row["pass"] = o.pass;
      row["exit_code"] = o.exit_code;
      row["failed"] = o.start_built ? o.failed : o.start_error;
      json::Json phases = json::Json::object();
      for (int ph = 1; ph <= 4; ++ph) phases[std::to_string(ph)] = JsonNum(Phase(o, ph));
      row["phase_times_s"] = std::move(phases);
      row["first_standing_s"] = JsonNum(o.first_standing_s);
      row["falls"] = o.falls;
      json::Json verdicts = json::Json::array();
      for (const auto& v : o.verdicts) {
        verdicts.push_back(
            {{"name", v.first}, {"pass", v.second.first}, {"value", JsonNum(v.second.second)}});
      }
      row["verdicts"] = std::move(verdicts);
      row["scenario"] = o.scenario;
      row["out"] = o.out;
      row["replay"] = o.replay;
      row["wall_s"] = JsonNum(o.ran ? o.wall_s : kNaN);
      rows.push_back(std::move(row));
    }
    js["wearers"] = std::move(rows);
    if (!json::WriteFile(out + "/population.json", js, 2, 1)) {
      log::Line(log::Level::kError)
          << "halemu population: cannot write " << out << "/population.json";
    }
  }
  // report.html: pass rate against each parameter (quartile bins), failing wearers first
  std::ostringstream h;
  h << "<!doctype html><meta charset=utf-8><title>population " << pop.name << "</title>\n"
    << "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:"
       "1em 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}td.l{text-align:"
       "left;font-family:monospace}.f{background:#fdd}</style>\n"
    << "<h1>Population " << pop.name << "</h1><p>" << wearers.size() << " wearers (seed "
    << info.seed << ") from <code>" << pop.source << "</code> on <code>" << pop.scenario
    << "</code>: <b>" << passed << " passed</b> (" << Num(wearers.empty() ? 0.0 : 100.0 * passed / static_cast<double>(wearers.size()))
    << " %).</p>\n";
  if (absent > 0 || info.interrupted) {
    h << "<p class=f>" << absent << " wearers not run (shard " << Html(info.shard)
      << (info.interrupted ? ", interrupted" : "") << ")";
    for (const MissingShard& m : info.missing_shards) {
      h << "<br><code>" << Html(m.shard + " " + m.dir) << "</code>: " << Html(m.reason);
    }
    h << "</p>\n";
  }
  h << "<h2>Pass rate against each parameter</h2>\n";
  std::vector<std::pair<std::string, std::vector<double>>> columns;
  for (std::size_t k = 0; k < pop.params.size(); ++k) {
    std::vector<double> v;
    for (const Wearer& w : wearers) v.push_back(w.values[k]);
    columns.push_back({pop.params[k].name, v});
  }
  {
    std::vector<double> v;
    for (const Wearer& w : wearers) v.push_back(w.mass_kg);
    columns.push_back({"mass_kg", v});
  }
  h << "<table><tr><th>parameter</th><th>quartile 1</th><th>quartile 2</th><th>quartile 3"
       "</th><th>quartile 4</th></tr>\n";
  for (const auto& [name, v] : columns) {
    const double q1 = Quantile(v, 0.25), q2 = Quantile(v, 0.5), q3 = Quantile(v, 0.75);
    int runs[4] = {0, 0, 0, 0}, pass[4] = {0, 0, 0, 0};
    double lo[4], hi[4];
    for (int b = 0; b < 4; ++b) {
      lo[b] = std::numeric_limits<double>::infinity();
      hi[b] = -lo[b];
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      const int b = v[i] <= q1 ? 0 : v[i] <= q2 ? 1 : v[i] <= q3 ? 2 : 3;
      ++runs[b];
      pass[b] += res[i].pass ? 1 : 0;
      lo[b] = std::min(lo[b], v[i]);
      hi[b] = std::max(hi[b], v[i]);
    }
    h << "<tr><td class=l>" << name << "</td>";
    for (int b = 0; b < 4; ++b) {
      if (runs[b] == 0) {
        h << "<td>-</td>";
      } else {
        h << "<td>" << pass[b] << "/" << runs[b] << " (" << Num(lo[b]) << ".." << Num(hi[b])
          << ")</td>";
      }
    }
    h << "</tr>\n";
  }
  h << "</table>\n<h2>Wearers (failing first)</h2>\n<table><tr><th>wearer</th>";
  for (const auto& q : pop.params) h << "<th>" << q.name << "</th>";
  h << "<th>mass_kg</th><th>pass</th><th>failed</th><th>replay</th></tr>\n";
  std::vector<std::size_t> order(wearers.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return !res[a].pass && res[b].pass; });
  for (std::size_t i : order) {
    const Outcome& o = res[i];
    h << "<tr" << (o.pass ? "" : " class=f") << "><td class=l>" << wearers[i].id << "</td>";
    for (double v : wearers[i].values) h << "<td>" << Num(v) << "</td>";
    h << "<td>" << Num(wearers[i].mass_kg) << "</td><td>" << (o.pass ? "pass" : "FAIL")
      << "</td><td class=l>" << Html(o.start_built ? o.failed : o.start_error)
      << "</td><td class=l>" << Html(o.replay) << "</td></tr>\n";
  }
  h << "</table>\n";
  std::ofstream(out + "/report.html") << h.str();
}

}  // namespace halemu::emu::population_detail
