// SPDX-License-Identifier: MIT
// A run as an MCAP file for Foxglove / PlotJuggler (docs/tools.md): the run's files read
// back, the body's link poses from its URDF, every message as one NDJSON line; the MCAP
// itself is written by @mcap/core (web/src/mcap_writer.mjs, bundled at build time).
#include "mcap_export.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "halemu/bridge/frame.hpp"
#include "halemu/bridge/protocol.hpp"
#include "halemu/emu/body.hpp"
#include "halemu/emu/json.hpp"
#include "halemu/emu/json_text.hpp"
#include "halemu/emu/report/report.hpp"
#include "halemu/emu/scenario.hpp"
#include "halemu/emu/trace_units.hpp"
#include "halemu/emu/log.hpp"

extern char** environ;

namespace halemu::emu::cli {

namespace {

using json::Json;

// a number of the stream: 9 significant digits, NaN as null
Json Num(double v) { return json::Number(v, 9); }

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Log time in ns of a time in s (the run's clock: simulated time from its start).
long long Ns(double t_s) { return std::llround(t_s * 1e9); }

// Foxglove's time {sec, nsec}.
Json Stamp(long long ns) { return {{"sec", ns / 1000000000LL}, {"nsec", ns % 1000000000LL}}; }

// ---- the URDF's joints (tinyxml2), for the transforms of every link ----

struct UrdfJoint {
  std::string name, type, parent, child;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};

Eigen::Vector3d ParseVector(const char* text, const Eigen::Vector3d& fallback) {
  if (text == nullptr) return fallback;
  std::istringstream in(text);
  Eigen::Vector3d v;
  if (!(in >> v.x() >> v.y() >> v.z())) return fallback;
  return v;
}

std::vector<UrdfJoint> ParseUrdfJoints(const std::string& urdf, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(urdf.c_str()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(source + ": not XML: " + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw std::runtime_error(source + ": no <robot>");
  std::vector<UrdfJoint> joints;
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    UrdfJoint u;
    u.name = j->Attribute("name") ? j->Attribute("name") : "";
    u.type = j->Attribute("type") ? j->Attribute("type") : "";
    const auto* parent = j->FirstChildElement("parent");
    const auto* child = j->FirstChildElement("child");
    if (parent == nullptr || child == nullptr || !parent->Attribute("link") ||
        !child->Attribute("link")) {
      throw std::runtime_error(source + ": joint '" + u.name + "' without parent or child link");
    }
    u.parent = parent->Attribute("link");
    u.child = child->Attribute("link");
    if (const auto* o = j->FirstChildElement("origin")) {
      const Eigen::Vector3d xyz = ParseVector(o->Attribute("xyz"), Eigen::Vector3d::Zero());
      const Eigen::Vector3d rpy = ParseVector(o->Attribute("rpy"), Eigen::Vector3d::Zero());
      u.origin = Eigen::Translation3d(xyz) * Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
    }
    if (const auto* a = j->FirstChildElement("axis")) {
      u.axis = ParseVector(a->Attribute("xyz"), Eigen::Vector3d::UnitX()).normalized();
    }
    joints.push_back(u);
  }
  return joints;
}

Json TransformJson(long long ns, const std::string& parent, const std::string& child,
                   const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.rotation());
  const Eigen::Vector3d p = pose.translation();
  Json m = Json::object();
  m["timestamp"] = Stamp(ns);
  m["parent_frame_id"] = parent;
  m["child_frame_id"] = child;
  m["translation"] = {{"x", Num(p.x())}, {"y", Num(p.y())}, {"z", Num(p.z())}};
  m["rotation"] = {{"x", Num(q.x())}, {"y", Num(q.y())}, {"z", Num(q.z())}, {"w", Num(q.w())}};
  return m;
}

// ---- the trace's columns by topic ----

// The topic of a trace column (every column lands on one; new columns on /halemu/other).
std::string TopicOfColumn(const std::string& c) {
  const auto starts = [&](const char* p) { return c.rfind(p, 0) == 0; };
  if (starts("theta_") || starts("tau_")) return "/halemu/joints";
  if (c.find("cop") != std::string::npos) return "/halemu/cop";
  if (starts("frf_") || starts("airbag_")) return "/halemu/pads";
  if (c == "seat_force" || c == "hoist_force" || starts("arm_")) return "/halemu/loads";
  if (starts("trunk_angle") || starts("com_") || c == "pelvis_z" || starts("accel_")) {
    return "/halemu/body";
  }
  if (c == "phase" || c == "fault_bits" || c == "reaction") return "/halemu/firmware";
  if (c == "bus_load") return "/halemu/bus";
  return "/halemu/other";
}

// Foxglove's time schema, the same text @foxglove/schemas uses.
Json TimeSchema() {
  return {{"type", "object"},
          {"title", "time"},
          {"properties",
           {{"sec", {{"type", "integer"}, {"minimum", 0}}},
            {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}}};
}

// One output line: a channel, or a message.
class Stream {
 public:
  explicit Stream(std::FILE* out) : out_(out) {}
  // A channel with one of @foxglove/schemas' well-known schemas ("foxglove.Log") or its own
  // JSON Schema; returns its id.
  int Channel(const std::string& topic, const std::string& schema_name,
              const Json& schema_json = Json()) {
    const int id = next_id_++;
    Json c = {{"id", id}, {"topic", topic}, {"schema", schema_name}};
    if (!schema_json.is_null()) c["schema_json"] = schema_json;
    Write({{"channel", std::move(c)}});
    return id;
  }
  void Message(int channel, long long ns, Json message) {
    Write({{"c", channel}, {"t", ns}, {"m", std::move(message)}});
    ++messages_;
  }
  void Metadata(const std::string& name, const std::map<std::string, std::string>& values) {
    Write({{"metadata", {{"name", name}, {"values", values}}}});
  }
  std::size_t Messages() const { return messages_; }

 private:
  void Write(const Json& doc) {
    const std::string line = doc.dump(-1, ' ', false, Json::error_handler_t::replace);
    std::fwrite(line.data(), 1, line.size(), out_);
    std::fputc('\n', out_);
  }
  std::FILE* out_;
  int next_id_ = 1;
  std::size_t messages_ = 0;
};

// A CAN frame of can.log, can_msgs/Frame-shaped, with the DBC's name and decoded signals.
Json CanFrameJson(const bridge::Frame& f, long long ns, const std::string& iface) {
  Json data = Json::array();
  for (uint8_t i = 0; i < f.len; ++i) data.push_back(f.data[i]);
  Json m = Json::object();
  m["header"] = {{"stamp", Stamp(ns)}, {"frame_id", iface}};
  m["id"] = f.id;
  m["is_rtr"] = (f.flags & bridge::kFrameRemote) != 0;
  m["is_extended"] = f.IsExtended();
  m["is_error"] = f.IsError();
  m["is_fd"] = f.IsFd();
  m["brs"] = (f.flags & bridge::kFrameBrs) != 0;
  m["dlc"] = f.len;
  m["data"] = std::move(data);
  const bridge::MessageDef* def = nullptr;
  const bridge::DecodeStatus status = f.IsError() || f.IsExtended()
                                          ? bridge::DecodeStatus::kUnknownId
                                          : bridge::CheckFrame(f.id, f.data, f.len, &def);
  if (def == nullptr && !f.IsError() && !f.IsExtended()) def = bridge::FindMessage(f.id);
  m["name"] = def ? Json(def->name) : Json(nullptr);
  m["status"] = bridge::ToString(status);
  Json signals = Json::object();
  if (def != nullptr && f.len == def->dlc) {
    for (uint8_t s = 0; s < def->signal_count; ++s) {
      const bridge::SignalDef& sig = def->signals[s];
      signals[sig.name] =
          Num(static_cast<double>(bridge::RawToPhysical(sig, bridge::ExtractRaw(f.data, sig))));
    }
  }
  m["signals"] = std::move(signals);
  return m;
}

// Log levels of foxglove.Log.
constexpr int kLogInfo = 2, kLogWarning = 3, kLogError = 4;

Json LogJson(long long ns, int level, const std::string& text, const std::string& name) {
  return {{"timestamp", Stamp(ns)}, {"level", level},          {"message", text},
          {"name", name},           {"file", "summary.json"}, {"line", 0}};
}

const char* PhaseName(int phase) {
  static const char* const kNames[] = {"sitting", "sit-to-stand", "standing", "stand-to-sit",
                                       "seating"};
  return phase >= 0 && phase <= 4 ? kNames[phase] : "?";
}

// summary.json's fields: a string as it is, another scalar as its JSON text, "" if missing
std::string FieldText(const json::Json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null() || it->is_structured()) return std::string();
  return it->is_string() ? it->get<std::string>() : it->dump();
}
// a number; NaN if missing or null
double FieldNumber(const json::Json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<double>() : std::nan("");
}
// true only for true
bool FieldTrue(const json::Json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_boolean() && it->get<bool>();
}
// a list; empty if missing
json::Json FieldList(const json::Json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_array() ? *it : json::Json::array();
}

}  // namespace

McapStreamStats WriteMcapStream(const std::string& run_dir, std::FILE* out) {
  // the run's files, read completely before anything is written
  const std::string summary_path = run_dir + "/summary.json";
  json::Json summary;
  try {
    summary = json::Parse(ReadText(summary_path), summary_path);
  } catch (const json::JsonError& e) {
    throw std::runtime_error(e.what());
  }
  if (!summary.is_object()) throw std::runtime_error(summary_path + ": not a JSON object");
  const report::TraceTable trace = report::ReadTraceCsv(run_dir + "/trace.csv");
  const std::string can_path = run_dir + "/can.log";
  const std::string can_text = ReadText(can_path);
  const std::string scenario_file = FieldText(summary, "scenario_file");
  const Scenario scenario = LoadScenario(scenario_file);
  const std::string urdf =
      scenario.wearer.urdf_path.empty()
          ? BuildBodyUrdf(WearerBodyParams(scenario.wearer.height_m, scenario.wearer.mass_kg))
          : ReadText(scenario.wearer.urdf_path);
  const BodyModel model = LoadBodyModel(urdf, scenario_file + " (body)");
  const std::vector<UrdfJoint> joints = ParseUrdfJoints(urdf, scenario_file + " (body)");
  const std::vector<TraceColumnUnit> units = TraceColumnUnits();
  std::map<std::string, const TraceColumnUnit*> unit_of;
  for (const TraceColumnUnit& u : units) unit_of[u.column] = &u;

  // the columns the poses need
  const auto column = [&](const std::string& name) {
    const std::vector<double>* c = trace.Column(name);
    if (c == nullptr) throw std::runtime_error(run_dir + "/trace.csv: no column '" + name + "'");
    return c;
  };
  const std::vector<double>& t = *column("t");
  const std::vector<double>& com_x = *column("com_x");
  const std::vector<double>& com_z = *column("com_z");
  const std::vector<double>& pelvis_z = *column("pelvis_z");
  const std::vector<double>& trunk = *column("trunk_angle");
  std::array<const std::vector<double>*, kNumJoints> theta{}, tau{};
  for (int i = 0; i < kNumJoints; ++i) {
    theta[i] = column("theta_" + std::string(UnitName(i)) + "_true");
    tau[i] = column("tau_" + std::string(UnitName(i)) + "_applied");
  }

  // can.log: every frame, with its interface
  struct CanLine {
    bridge::Frame frame;
    std::string iface;
  };
  std::vector<CanLine> frames;
  {
    std::istringstream in(can_text);
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty()) continue;
      CanLine c;
      std::string error;
      if (!bridge::ParseCandump(line, &c.frame, &error)) {
        throw std::runtime_error(can_path + ":" + std::to_string(line_no) + ": " + error);
      }
      std::istringstream fields(line);
      std::string stamp;
      fields >> stamp >> c.iface;
      frames.push_back(c);
    }
  }

