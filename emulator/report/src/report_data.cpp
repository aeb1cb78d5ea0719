// SPDX-License-Identifier: MIT
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "halemu/emu/body.hpp"
#include "halemu/emu/report/report.hpp"
#include "report_json.hpp"

namespace halemu::emu::report {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kJoints[3] = {"hip", "knee", "ankle"};
const char* const kSides[2] = {"l", "r"};
const char* const kPads[3] = {"toe", "ball", "heel"};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReportError(path + ": cannot read (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// one CSV field as a number: empty = NaN
bool ParseField(const std::string& s, double* v) {
  if (s.empty()) {
    *v = kNaN;
    return true;
  }
  // std::from_chars first (correctly rounded like strtod, without its locale and
  // multi-precision set-up: a report reads ~2 million numbers of a 36 s run); what it does
  // not take whole (a leading '+' or blank, hex) goes to strtod as before
  const char* first = s.data();
  const char* last = first + s.size();
  const std::from_chars_result r = std::from_chars(first, last, *v);
  if (r.ec == std::errc() && r.ptr == last) return true;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0';
}

// the value at row i of a column, NaN if the column is absent
double At(const std::vector<double>* c, std::size_t i) { return c ? (*c)[i] : kNaN; }

}  // namespace

// ---- trace.csv ----

const std::vector<double>* TraceTable::Column(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return &columns[i];
  }
  return nullptr;
}

TraceTable ParseTraceCsv(std::istream& in, const std::string& source) {
  TraceTable table;
  std::string line;
  if (!std::getline(in, line)) throw ReportError(source + ": empty (no header line)");
  // header
  {
    std::stringstream ss(line);
    std::string name;
    while (std::getline(ss, name, ',')) table.names.push_back(name);
    if (!line.empty() && line.back() == ',') table.names.emplace_back();
  }
  if (table.names.empty() || table.names[0] != "t") {
    throw ReportError(source + ":1: the first column must be 't' (a halemu trace.csv header)");
  }
  table.columns.resize(table.names.size());
  // rows
  int line_no = 1;
  std::string field;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::size_t col = 0, start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      field = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (col >= table.names.size()) {
        throw ReportError(source + ":" + std::to_string(line_no) + ": more than " +
                          std::to_string(table.names.size()) + " fields");
      }
      double v = kNaN;
      if (!ParseField(field, &v)) {
        throw ReportError(source + ":" + std::to_string(line_no) + ": column '" + table.names[col] +
                          "': '" + field + "' is not a number");
      }
      table.columns[col].push_back(v);
      ++col;
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (col != table.names.size()) {
      throw ReportError(source + ":" + std::to_string(line_no) + ": " + std::to_string(col) +
                        " fields, the header has " + std::to_string(table.names.size()));
    }
  }
  return table;
}

TraceTable ReadTraceCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ReportError(path + ": cannot read (" + std::strerror(errno) + ")");
  return ParseTraceCsv(in, path);
}

// ---- decimation, phases, lateral COP ----

Envelope EnvelopeDecimate(const std::vector<double>& t_s,
                          const std::vector<const std::vector<double>*>& columns,
                          std::size_t max_points) {
  Envelope e;
  const std::size_t n = t_s.size();
  max_points = std::max<std::size_t>(max_points, 2);
  e.columns.resize(columns.size());
  // no decimation needed: the rows as they are
  if (n <= max_points) {
    e.bucket_rows = 1;
    e.t_s = t_s;
    for (std::size_t c = 0; c < columns.size(); ++c) e.columns[c] = *columns[c];
    return e;
  }
  // buckets of k rows, two points each
  const std::size_t buckets = max_points / 2;
  const std::size_t k = (n + buckets - 1) / buckets;
  e.bucket_rows = k;
  for (std::size_t b0 = 0; b0 < n; b0 += k) {
    const std::size_t b1 = std::min(n, b0 + k);
    e.t_s.push_back(t_s[b0]);
    e.t_s.push_back(t_s[b1 - 1]);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const std::vector<double>& v = *columns[c];
      std::size_t i_min = n, i_max = n;
      for (std::size_t i = b0; i < b1; ++i) {
        if (std::isnan(v[i])) continue;
        if (i_min == n || v[i] < v[i_min]) i_min = i;
        if (i_max == n || v[i] > v[i_max]) i_max = i;
      }
      const double lo = i_min == n ? kNaN : v[i_min];
      const double hi = i_max == n ? kNaN : v[i_max];
      // in the order they occurred
      const bool min_first = i_min <= i_max;
      e.columns[c].push_back(min_first ? lo : hi);
      e.columns[c].push_back(min_first ? hi : lo);
    }
  }
  return e;
}

