// SPDX-License-Identifier: MIT
// The population file (docs/patient.md, "A population"): parsed strictly, sampled
// reproducibly.
#include "halemu/emu/app/population.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "halemu/emu/noise.hpp"

namespace halemu::emu {

namespace fs = std::filesystem;

namespace {

/// Wearer i of a population draws from NoiseSource(DeviceSeed(seed, this), i).
constexpr uint64_t kPopulationStream = 61;

std::string At(const std::string& source, const YAML::Node& n) {
  if (!n || n.Mark().is_null()) return source;
  return source + ":" + std::to_string(n.Mark().line + 1) + ":" + std::to_string(n.Mark().column + 1);
}

[[noreturn]] void Fail(const std::string& source, const YAML::Node& n, const std::string& key,
                       const std::string& what) {
  throw PopulationError(At(source, n) + ": " + key + ": " + what);
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

double Number(const std::string& source, const YAML::Node& n, const std::string& key, double lo,
              double hi) {
  double v = std::numeric_limits<double>::quiet_NaN();
  bool ok = n && n.IsScalar();
  if (ok) {
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok || !std::isfinite(v)) {
    Fail(source, n, key, "expected a number in [" + Num(lo) + ", " + Num(hi) + "]");
  }
  if (v < lo || v > hi) {
    Fail(source, n, key, Num(v) + " out of range [" + Num(lo) + ", " + Num(hi) + "]");
  }
  return v;
}

void CheckKeys(const std::string& source, const YAML::Node& map, const std::string& path,
               std::initializer_list<const char*> allowed) {
  std::set<std::string> seen;
  for (const auto& kv : map) {
    const std::string k = kv.first.Scalar();
    if (!seen.insert(k).second) Fail(source, kv.first, path + k, "duplicate key");
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      Fail(source, kv.first, path + k, "unknown key (allowed here: " + list + ")");
    }
  }
}

}  // namespace

const std::vector<ParamRange>& PopulationParamNames() {
  static const std::vector<ParamRange> kNames = {
      {"height_m", 1.2, 2.2, "stature (wearer.height_m)"},
      {"bmi", 12.0, 50.0, "body-mass index, kg/m^2: mass = bmi x height^2 (within mass_kg)"},
      {"arm_strength", 0.1, 3.0, "scale of every arm force bound (patient.arms.*)"},
      {"proprioceptive_delay_s", 0.0, 0.5, "patient.senses (feedback) / feedback_delay_s (script)"},
      {"vestibular_delay_s", 0.0, 0.5, "patient.senses.vestibular_delay_s (feedback)"},
      {"visual_delay_s", 0.0, 1.0, "patient.senses.visual_delay_s (feedback)"},
      {"reaction_time_s", 0.0, 1.0, "patient.reaction_time_s"},
      {"noise_scale", 0.0, 5.0, "scale of every perceptual noise (feedback)"},
      {"feet_belief_sd_m", 0.0, 0.2, "patient.senses.feet_belief_sd_m (feedback)"},
      {"seat_offset_m", -0.2, 0.2, "seat moved forward (+) along the floor: chair.front_edge_x_m"},
      {"knee_deg", 60.0, 110.0, "seated knee angle: where his feet are placed (start.knee_deg)"},
      {"chair_height_fraction", 0.6, 1.5, "chair height / lower-leg length (chair.height_m)"},
      {"passive_damping_scale", 0.0, 5.0, "scale of wearer.passive.damping_Nms_per_rad"},
      {"stop_stiffness_Nm_per_rad", 10.0, 1e4, "wearer.passive.stop_stiffness_Nm_per_rad"},
      {"spasm_rate_per_min", 0.0, 60.0, "spasticity: wearer.random_spasms.rate_per_min"},
      {"spasm_torque_max_Nm", 10.0, 80.0, "spasticity: wearer.random_spasms.torque_max_Nm"},
  };
  return kNames;
}

Population ParsePopulation(const std::string& text, const std::string& source) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw PopulationError(source + ":" + std::to_string(e.mark.line + 1) +
                          ": YAML syntax error: " + e.msg);
  }
  if (!doc || !doc.IsMap()) throw PopulationError(source + ": expected a map at the top level");
  CheckKeys(source, doc, "", {"name", "description", "scenario", "mass_kg", "parameters"});
  Population p;
  p.source = source;
  p.name = doc["name"] ? doc["name"].Scalar() : fs::path(source).stem().string();
  if (!doc["scenario"] || !doc["scenario"].IsScalar()) {
    Fail(source, doc, "scenario", "missing: the base scenario file (relative to this file)");
  }
  fs::path sc(doc["scenario"].Scalar());
  if (sc.is_relative()) sc = fs::path(source).parent_path() / sc;
  if (!fs::is_regular_file(sc)) {
    Fail(source, doc["scenario"], "scenario", "file '" + sc.string() + "' does not exist");
  }
  p.scenario = fs::absolute(sc).lexically_normal().string();
  if (const YAML::Node m = doc["mass_kg"]) {
    if (!m.IsSequence() || m.size() != 2) Fail(source, m, "mass_kg", "expected [min, max] kg");
    p.mass_min_kg = Number(source, m[0], "mass_kg[0]", 30.0, 150.0);
    p.mass_max_kg = Number(source, m[1], "mass_kg[1]", p.mass_min_kg, 150.0);
  }
  const YAML::Node params = doc["parameters"];
  if (!params || !params.IsMap() || params.size() == 0) {
    Fail(source, doc, "parameters", "missing: a map of parameter -> distribution");
  }
  std::set<std::string> seen;
  for (const auto& kv : params) {
    const std::string name = kv.first.Scalar();
    const std::string key = "parameters." + name;
    if (!seen.insert(name).second) Fail(source, kv.first, key, "duplicate key");
    const ParamRange* range = nullptr;
    std::string names;
    for (const ParamRange& r : PopulationParamNames()) {
      if (name == r.name) range = &r;
      names += (names.empty() ? "" : ", ") + std::string(r.name);
    }
    if (range == nullptr) Fail(source, kv.first, key, "unknown parameter (allowed: " + names + ")");
    PopulationParam q;
    q.name = name;
    q.line = kv.first.Mark().line + 1;
    const YAML::Node d = kv.second;
    if (d.IsScalar()) {
      q.dist = PopulationParam::Dist::kFixed;
      q.a = Number(source, d, key, range->lo, range->hi);
      q.lo = q.hi = q.a;
    } else if (d.IsMap()) {
      CheckKeys(source, d, key + ".", {"uniform", "normal", "bounds", "source"});
      const bool uni = static_cast<bool>(d["uniform"]), nor = static_cast<bool>(d["normal"]);
      if (uni == nor) Fail(source, d, key, "give one of uniform: [min, max] or normal: [mean, sd]");
      const YAML::Node v = uni ? d["uniform"] : d["normal"];
      if (!v.IsSequence() || v.size() != 2) {
        Fail(source, v, key, uni ? "uniform: [min, max]" : "normal: [mean, sd]");
      }
      q.dist = uni ? PopulationParam::Dist::kUniform : PopulationParam::Dist::kNormal;
      if (uni) {
        q.a = Number(source, v[0], key + ".uniform[0]", range->lo, range->hi);
        q.b = Number(source, v[1], key + ".uniform[1]", q.a, range->hi);
        q.lo = q.a;
        q.hi = q.b;
      } else {
        q.a = Number(source, v[0], key + ".normal[0]", range->lo, range->hi);
        q.b = Number(source, v[1], key + ".normal[1]", 0.0, range->hi - range->lo);
        const YAML::Node bounds = d["bounds"];
        if (!bounds || !bounds.IsSequence() || bounds.size() != 2) {
          Fail(source, d, key + ".bounds", "a normal needs bounds: [min, max] inside [" +
                                               Num(range->lo) + ", " + Num(range->hi) + "]");
        }
        q.lo = Number(source, bounds[0], key + ".bounds[0]", range->lo, range->hi);
        q.hi = Number(source, bounds[1], key + ".bounds[1]", q.lo, range->hi);
        if (q.a < q.lo || q.a > q.hi) Fail(source, v[0], key, "the mean is outside the bounds");
      }
    } else {
      Fail(source, d, key, "expected a number or a map (uniform / normal)");
    }
    p.params.push_back(q);
  }
  return p;
}