  Stream s(out);
  McapStreamStats stats;
  s.Metadata("halemu", {{"run_dir", run_dir},
                        {"scenario", FieldText(summary, "scenario")},
                        {"scenario_file", scenario_file},
                        {"backend", FieldText(summary, "backend")},
                        {"halemu_version", FieldText(summary, "halemu_version")},
                        {"command_line", FieldText(summary, "command_line")},
                        {"pass", FieldText(summary, "pass")}});

  // channels
  const int ch_robot = s.Channel(
      "/robot_description", "std_msgs/String",
      {{"type", "object"},
       {"title", "std_msgs/String"},
       {"properties",
        {{"data",
          {{"type", "string"}, {"description", "the body URDF (with <visual> geometry)"}}}}}});
  const int ch_tf = s.Channel("/tf", "foxglove.FrameTransforms");
  const int ch_joints = s.Channel("/joint_states", "foxglove.JointStates");
  const int ch_log = s.Channel("/log", "foxglove.Log");
  std::map<std::string, std::vector<std::size_t>> topic_columns;
  for (std::size_t i = 0; i < trace.names.size(); ++i) {
    if (trace.names[i] != "t") topic_columns[TopicOfColumn(trace.names[i])].push_back(i);
  }
  std::map<std::string, int> ch_topic;
  for (const auto& [topic, cols] : topic_columns) {
    Json props = {{"timestamp", TimeSchema()}};
    for (std::size_t i : cols) {
      const std::string& name = trace.names[i];
      const auto u = unit_of.find(name);
      const std::string desc = u == unit_of.end()
                                   ? std::string("trace.csv column")
                                   : u->second->description + " [" + u->second->unit +
                                         "]; frame: " + u->second->frame +
                                         "; positive: " + u->second->sign;
      props[name] = {{"type", Json::array({"number", "null"})}, {"description", desc}};
    }
    std::string title = "halemu." + topic.substr(std::string("/halemu/").size());
    ch_topic[topic] = s.Channel(
        topic, title,
        {{"type", "object"},
         {"title", title},
         {"description", "trace.csv columns, one message per control period (docs/outputs.md)"},
         {"properties", std::move(props)}});
  }
  const int ch_verdicts = s.Channel(
      "/verdicts", "halemu.Verdicts",
      {{"type", "object"},
       {"title", "halemu.Verdicts"},
       {"description", "the run's verdicts and result, as summary.json has them"},
       {"properties",
        {{"timestamp", TimeSchema()},
         {"pass", {{"type", "boolean"}}},
         {"verdicts", {{"type", "array"}}},
         {"failures", {{"type", "array"}}}}}});
  const Json boolean = {{"type", "boolean"}};
  const Json integer = {{"type", "integer"}};
  const int ch_can = s.Channel(
      "/can", "halemu.CanFrame",
      {{"type", "object"},
       {"title", "halemu.CanFrame"},
       {"description",
        "a frame of can.log: can_msgs/Frame's fields (header, id, is_rtr, is_extended, "
        "is_error, dlc, data) plus is_fd, brs, the DBC message name, the decode status and the "
        "decoded signals (bridge/protocol/halemu.dbc)"},
       {"properties",
        {{"header", {{"type", "object"}}},
         {"id", integer},
         {"is_rtr", boolean},
         {"is_extended", boolean},
         {"is_error", boolean},
         {"is_fd", boolean},
         {"brs", boolean},
         {"dlc", integer},
         {"data", {{"type", "array"}, {"items", integer}}},
         {"name", {{"type", Json::array({"string", "null"})}}},
         {"status", {{"type", "string"}}},
         {"signals",
          {{"type", "object"},
           {"additionalProperties", {{"type", Json::array({"number", "null"})}}}}}}}});