std::vector<PhaseInterval> PhaseIntervals(const std::vector<double>& t_s,
                                          const std::vector<double>& phase) {
  std::vector<PhaseInterval> out;
  const std::size_t n = std::min(t_s.size(), phase.size());
  for (std::size_t i = 0; i < n; ++i) {
    const int p = std::isnan(phase[i]) ? -1 : static_cast<int>(std::lround(phase[i]));
    if (out.empty() || out.back().phase != p) {
      if (!out.empty()) out.back().t1_s = t_s[i];
      out.push_back(PhaseInterval{p, t_s[i], t_s[i]});
    }
  }
  if (!out.empty()) out.back().t1_s = t_s[n - 1];
  return out;
}

double LateralCop(double left_load_N, double right_load_N, double foot_y_m) {
  const double total = left_load_N + right_load_N;
  if (!(total > 0.0)) return kNaN;
  return foot_y_m * (left_load_N - right_load_N) / total;
}

// ---- geometry ----

RunGeometry GeometryOf(const Scenario& scenario, const std::string& firmware_yaml) {
  RunGeometry g;
  g.scenario = scenario.name;
  g.body_mass_kg = scenario.wearer.mass_kg;
  g.height_m = scenario.wearer.height_m;
  // the generated body's proportions (a URDF wearer: the same proportions of its stature)
  BodyParams body = WearerBodyParams(scenario.wearer.height_m, scenario.wearer.mass_kg);
  g.thigh_length_m = body.thigh_length_m;
  g.shank_length_m = body.shank_length_m;
  g.trunk_length_m = 0.288 * body.height_m;
  g.head_radius_m = 0.0625 * body.height_m;
  g.ankle_height_m = body.ankle_height_m;
  g.foot_length_m = body.foot_length_m;
  g.foot_width_m = 0.375 * body.foot_length_m;
  g.foot_y_m = body.hip_half_width_m;
  g.pad_x_m = body.pad_x_m;
  for (int i = 0; i < 6; ++i) g.torque_limit_Nm[i] = scenario.suit.power_units[i].torque_limit_Nm;
  g.chair_present = scenario.chair.present;
  g.chair_height_m = scenario.chair.height_m;
  g.chair_front_edge_x_m = scenario.chair.front_edge_x_m;
  g.chair_depth_m = scenario.chair.depth_m;
  g.cop_pct_within = scenario.pass.cop_pct_within;
  // the firmware's COP reference region (docs/controller.md defaults when not configured)
  double cop_ref = 0.10, back = 0.0365, forth = 0.054;
  if (!firmware_yaml.empty()) {
    try {
      const YAML::Node root = YAML::Load(firmware_yaml);
      if (root["cop_ref_m"]) cop_ref = root["cop_ref_m"].as<double>();
      if (root["sit_cop_back_m"]) back = root["sit_cop_back_m"].as<double>();
      if (root["sit_cop_forth_m"]) forth = root["sit_cop_forth_m"].as<double>();
    } catch (const YAML::Exception& e) {
      throw ReportError(std::string("firmware.yaml: ") + e.what());
    }
  }
  g.cop_region_m = {cop_ref - back, cop_ref + forth};
  return g;
}