Population LoadPopulation(const std::string& path) {
  std::ifstream in(path);
  if (!in || fs::is_directory(path)) throw PopulationError(path + ": cannot read the population file");
  std::stringstream text;
  text << in.rdbuf();
  return ParsePopulation(text.str(), path);
}

std::vector<Wearer> SampleWearers(const Population& population, int n, uint64_t seed) {
  std::vector<Wearer> out;
  for (int i = 0; i < n; ++i) {
    NoiseSource noise(DeviceSeed(seed, kPopulationStream), static_cast<uint64_t>(i));
    Wearer w;
    w.index = i;
    char id[16];
    std::snprintf(id, sizeof id, "w%03d", i);
    w.id = id;
    auto draw = [&](const PopulationParam& q) {
      switch (q.dist) {
        case PopulationParam::Dist::kFixed:
          return q.a;
        case PopulationParam::Dist::kUniform:
          return noise.Uniform(q.a, q.b);
        case PopulationParam::Dist::kNormal:
          for (int k = 0; k < 1000; ++k) {
            const double v = q.a + noise.Gaussian(q.b);
            if (v >= q.lo && v <= q.hi) return v;
          }
          return std::clamp(q.a, q.lo, q.hi);
      }
      return q.a;
    };
    double height = 1.60;
    int bmi_index = -1;
    for (std::size_t k = 0; k < population.params.size(); ++k) {
      const PopulationParam& q = population.params[k];
      w.values.push_back(draw(q));
      if (q.name == "height_m") height = w.values.back();
      if (q.name == "bmi") bmi_index = static_cast<int>(k);
    }
    if (bmi_index >= 0) {
      // bounded BMI: redraw (from this wearer's own stream) until the mass is inside limits
      double& bmi = w.values[static_cast<std::size_t>(bmi_index)];
      const PopulationParam& q = population.params[static_cast<std::size_t>(bmi_index)];
      while (w.redraws < 1000 && (bmi * height * height < population.mass_min_kg ||
                                  bmi * height * height > population.mass_max_kg)) {
        bmi = draw(q);
        ++w.redraws;
      }
      w.mass_kg = std::clamp(bmi * height * height, population.mass_min_kg, population.mass_max_kg);
      bmi = w.mass_kg / (height * height);
    } else {
      w.mass_kg = std::clamp(68.0, population.mass_min_kg, population.mass_max_kg);
    }
    out.push_back(w);
  }
  return out;
}

double WearerValue(const Population& population, const Wearer& w, const std::string& name) {
  for (std::size_t k = 0; k < population.params.size(); ++k) {
    if (population.params[k].name == name) return w.values[k];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace halemu::emu