  // the timeline of summary.json: phases, events, faults (log lines by time)
  std::multimap<long long, Json> log;
  for (const json::Json& p : FieldList(summary, "phases")) {
    const int phase = static_cast<int>(FieldNumber(p, "phase"));
    const long long ns = Ns(FieldNumber(p, "t"));
    log.emplace(
        ns, LogJson(ns, kLogInfo, "phase " + std::to_string(phase) + " (" + PhaseName(phase) + ")",
                    "firmware"));
  }
  for (const json::Json& e : FieldList(summary, "events")) {
    const std::string kind = FieldText(e, "kind");
    const bool bad = kind.rfind("fall", 0) == 0 || kind.rfind("controller_", 0) == 0 ||
                     kind.rfind("bus_lost", 0) == 0 || kind == "motion_resumed" ||
                     kind == "joint_past_stop" || kind == "other_contact" || kind == "hoist_loaded";
    const long long ns = Ns(FieldNumber(e, "t"));
    const std::string detail = FieldText(e, "detail");
    log.emplace(ns, LogJson(ns, bad ? kLogWarning : kLogInfo,
                            kind + (detail.empty() ? "" : ": " + detail), "oracle"));
  }
  for (const json::Json& f : FieldList(summary, "faults")) {
    const std::string label = FieldText(f, "label");
    const double applied = FieldNumber(f, "t_applied");
    if (std::isfinite(applied)) {
      log.emplace(Ns(applied),
                  LogJson(Ns(applied), kLogWarning,
                          "fault " + label + " applied (" + FieldText(f, "spec") + ")", "faults"));
    }
    const double detected = FieldNumber(f, "t_detected");
    if (std::isfinite(detected)) {
      log.emplace(Ns(detected), LogJson(Ns(detected), kLogInfo,
                                        "fault " + label + " detected after " +
                                            json::Num(FieldNumber(f, "detection_latency_s")) +
                                            " s",
                                        "faults"));
    }
  }