json::Json GeometryData(const RunGeometry& g) {
  using json::Number;
  const auto numbers = [](const auto& v) {
    return json::NumberArray(std::vector<double>(v.begin(), v.end()), 9);
  };
  json::Json body = json::Json::object();
  body["mass_kg"] = Number(g.body_mass_kg, 9);
  body["height_m"] = Number(g.height_m, 9);
  body["thigh_length_m"] = Number(g.thigh_length_m, 9);
  body["shank_length_m"] = Number(g.shank_length_m, 9);
  body["trunk_length_m"] = Number(g.trunk_length_m, 9);
  body["head_radius_m"] = Number(g.head_radius_m, 9);
  body["ankle_height_m"] = Number(g.ankle_height_m, 9);
  body["foot_length_m"] = Number(g.foot_length_m, 9);
  body["foot_width_m"] = Number(g.foot_width_m, 9);
  body["foot_y_m"] = Number(g.foot_y_m, 9);
  body["pad_x_m"] = numbers(g.pad_x_m);
  json::Json chair = json::Json::object();
  chair["present"] = g.chair_present;
  chair["height_m"] = Number(g.chair_height_m, 9);
  chair["front_edge_x_m"] = Number(g.chair_front_edge_x_m, 9);
  chair["depth_m"] = Number(g.chair_depth_m, 9);
  json::Json o = json::Json::object();
  o["scenario"] = g.scenario;
  o["body"] = std::move(body);
  o["chair"] = std::move(chair);
  o["torque_limit_Nm"] = numbers(g.torque_limit_Nm);
  o["cop_region_m"] = numbers(g.cop_region_m);
  return o;
}

std::string GeometryJson(const RunGeometry& g) { return json::DumpCompact(GeometryData(g)); }

// ---- a run's folder ----

RunFolder LoadRunFolder(const std::string& dir) {
  RunFolder run;
  run.dir = dir;
  run.summary_json = ReadFile(dir + "/summary.json");
  run.trace = ReadTraceCsv(dir + "/trace.csv");
  // the scenario named in summary.json (JSON is YAML) and the firmware's configuration
  Scenario scenario;
  bool have_scenario = false;
  try {
    const json::Json summary = json::Parse(run.summary_json, dir + "/summary.json");
    if (!summary.is_object()) throw ReportError(dir + "/summary.json: not a JSON object");
    auto text = [&](const char* key) {
      const auto it = summary.find(key);
      return it != summary.end() && it->is_string() ? it->get<std::string>() : std::string();
    };
    const std::string file = text("scenario_file");
    scenario.name = text("scenario");
    if (!file.empty()) {
      try {
        scenario = LoadScenario(file);
        have_scenario = true;
      } catch (const std::exception& e) {
        run.notes.push_back("scenario " + file + " could not be read (" + e.what() +
                            "): default geometry");
      }
    }
  } catch (const json::JsonError& e) {
    throw ReportError(e.what());
  }
  std::string firmware_yaml;
  try {
    firmware_yaml = ReadFile(dir + "/firmware.yaml");
  } catch (const ReportError& e) {
    run.notes.push_back(std::string(e.what()) + ": the firmware's default COP region");
  }
  if (!have_scenario) {
    const std::string name = scenario.name;
    scenario = Scenario{};
    scenario.name = name;
  }
  run.geometry = GeometryOf(scenario, firmware_yaml);
  return run;
}

// ---- the data objects ----

namespace {

// the columns the report plots
std::vector<std::string> PlottedColumns(const TraceTable& trace) {
  std::vector<std::string> names;
  for (const char* j : kJoints) {
    for (const char* s : kSides) {
      const std::string js = std::string(j) + "_" + s;
      for (const char* suffix : {"_true", "_meas", "_ref"}) names.push_back("theta_" + js + suffix);
      names.push_back("tau_" + js + "_cmd");
      names.push_back("tau_" + js + "_applied");
    }
  }
  for (const char* s : kSides) {
    for (const char* p : kPads) {
      names.push_back(std::string("frf_") + p + "_" + s);
      names.push_back(std::string("frf_") + p + "_" + s + "_true");
    }
  }
  for (const char* c : {"cop_pct", "cop_pct_true", "cop_ref_x_meas", "x_cop_true", "x_cop_meas",
                        "y_cop_true", "y_cop_meas",
                        "trunk_angle", "trunk_angle_meas", "seat_force", "hoist_force", "bus_load",
                        "pelvis_z", "com_x", "com_z"}) {
    names.push_back(c);
  }
  // only those the trace has
  names.erase(std::remove_if(names.begin(), names.end(),
                             [&](const std::string& n) { return trace.Column(n) == nullptr; }),
              names.end());
  return names;
}

// sole loads (sum of a shoe's pads), true or measured
std::array<double, 2> SoleLoads(const TraceTable& trace, std::size_t i, bool truth) {
  std::array<double, 2> load{0.0, 0.0};
  for (int s = 0; s < 2; ++s) {
    for (const char* p : kPads) {
      const double v =
          At(trace.Column(std::string("frf_") + p + "_" + kSides[s] + (truth ? "_true" : "")), i);
      if (std::isfinite(v)) load[s] += v;
    }
  }
  return load;
}

// every row's lateral COP (true or measured); NaN when the feet carry less than min_load_N
std::vector<double> LateralCops(const TraceTable& trace, double foot_y_m, bool truth,
                                double min_load_N) {
  std::vector<double> y(trace.Rows(), kNaN);
  for (std::size_t i = 0; i < trace.Rows(); ++i) {
    const auto load = SoleLoads(trace, i, truth);
    if (load[0] + load[1] >= min_load_N) y[i] = LateralCop(load[0], load[1], foot_y_m);
  }
  return y;
}

json::Json PhasesData(const TraceTable& trace) {
  const std::vector<double>* phase = trace.Column("phase");
  json::Json items = json::Json::array();
  if (phase) {
    for (const auto& p : PhaseIntervals(*trace.Column("t"), *phase)) {
      items.push_back(
          {{"phase", p.phase}, {"t0", json::Number(p.t0_s, 9)}, {"t1", json::Number(p.t1_s, 9)}});
    }
  }
  return items;
}

constexpr double kMinCopLoadN = 20.0;  // below this the feet's COP is not drawn

// The M-L COP (the trace's y_cop_true, the plant's truth) per phase interval while the feet
// carry at least min_load_N: samples, mean, standard deviation, min, max (m). Empty
// without the column.
json::Json LateralCopByPhase(const TraceTable& trace, double min_load_N) {
  json::Json items = json::Json::array();
  const std::vector<double>* phase = trace.Column("phase");
  const std::vector<double>* y = trace.Column("y_cop_true");
  if (!phase || !y) return items;
  const std::vector<double>& t = *trace.Column("t");
  const std::vector<PhaseInterval> intervals = PhaseIntervals(t, *phase);
  for (std::size_t k = 0; k < intervals.size(); ++k) {
    const PhaseInterval& p = intervals[k];
    const bool last = k + 1 == intervals.size();  // (its t1 is the trace's last row, kept)
    double n = 0.0, sum = 0.0, sum2 = 0.0, lo = kNaN, hi = kNaN;
    for (std::size_t i = 0; i < trace.Rows(); ++i) {
      if (t[i] < p.t0_s || (last ? t[i] > p.t1_s : t[i] >= p.t1_s)) continue;
      const auto load = SoleLoads(trace, i, true);
      const double v = (*y)[i];
      if (load[0] + load[1] < min_load_N || !std::isfinite(v)) continue;
      n += 1.0;
      sum += v;
      sum2 += v * v;
      lo = std::isnan(lo) ? v : std::min(lo, v);
      hi = std::isnan(hi) ? v : std::max(hi, v);
    }
    const double mean = n > 0.0 ? sum / n : kNaN;
    const double var = n > 0.0 ? std::max(0.0, sum2 / n - mean * mean) : kNaN;
    items.push_back({{"phase", p.phase},
                     {"t0", json::Number(p.t0_s, 9)},
                     {"t1", json::Number(p.t1_s, 9)},
                     {"samples", static_cast<int64_t>(n)},
                     {"mean_m", json::Number(mean, 6)},
                     {"std_m", json::Number(std::sqrt(var), 6)},
                     {"min_m", json::Number(lo, 6)},
                     {"max_m", json::Number(hi, 6)}});
  }
  return items;
}

}  // namespace