  // the poses: joint transforms from the URDF, the root from the trace (x through the
  // kinematic centre of mass, which is linear in root x)
  const auto root_of = [&](std::size_t row) {
    BodyState st;
    st.root_z_m = pelvis_z[row];
    st.root_pitch_rad = trunk[row];
    for (int i = 0; i < kNumJoints; ++i) st.q_rad[i] = (*theta[i])[row];
    st.root_x_m = 0.0;
    st.root_x_m = com_x[row] - KinematicCenterOfMass(model, st).x();
    return st;
  };
  std::map<std::string, int> joint_index;
  for (int i = 0; i < kNumJoints; ++i) joint_index[UnitName(i)] = i;
  const double period_s = trace.Rows() > 1 ? t[1] - t[0] : 0.001;
  const std::size_t tf_stride =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(0.01 / period_s)));

  // the messages, in time order: the URDF first, then per row the CAN frames up to its time,
  // the log lines up to its time, the row's topics
  const long long t0_ns = 0;
  s.Message(ch_robot, t0_ns, {{"data", urdf}});
  std::size_t next_frame = 0;
  auto next_log = log.begin();
  for (std::size_t row = 0; row < trace.Rows(); ++row) {
    const long long ns = Ns(t[row]);
    for (; next_frame < frames.size() &&
           static_cast<long long>(frames[next_frame].frame.t_us) * 1000LL <= ns;
         ++next_frame) {
      const CanLine& c = frames[next_frame];
      const long long fns = static_cast<long long>(c.frame.t_us) * 1000LL;
      s.Message(ch_can, fns, CanFrameJson(c.frame, fns, c.iface));
      ++stats.can_frames;
    }
    for (; next_log != log.end() && next_log->first <= ns; ++next_log) {
      s.Message(ch_log, next_log->first, next_log->second);
    }
    // the trace's topics
    for (const auto& [topic, cols] : topic_columns) {
      Json m = {{"timestamp", Stamp(ns)}};
      for (std::size_t i : cols) m[trace.names[i]] = Num(trace.columns[i][row]);
      s.Message(ch_topic[topic], ns, std::move(m));
    }
    // joint states
    {
      Json list = Json::array();
      for (int i = 0; i < kNumJoints; ++i) {
        list.push_back({{"name", UnitName(i)},
                        {"position", Num((*theta[i])[row])},
                        {"effort", Num((*tau[i])[row])}});
      }
      s.Message(ch_joints, ns, {{"timestamp", Stamp(ns)}, {"joints", std::move(list)}});
    }
    // the poses: every link, 100 Hz, and the centre of mass they give against the trace's
    const BodyState st = root_of(row);
    stats.pose_com_z_error_m = std::max(
        stats.pose_com_z_error_m, std::fabs(KinematicCenterOfMass(model, st).z() - com_z[row]));
    if (row % tf_stride == 0 || row + 1 == trace.Rows()) {
      const Eigen::Isometry3d root = Eigen::Translation3d(st.root_x_m, 0.0, st.root_z_m) *
                                     Eigen::AngleAxisd(st.root_pitch_rad, Eigen::Vector3d::UnitY());
      Json transforms = Json::array({TransformJson(ns, "world", model.links[0].name, root)});
      for (const UrdfJoint& j : joints) {
        Eigen::Isometry3d pose = j.origin;
        const auto q = joint_index.find(j.name);
        if (j.type != "fixed" && q != joint_index.end()) {
          pose = pose * Eigen::AngleAxisd(st.q_rad[q->second], j.axis);
        }
        transforms.push_back(TransformJson(ns, j.parent, j.child, pose));
      }
      s.Message(ch_tf, ns, {{"transforms", std::move(transforms)}});
    }
    stats.t_end_s = t[row];
  }
  // what is left of the bus and the log after the last row, then the verdicts
  for (; next_frame < frames.size(); ++next_frame) {
    const CanLine& c = frames[next_frame];
    const long long fns = static_cast<long long>(c.frame.t_us) * 1000LL;
    s.Message(ch_can, fns, CanFrameJson(c.frame, fns, c.iface));
    ++stats.can_frames;
  }
  for (; next_log != log.end(); ++next_log) s.Message(ch_log, next_log->first, next_log->second);
  const long long end_ns = Ns(stats.t_end_s);
  Json verdicts = Json::array(), failures = Json::array();
  for (const json::Json& v : FieldList(summary, "verdicts")) {
    const bool pass = FieldTrue(v, "pass");
    const std::string text = FieldText(v, "name") + ": " + (pass ? "pass" : "FAIL") + " (" +
                             json::Num(FieldNumber(v, "value")) + " " + FieldText(v, "unit") +
                             ", limit " + json::Num(FieldNumber(v, "limit")) + ")";
    s.Message(ch_log, end_ns, LogJson(end_ns, pass ? kLogInfo : kLogError, text, "verdicts"));
    verdicts.push_back({{"name", FieldText(v, "name")},
                        {"pass", pass},
                        {"value", Num(FieldNumber(v, "value"))},
                        {"limit", Num(FieldNumber(v, "limit"))},
                        {"unit", FieldText(v, "unit")}});
  }
  for (const json::Json& f : FieldList(summary, "failures")) {
    failures.push_back(f.is_string() ? f.get<std::string>() : f.dump());
  }
  const bool pass = FieldTrue(summary, "pass");
  s.Message(
      ch_log, end_ns,
      LogJson(end_ns, pass ? kLogInfo : kLogError,
              std::string(pass ? "PASS " : "FAIL ") + FieldText(summary, "scenario"), "halemu"));
  s.Message(ch_verdicts, end_ns,
            {{"timestamp", Stamp(end_ns)},
             {"pass", pass},
             {"verdicts", std::move(verdicts)},
             {"failures", std::move(failures)}});
  stats.messages = s.Messages();
  return stats;
}