json::Json SummaryData(const RunFolder& run) {
  try {
    return json::Parse(run.summary_json, run.dir + "/summary.json");
  } catch (const json::JsonError& e) {
    throw ReportError(e.what());
  }
}

json::Json ReportData(const RunFolder& run, std::size_t max_points) {
  using json::NumberArray;
  const TraceTable& trace = run.trace;
  const std::vector<double>& t = *trace.Column("t");
  // the plotted columns, as an envelope
  const std::vector<std::string> names = PlottedColumns(trace);
  std::vector<const std::vector<double>*> cols;
  for (const auto& n : names) cols.push_back(trace.Column(n));
  const Envelope env = EnvelopeDecimate(t, cols, max_points);
  json::Json series = json::Json::object();
  series["t"] = NumberArray(env.t_s, 7);
  for (std::size_t c = 0; c < names.size(); ++c) series[names[c]] = NumberArray(env.columns[c], 5);
  // the COP path on the feet: every k-th row with the feet loaded
  const std::size_t path_stride = std::max<std::size_t>(1, (trace.Rows() + 2999) / 3000);
  const std::vector<double> y_true = LateralCops(trace, run.geometry.foot_y_m, true, kMinCopLoadN);
  const std::vector<double> y_meas = LateralCops(trace, run.geometry.foot_y_m, false, kMinCopLoadN);
  std::vector<double> pt, px_true, py_true, px_meas, py_meas;
  const std::vector<double>* x_true = trace.Column("x_cop_true");
  const std::vector<double>* x_meas = trace.Column("x_cop_meas");
  for (std::size_t i = 0; i < trace.Rows(); i += path_stride) {
    if (std::isnan(y_true[i]) || !std::isfinite(At(x_true, i))) continue;
    pt.push_back(t[i]);
    px_true.push_back(At(x_true, i));
    py_true.push_back(y_true[i]);
    px_meas.push_back(std::isfinite(y_meas[i]) ? At(x_meas, i) : kNaN);
    py_meas.push_back(y_meas[i]);
  }
  json::Json path = json::Json::object();
  path["t"] = NumberArray(pt, 7);
  path["x_true"] = NumberArray(px_true, 5);
  path["y_true"] = NumberArray(py_true, 5);
  path["x_meas"] = NumberArray(px_meas, 5);
  path["y_meas"] = NumberArray(py_meas, 5);
  // meta: the geometry the plots need
  const RunGeometry& g = run.geometry;
  const auto numbers = [](const auto& v) {
    return NumberArray(std::vector<double>(v.begin(), v.end()), 9);
  };
  json::Json meta = json::Json::object();
  meta["body_mass_kg"] = json::Number(g.body_mass_kg, 9);
  meta["torque_limit_Nm"] = numbers(g.torque_limit_Nm);
  meta["pad_x_m"] = numbers(g.pad_x_m);
  meta["foot_length_m"] = json::Number(g.foot_length_m, 9);
  meta["foot_width_m"] = json::Number(g.foot_width_m, 9);
  meta["foot_y_m"] = json::Number(g.foot_y_m, 9);
  meta["cop_region_m"] = numbers(g.cop_region_m);
  meta["cop_pct_within"] = g.cop_pct_within ? numbers(*g.cop_pct_within) : json::Json(nullptr);
  meta["decimation"] = {{"rows_in", trace.Rows()},
                        {"rows_out", env.t_s.size()},
                        {"bucket_periods", env.bucket_rows}};
  meta["notes"] = run.notes;
  meta["config"] = GeometryData(g);
  json::Json data = json::Json::object();
  data["schema"] = "halemu-report/1";
  data["summary"] = SummaryData(run);
  data["meta"] = std::move(meta);
  data["phases"] = PhasesData(trace);
  data["series"] = std::move(series);
  data["cop_path"] = std::move(path);
  data["ml_cop_by_phase"] = LateralCopByPhase(trace, kMinCopLoadN);
  return data;
}

std::string ReportDataJson(const RunFolder& run, std::size_t max_points) {
  return json::DumpCompact(ReportData(run, max_points));
}

std::string ReplayDataJson(const RunFolder& run, double frame_interval_s) {
  const TraceTable& trace = run.trace;
  const std::vector<double>& t = *trace.Column("t");
  const double period_s = trace.Rows() > 1 ? t[1] - t[0] : 0.001;
  const std::size_t stride = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(frame_interval_s / std::max(period_s, 1e-6))));
  const std::vector<double> y_true = LateralCops(trace, run.geometry.foot_y_m, true, kMinCopLoadN);
  const std::vector<double> y_meas = LateralCops(trace, run.geometry.foot_y_m, false, kMinCopLoadN);
  // every stride-th row, and the last
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < trace.Rows(); i += stride) rows.push_back(i);
  if (!rows.empty() && rows.back() != trace.Rows() - 1) rows.push_back(trace.Rows() - 1);
  auto pick = [&](const std::vector<double>* c) {
    std::vector<double> v;
    v.reserve(rows.size());
    for (std::size_t i : rows) v.push_back(At(c, i));
    return v;
  };
  auto pick_v = [&](const std::vector<double>& c) { return pick(&c); };
  std::vector<double> cop_x_meas = pick(trace.Column("x_cop_meas"));
  std::vector<double> cop_y_meas = pick_v(y_meas);
  std::vector<double> cop_y = pick_v(y_true);
  std::vector<double> cop_x = pick(trace.Column("x_cop_true"));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (std::isnan(cop_y[k])) cop_x[k] = kNaN;
    if (std::isnan(cop_y_meas[k])) cop_x_meas[k] = kNaN;
  }
  // the six joints' true angles, left hip..ankle then right
  json::Json theta = json::Json::array();
  for (const char* s : kSides) {
    for (const char* j : kJoints) {
      theta.push_back(json::NumberArray(
          pick(trace.Column(std::string("theta_") + j + "_" + s + "_true")), 6));
    }
  }
  using json::NumberArray;
  json::Json frames = json::Json::object();
  frames["t"] = NumberArray(pick_v(t), 7);
  frames["phase"] = NumberArray(pick(trace.Column("phase")), 2);
  frames["faults"] = NumberArray(pick(trace.Column("fault_bits")), 10);
  frames["theta"] = std::move(theta);
  frames["trunk"] = NumberArray(pick(trace.Column("trunk_angle")), 6);
  frames["cop_x"] = NumberArray(cop_x, 5);
  frames["cop_y"] = NumberArray(cop_y, 5);
  frames["cop_x_meas"] = NumberArray(cop_x_meas, 5);
  frames["cop_y_meas"] = NumberArray(cop_y_meas, 5);
  frames["cop_pct"] = NumberArray(pick(trace.Column("cop_pct_true")), 5);
  frames["cop_pct_meas"] = NumberArray(pick(trace.Column("cop_pct")), 5);
  frames["cop_ref_x"] = NumberArray(pick(trace.Column("cop_ref_x_meas")), 5);
  frames["seat"] = NumberArray(pick(trace.Column("seat_force")), 5);
  frames["com_x"] = NumberArray(pick(trace.Column("com_x")), 5);
  frames["com_z"] = NumberArray(pick(trace.Column("com_z")), 5);
  json::Json data = json::Json::object();
  data["schema"] = "halemu-replay/1";
  data["config"] = GeometryData(run.geometry);
  data["summary"] = SummaryData(run);
  data["frames"] = std::move(frames);
  return json::DumpCompact(data);
}

}  // namespace halemu::emu::report