McapExportOptions DefaultMcapExportOptions() {
  McapExportOptions o;
  const char* node = std::getenv("HALEMU_NODE");
  o.node = node != nullptr && *node != '\0' ? node : HALEMU_NODE_PATH;
  const char* writer = std::getenv("HALEMU_MCAP_WRITER");
  o.writer = writer != nullptr && *writer != '\0' ? writer : HALEMU_MCAP_WRITER_PATH;
  return o;
}

int ExportMcap(const McapExportOptions& options, bool quiet) {
  const std::string out =
      options.out_path.empty() ? options.run_dir + "/run.mcap" : options.out_path;
  const std::string part = out + ".part";
  if (access(options.writer.c_str(), R_OK) != 0) {
    log::Line(log::Level::kError) << "halemu export mcap: the MCAP writer '" << options.writer
              << "' is not there (built with the web bundle: cmake --build build --target "
                 "halemu_web_bundle; or set $HALEMU_MCAP_WRITER)";
    return 2;
  }
  // the writer: node WRITER PART, reading the stream on stdin (a writer that dies early must
  // not take halemu with it: EPIPE instead of SIGPIPE)
  std::signal(SIGPIPE, SIG_IGN);
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) {
    log::Line(log::Level::kError) << "halemu export mcap: pipe: " << std::strerror(errno);
    return 1;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[0], STDIN_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[1]);
  std::vector<std::string> args{options.node, options.writer, part};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned =
      posix_spawnp(&pid, options.node.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fd[0]);
  if (spawned != 0) {
    close(pipe_fd[1]);
    log::Line(log::Level::kError) << "halemu export mcap: cannot start '" << options.node
              << "': " << std::strerror(spawned);
    return 1;
  }
  std::FILE* to_writer = fdopen(pipe_fd[1], "w");
  McapStreamStats stats;
  int code = 0;
  try {
    stats = WriteMcapStream(options.run_dir, to_writer);
  } catch (const std::exception& e) {
    log::Line(log::Level::kError) << "halemu export mcap: " << e.what();
    code = 2;
  }
  std::fclose(to_writer);
  int status = 0;
  waitpid(pid, &status, 0);
  if (code != 0) {
    std::remove(part.c_str());
    return code;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::remove(part.c_str());
    log::Line(log::Level::kError) << "halemu export mcap: the writer failed (" << options.writer << ")";
    return 1;
  }
  if (std::rename(part.c_str(), out.c_str()) != 0) {
    log::Line(log::Level::kError) << "halemu export mcap: " << out << ": " << std::strerror(errno);
    return 1;
  }
  if (!quiet) {
    log::Line(log::Level::kInfo, log::Stream::kStderr) << "halemu: mcap " << out << " (" << stats.messages << " messages, "
              << stats.can_frames << " CAN frames, 0.." << stats.t_end_s
              << " s; poses reproduce com_z within " << stats.pose_com_z_error_m * 1000.0 << " mm)";
  }
  return 0;
}

}  // namespace halemu::emu::cli
