// SPDX-License-Identifier: MIT
#include "halemu/emu/scenario.hpp"

#include "halemu/emu/fault_spec.hpp"
#include "scenario_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

namespace halemu::emu {

using namespace scenario_yaml;  // NOLINT: the shared strict reader

namespace {

std::string ResolvePath(const Source& src, StrictMap& map, const std::string& key) {
  const YAML::Node n = map.Raw(key);
  const std::string text = map.String(key, "");
  if (text.empty()) return "";
  std::filesystem::path p(text);
  if (p.is_relative()) p = src.dir / p;
  if (!std::filesystem::is_regular_file(p)) {
    Fail(src, n.Mark(), map.Key(key), "file '" + p.string() + "' does not exist");
  }
  return p.lexically_normal().string();
}

uint64_t Microseconds(double seconds) { return static_cast<uint64_t>(std::llround(seconds * 1e6)); }

void ParseSampling(StrictMap& m, SamplingParams* s) {
  s->period_us = Microseconds(
      m.Number("sample_period_ms", static_cast<double>(s->period_us) / 1e3, 0.1, 1000.0, "ms") /
      1e3);
  s->latency_us = Microseconds(
      m.Number("latency_ms", static_cast<double>(s->latency_us) / 1e3, 0.0, 1000.0, "ms") / 1e3);
  const double max_phase_ms = static_cast<double>(s->period_us) / 1e3;
  s->phase_us = Microseconds(
      m.Number("phase_ms", static_cast<double>(s->phase_us) / 1e3, 0.0, max_phase_ms, "ms") / 1e3);
}

void ParsePowerUnit(StrictMap& m, PowerUnitParams* p) {
  p->torque_limit_Nm = m.Number("torque_limit_Nm", p->torque_limit_Nm, 1.0, 300.0, "N m");
  p->torque_rate_limit_Nm_per_s =
      m.Number("torque_rate_limit_Nm_per_s", p->torque_rate_limit_Nm_per_s, 1.0, 1e5, "N m/s");
  p->current_loop_tau_s =
      m.Number("current_loop_tau_ms", p->current_loop_tau_s * 1e3, 0.05, 50.0, "ms") / 1e3;
  p->coulomb_friction_Nm =
      m.Number("coulomb_friction_Nm", p->coulomb_friction_Nm, 0.0, 10.0, "N m");
  p->viscous_friction_Nms_per_rad = m.Number(
      "viscous_friction_Nms_per_rad", p->viscous_friction_Nms_per_rad, 0.0, 5.0, "N m s/rad");
  p->command_timeout_us =
      Microseconds(m.Number("command_timeout_ms", static_cast<double>(p->command_timeout_us) / 1e3,
                            1.0, 1000.0, "ms") /
                   1e3);
  // the watchdog's action (docs/devices.md, "Safe states"; the suit's default: docs/safety.md)
  const std::string action = m.Choice("timeout_action", TimeoutActionName(p->timeout_action),
                                      {"torque_off", "brake", "hold"});
  p->timeout_action = action == "torque_off" ? TimeoutAction::kTorqueOff
                      : action == "brake"    ? TimeoutAction::kBrake
                                             : TimeoutAction::kHold;
  p->brake_damping_Nms_per_rad =
      m.Number("brake_damping_Nms_per_rad", p->brake_damping_Nms_per_rad, 0.1, 1000.0, "N m s/rad");
  p->hold_stiffness_Nm_per_rad =
      m.Number("hold_stiffness_Nm_per_rad", p->hold_stiffness_Nm_per_rad, 1.0, 1e5, "N m/rad");
  p->hold_damping_Nms_per_rad =
      m.Number("hold_damping_Nms_per_rad", p->hold_damping_Nms_per_rad, 0.0, 1000.0, "N m s/rad");
  p->hold_duration_us = Microseconds(m.Number(
      "hold_duration_s", static_cast<double>(p->hold_duration_us) / 1e6, 0.0, 3600.0, "s"));
  // back-drive resistance while the unit delivers no torque (docs/model.md, "A power unit
  // that is off")
  p->backdrive_breakaway_Nm =
      m.Number("backdrive_breakaway_Nm", p->backdrive_breakaway_Nm, 0.0, 50.0, "N m");
  p->backdrive_kinetic_Nm = m.Number("backdrive_kinetic_Nm",
                                     std::min(p->backdrive_kinetic_Nm, p->backdrive_breakaway_Nm),
                                     0.0, p->backdrive_breakaway_Nm, "N m");
  p->backdrive_viscous_Nms_per_rad = m.Number(
      "backdrive_viscous_Nms_per_rad", p->backdrive_viscous_Nms_per_rad, 0.0, 50.0, "N m s/rad");
  p->stick_stiffness_Nm_per_rad = m.Number("stick_stiffness_Nm_per_rad",
                                           p->stick_stiffness_Nm_per_rad, 10.0, 5000.0, "N m/rad");
  p->stick_damping_Nms_per_rad = m.Number("stick_damping_Nms_per_rad",
                                          p->stick_damping_Nms_per_rad, 0.0, 100.0, "N m s/rad");
  p->off_state = m.Choice("off_state", OffStateName(p->off_state), {"open", "shorted"}) ==
                         "shorted"
                     ? OffState::kShorted
                     : OffState::kOpen;
  p->torque_constant_Nm_per_A =
      m.Number("torque_constant_Nm_per_A", p->torque_constant_Nm_per_A, 0.1, 100.0, "N m/A");
  p->current_noise_A = m.Number("current_noise_A", p->current_noise_A, 0.0, 5.0, "A");
  p->current_resolution_A =
      m.Number("current_resolution_A", p->current_resolution_A, 1e-4, 1.0, "A");
  p->pot_offset_rad =
      m.Number("pot_offset_deg", p->pot_offset_rad / kRadPerDeg, -30.0, 30.0, "deg") * kRadPerDeg;
  p->pot_gain = m.Number("pot_gain", p->pot_gain, 0.8, 1.2, "");
  p->pot_noise_counts = m.Number("pot_noise_counts", p->pot_noise_counts, 0.0, 50.0, "counts");
  ParseSampling(m, &p->sampling);
  m.Done();
}

void ParseShoe(StrictMap& m, ShoeParams* s) {
  FrfSensorParams pad = s->pads[0];
  pad.full_scale_N = m.Number("frf_full_scale_N", pad.full_scale_N, 100.0, 5000.0, "N");
  pad.adc_bits =
      static_cast<int>(m.Unsigned("frf_adc_bits", static_cast<uint64_t>(pad.adc_bits), 8, 16));
  pad.noise_N = m.Number("frf_noise_N", pad.noise_N, 0.0, 50.0, "N");
  pad.offset_N = m.Number("frf_offset_N", pad.offset_N, -100.0, 100.0, "N");
  pad.gain = m.Number("frf_gain", pad.gain, 0.5, 1.5, "");
  s->pads.fill(pad);
  AirBagParams& bag = s->airbag;
  bag.time_constant_s = m.Number("airbag_time_constant_s", bag.time_constant_s, 0.01, 10.0, "s");
  bag.noise_kg = m.Number("airbag_noise_kg", bag.noise_kg, 0.0, 10.0, "kg");
  bag.resolution_kg = m.Number("airbag_resolution_kg", bag.resolution_kg, 0.001, 5.0, "kg");
  ParseSampling(m, &s->sampling);
  m.Done();
}

ContactParams ParseContact(StrictMap m, ContactParams c) {
  c.stiffness_N_per_m = m.Number("stiffness_N_per_m", c.stiffness_N_per_m, 1e3, 1e8, "N/m");
  c.damping_Ns_per_m = m.Number("damping_Ns_per_m", c.damping_Ns_per_m, 0.0, 1e6, "N s/m");
  c.friction = m.Number("friction", c.friction, 0.0, 2.0, "");
  m.Done();
  return c;
}

void ParseWearer(const Source& src, StrictMap m, WearerSpec* w) {
  w->body = m.Choice("body", "planar", {"planar", "3d"}) == "3d" ? WearerSpec::Body::k3d
                                                                  : WearerSpec::Body::kPlanar;
  w->height_m = m.Number("height_m", w->height_m, 1.2, 2.2, "m");
  w->mass_kg = m.Number("mass_kg", w->mass_kg, 30.0, 150.0, "kg");
  w->urdf_path = ResolvePath(src, m, "urdf");
  if (m.Has("leg_mass_scale")) {
    StrictMap a = m.Sub("leg_mass_scale");
    if (w->body != WearerSpec::Body::k3d || !w->urdf_path.empty()) {
      Fail(src, a.Mark(), m.Key("leg_mass_scale"),
           "an asymmetric wearer is the generated 3-D body's (wearer.body: 3d, no urdf)");
    }
    w->leg_mass_scale[0] = a.Number("left", 1.0, 0.5, 2.0, "(factor)");
    w->leg_mass_scale[1] = a.Number("right", 1.0, 0.5, 2.0, "(factor)");
    a.Done();
  }
  // passive joints
  {
    StrictMap p = m.Sub("passive");
    w->passive.elastic = p.Bool("elastic", w->passive.elastic);
    StrictMap d = p.Sub("damping_Nms_per_rad");
    for (int j = 0; j < 3; ++j) {
      w->passive.damping_Nms_per_rad[j] =
          d.Number(JointName(j), w->passive.damping_Nms_per_rad[j], 0.0, 5.0, "N m s/rad");
    }
    d.Done();
    w->passive.stop_stiffness_Nm_per_rad = p.Number(
        "stop_stiffness_Nm_per_rad", w->passive.stop_stiffness_Nm_per_rad, 10.0, 1e4, "N m/rad");
    w->passive.stop_damping_Nms_per_rad = p.Number(
        "stop_damping_Nms_per_rad", w->passive.stop_damping_Nms_per_rad, 0.0, 100.0, "N m s/rad");
    p.Done();
  }
  // scripted spasm bursts
  const YAML::Node list = m.List("spasms");
  if (list) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      StrictMap s(src, list[i], m.Key("spasms") + "[" + std::to_string(i) + "]", list[i].Mark());
      SpasmBurst b;
      b.onset_s = s.Number("onset_s", b.onset_s, 0.0, 3600.0, "s");
      b.duration_s = s.Number("duration_s", b.duration_s, 0.01, 60.0, "s");
      b.torque_Nm = s.Number("torque_Nm", b.torque_Nm, -80.0, 80.0, "N m (flexion positive)");
      const std::string side = s.Choice("side", "both", {"left", "right", "both"});
      b.side = side == "left" ? 0 : side == "right" ? 1 : 2;
      s.Done();
      w->spasms.push_back(b);
    }
  }
  // random spasm bursts
  {
    StrictMap r = m.Sub("random_spasms");
    RandomSpasmParams& rp = w->random_spasms;
    rp.rate_per_min = r.Number("rate_per_min", rp.rate_per_min, 0.0, 60.0, "1/min");
    rp.torque_min_Nm = r.Number("torque_min_Nm", rp.torque_min_Nm, 0.0, 80.0, "N m");
    rp.torque_max_Nm = r.Number("torque_max_Nm", rp.torque_max_Nm, rp.torque_min_Nm, 80.0, "N m");
    rp.duration_min_s = r.Number("duration_min_s", rp.duration_min_s, 0.01, 10.0, "s");
    rp.duration_max_s = r.Number("duration_max_s", rp.duration_max_s, rp.duration_min_s, 10.0, "s");
    const std::string dir = r.Choice("direction", "extensor", {"extensor", "flexor", "random"});
    rp.direction = dir == "extensor" ? -1 : dir == "flexor" ? 1 : 0;
    r.Done();
  }
  m.Done();
}

void ParseSuit(StrictMap m, SuitSpec* s) {
  {
    StrictMap k = m.Sub("knee_spring");
    KneeSpringParams& ks = s->knee_spring;
    ks.present = k.Bool("present", ks.present);
    ks.stiffness_N_per_m = k.Number("stiffness_N_per_m", ks.stiffness_N_per_m, 0.0, 1e5, "N/m");
    ks.preload_N = k.Number("preload_N", ks.preload_N, 0.0, 1000.0, "N");
    ks.moment_arm_m = k.Number("moment_arm_m", ks.moment_arm_m, 0.005, 0.1, "m");
    k.Done();
  }
  // power units: "all", then per joint (both sides), then per unit
  StrictMap pus = m.Sub("power_units");
  {
    StrictMap all = pus.Sub("all");
    PowerUnitParams base = s->power_units[0];
    const double ratings[3] = {70.0, 60.0, 40.0};
    // torque constants incl. gear, hip/knee/ankle: the suit's units differ per joint, and
    // the firmware's current check (torque_per_current_Nm_per_A) assumes these values
    const double torque_constants[3] = {7.0, 6.0, 4.0};
    // the off unit's stick damping, near critical for each joint's lightest chain (trunk
    // on the hip, shank and foot on the knee, a lifted foot on the ankle: docs/model.md)
    const double stick_dampings[3] = {40.0, 30.0, 6.0};
    const bool all_sets_stick_damping = all.Has("stick_damping_Nms_per_rad");
    const bool all_sets_limit = all.Has("torque_limit_Nm");
    const bool all_sets_kt = all.Has("torque_constant_Nm_per_A");
    ParsePowerUnit(all, &base);
    for (int j = 0; j < 3; ++j) {
      PowerUnitParams p = base;
      if (!all_sets_limit) p.torque_limit_Nm = ratings[j];
      if (!all_sets_kt) p.torque_constant_Nm_per_A = torque_constants[j];
      if (!all_sets_stick_damping) p.stick_damping_Nms_per_rad = stick_dampings[j];
      StrictMap joint = pus.Sub(JointName(j));
      ParsePowerUnit(joint, &p);
      for (int side = 0; side < 2; ++side) {
        PowerUnitParams u = p;
        StrictMap unit = pus.Sub(UnitName(side * 3 + j));
        ParsePowerUnit(unit, &u);
        s->power_units[side * 3 + j] = u;
      }
    }
  }
  pus.Done();
  m.Done();
}

void ParseFirmware(const Source& src, StrictMap m, FirmwareSpec* f) {
  f->params_file = ResolvePath(src, m, "params_file");
  const YAML::Node o = m.Raw("overrides");
  if (o && !o.IsNull()) {
    if (!o.IsMap())
      Fail(src, o.Mark(), m.Key("overrides"), std::string("expected a map, got ") + KindName(o));
    StrictMap check(src, o, m.Key("overrides"), o.Mark());  // duplicate keys
    for (const auto& kv : o) {
      if (!kv.second.IsScalar()) {
        Fail(src, kv.second.Mark(), m.Key("overrides") + "." + kv.first.Scalar(),
             std::string("expected a scalar value, got ") + KindName(kv.second));
      }
      f->overrides[kv.first.Scalar()] = kv.second.Scalar();
      f->override_lines[kv.first.Scalar()] = kv.first.Mark().line + 1;
    }
  }
  m.Done();
}

void ParsePass(const Source& src, StrictMap m, PassCriteria* p) {
  if (m.Has("standing_reached_by_s")) {
    p->standing_reached_by_s = m.Number("standing_reached_by_s", 0.0, 0.0, 3600.0, "s");
  }
  auto flag = [&](const char* key, std::optional<bool>* out) {
    if (m.Has(key)) *out = m.Bool(key, true);
  };
  flag("seated_at_end", &p->seated_at_end);
  flag("no_fall", &p->no_fall);
  flag("hoist_never_loaded", &p->hoist_never_loaded);
  flag("joints_within_stops", &p->joints_within_stops);
  flag("no_other_contact", &p->no_other_contact);
  flag("com_supported", &p->com_supported);
  flag("no_transfer_started", &p->no_transfer_started);
  flag("reaction_performed", &p->reaction_performed);
  if (m.Has("cop_pct_within")) {
    const auto r = m.Numbers<2>("cop_pct_within", {0.0, 100.0}, -100.0, 200.0, "%");
    if (r[0] >= r[1]) {
      Fail(src, m.Raw("cop_pct_within").Mark(), m.Key("cop_pct_within"),
           "expected [low, high] with low < high, %");
    }
    p->cop_pct_within = r;
  }
  if (m.Has("max_seat_force_N")) {
    p->max_seat_force_N = m.Number("max_seat_force_N", 0.0, 0.0, 1e5, "N");
  }
  m.Done();
}

void ParseOracle(StrictMap m, OracleSpec* o) {
  o->fast_descent_mps = m.Number("fast_descent_mps", o->fast_descent_mps, 0.05, 5.0, "m/s");
  o->descent_without_sit_mps =
      m.Number("descent_without_sit_mps", o->descent_without_sit_mps, 0.01, 5.0, "m/s");
  o->stop_tolerance_rad =
      m.Number("stop_tolerance_deg", o->stop_tolerance_rad / kRadPerDeg, 0.0, 20.0, "deg") *
      kRadPerDeg;
  o->seat_contact_N = m.Number("seat_contact_N", o->seat_contact_N, 1.0, 1000.0, "N");
  o->hoist_loaded_N = m.Number("hoist_loaded_N", o->hoist_loaded_N, 0.1, 1000.0, "N");
  o->bar_support_N = m.Number("bar_support_N", o->bar_support_N, 0.0, 2000.0, "N");
  o->side_fall_roll_rad =
      m.Number("side_fall_roll_deg", o->side_fall_roll_rad / kRadPerDeg, 3.0, 85.0, "deg") *
      kRadPerDeg;
  o->standing_knee_rad =
      m.Number("standing_knee_deg", o->standing_knee_rad / kRadPerDeg, 0.0, 45.0, "deg") *
      kRadPerDeg;
  o->standing_hip_rad =
      m.Number("standing_hip_deg", o->standing_hip_rad / kRadPerDeg, 0.0, 60.0, "deg") * kRadPerDeg;
  o->seated_knee_rad =
      m.Number("seated_knee_deg", o->seated_knee_rad / kRadPerDeg, 20.0, 120.0, "deg") * kRadPerDeg;
  m.Done();
}

/// The 1-based line of the first tab in a line's leading whitespace, at or before line
/// `upto` (0-based; -1: anywhere), or 0 when there is none.
int IndentTabLine(const std::string& text, int upto) {
  int line = 0;
  bool leading = true;
  for (char c : text) {
    if (upto >= 0 && line > upto) break;
    if (c == '\n') {
      ++line;
      leading = true;
    } else if (leading && c == '\t') {
      return line + 1;
    } else if (c != ' ') {
      leading = false;
    }
  }
  return 0;
}

// ---- faults (docs/faults.md) ----

std::string FaultNum(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

/// One entry of the faults list (or a --fault argument): the row, its mode and target, one
/// trigger, the duration and only the mode's parameters (in range; file units -> SI).
FaultSpec ParseFault(const Source& src, StrictMap m) {
  FaultSpec f;
  f.source = src.name;
  f.line = m.Mark().is_null() ? 0 : m.Mark().line + 1;
  // the row
  const YAML::Node id_node = m.Raw("id");
  if (!id_node) Fail(src, m.Mark(), m.Key("id"), "missing (a catalogue row such as S2, B5)");
  f.id = m.String("id", "");
  const FaultRowDef* row = FindFaultRow(f.id);
  if (row == nullptr) {
    const auto& unsupported = UnsupportedFaultRows();
    const auto it = unsupported.find(f.id);
    if (it != unsupported.end()) {
      Fail(src, id_node.Mark(), m.Key("id"),
           "fault '" + f.id + "' cannot be injected by this emulator (" + it->second +
               "); an unsupported fault is an error, never a silent no-op");
    }
    std::string ids;
    for (const FaultRowDef& r : FaultCatalogue())
      ids += (ids.empty() ? "" : ", ") + std::string(r.id);
    Fail(src, id_node.Mark(), m.Key("id"), "unknown fault '" + f.id + "' (known: " + ids + ")");
  }
  // its form
  std::string modes;
  for (const FaultModeDef& md : row->modes) {
    if (*md.mode) modes += (modes.empty() ? "" : ", ") + std::string(md.mode);
  }
  const FaultModeDef* mode = &row->modes.front();
  if (m.Has("mode")) {
    const YAML::Node n = m.Raw("mode");
    const std::string text = m.String("mode", "");
    mode = nullptr;
    for (const FaultModeDef& md : row->modes) {
      if (*md.mode && text == md.mode) mode = &md;
    }
    if (mode == nullptr) {
      Fail(src, n.Mark(), m.Key("mode"),
           "fault " + f.id + " has " +
               (modes.empty() ? std::string("no modes") : "modes " + modes) + "; got '" + text +
               "'");
    }
  }
  f.mode = mode->mode;
  // its target
  const std::string targets = FaultTargetNames(row->targets);
  if (!m.Has("target")) {
    if (row->targets.size() == 1 && FaultTargetNames(row->targets).find(',') == std::string::npos) {
      f.target = targets;  // one possible target: implied
    } else {
      Fail(src, m.Mark(), m.Key("target"),
           "missing; fault " + f.id + " acts on one of: " + targets);
    }
  } else {
    f.target = m.String("target", "");
  }
  if (!ResolveFaultTarget(f.target, row->targets, &f.target_kind, &f.target_index)) {
    const YAML::Node n = m.Raw("target");
    Fail(src, n ? n.Mark() : m.Mark(), m.Key("target"),
         "fault " + f.id + " cannot act on '" + f.target + "' (allowed: " + targets + ")");
  }
  // one trigger
  const int triggers = (m.Has("at_s") ? 1 : 0) + (m.Has("on_phase") ? 1 : 0) +
                       (m.Has("below_deg") ? 1 : 0) + (m.Has("above_deg") ? 1 : 0);
  if (triggers > 1) {
    Fail(src, m.Mark(), m.Key("trigger"),
         "give one trigger: at_s, on_phase, or joint with below_deg or above_deg");
  }
  std::string text =
      "id=" + f.id + (f.mode.empty() ? "" : ",mode=" + f.mode) + ",target=" + f.target;
  FaultTrigger& t = f.trigger;
  if (m.Has("on_phase")) {
    t.kind = FaultTriggerKind::kOnPhase;
    t.phase = static_cast<int>(m.Unsigned("on_phase", 0, 0, 15));
    text += ",on_phase=" + std::to_string(t.phase);
  } else if (m.Has("below_deg") || m.Has("above_deg")) {
    const bool below = m.Has("below_deg");
    t.kind = below ? FaultTriggerKind::kJointBelow : FaultTriggerKind::kJointAbove;
    const char* key = below ? "below_deg" : "above_deg";
    t.angle_rad = m.Number(key, 0.0, -90.0, 180.0, "deg") * kRadPerDeg;
    if (!m.Has("joint"))
      Fail(src, m.Mark(), m.Key("joint"), std::string("missing (required by ") + key + ")");
    const std::string joint = m.String("joint", "");
    FaultTargetKind kind = FaultTargetKind::kUnit;
    if (!ResolveFaultTarget(joint, {FaultTargetKind::kUnit}, &kind, &t.joint)) {
      Fail(src, m.Raw("joint").Mark(), m.Key("joint"),
           "'" + joint +
               "' is not a joint (allowed: " + FaultTargetNames({FaultTargetKind::kUnit}) + ")");
    }
    text += ",joint=" + joint + "," + key + "=" + FaultNum(t.angle_rad / kRadPerDeg);
  } else {
    t.kind = FaultTriggerKind::kAtTime;
    t.at_s = m.Number("at_s", 0.0, 0.0, 3600.0, "s");
    text += ",at_s=" + FaultNum(t.at_s);
  }
  if (m.Has("joint") && t.kind != FaultTriggerKind::kJointBelow &&
      t.kind != FaultTriggerKind::kJointAbove) {
    Fail(src, m.Raw("joint").Mark(), m.Key("joint"), "only with below_deg or above_deg");
  }
  if (m.Has("after_s")) {
    if (t.kind == FaultTriggerKind::kAtTime) {
      Fail(src, m.Raw("after_s").Mark(), m.Key("after_s"),
           "only with on_phase or a joint trigger (at_s is already a time)");
    }
    t.after_s = m.Number("after_s", 0.0, 0.0, 3600.0, "s");
    text += ",after_s=" + FaultNum(t.after_s);
  }
  if (m.Has("duration_s")) {
    f.duration_s = m.Number("duration_s", 0.0, 0.001, 3600.0, "s");
    text += ",duration_s=" + FaultNum(f.duration_s);
  }
  // the mode's parameters
  for (const FaultParamDef& p : mode->params) {
    double value = p.def;
    if (!p.words.empty()) {
      if (m.Has(p.name)) {
        const YAML::Node n = m.Raw(p.name);
        const std::string word = m.String(p.name, "");
        std::string list;
        value = -1.0;
        for (std::size_t i = 0; i < p.words.size(); ++i) {
          list += (i ? ", " : "") + std::string(p.words[i]);
          if (word == p.words[i]) value = static_cast<double>(i);
        }
        if (value < 0.0)
          Fail(src, n.Mark(), m.Key(p.name), "expected one of: " + list + "; got '" + word + "'");
      }
      text += "," + std::string(p.name) + "=" + p.words[static_cast<std::size_t>(value)];
      f.params[p.name] = value;
      continue;
    }
    if (m.Has(p.name)) {
      value = m.Number(p.name, 0.0, p.lo, p.hi, p.unit);
      text += "," + std::string(p.name) + "=" + FaultNum(value);
    }
    f.params[p.name] = std::isnan(value) ? value : (value < p.lo ? value : value * p.to_si);
  }
  m.Done();
  f.text = text;
  return f;
}

Scenario ParseRoot(const Source& src, const YAML::Node& doc) {
  Scenario sc;
  sc.source = src.name;
  StrictMap root(src, doc, "", doc.Mark());
  if (!doc || doc.IsNull()) Fail(src, doc.Mark(), "<top level>", "empty scenario");
  sc.name = root.String("name", std::filesystem::path(src.name).stem().string());
  sc.description = root.String("description", "");
  sc.duration_s = root.Number("duration_s", sc.duration_s, 0.01, 86400.0, "s");
  sc.seed = root.Unsigned("seed", sc.seed, 0, UINT64_MAX);
  // time base: the physics step must divide the control period
  {
    const YAML::Node n = root.Raw("physics_step_s");
    sc.control_period_us = Microseconds(root.Number("control_period_s", 1e-3, 1e-4, 0.02, "s"));
    sc.physics_step_us = Microseconds(root.Number("physics_step_s", 1e-3, 5e-5, 5e-3, "s"));
    if (sc.control_period_us % sc.physics_step_us != 0) {
      Fail(src, n ? n.Mark() : root.Mark(), "physics_step_s",
           "must divide control_period_s (" +
               Num(static_cast<double>(sc.control_period_us) * 1e-6) + " s) into whole sub-steps");
    }
  }
  ParseWearer(src, root.Sub("wearer"), &sc.wearer);
  ParseSuit(root.Sub("suit"), &sc.suit);
  {
    StrictMap c = root.Sub("chair");
    sc.chair.present = c.Bool("present", sc.chair.present);
    sc.chair.height_m = c.Number("height_m", sc.chair.height_m, 0.30, 0.70, "m");
    sc.chair.front_edge_x_m = c.Number("front_edge_x_m", sc.chair.front_edge_x_m, -0.5, 0.3, "m");
    sc.chair.depth_m = c.Number("depth_m", sc.chair.depth_m, 0.2, 0.8, "m");
    sc.chair.width_m = c.Number("width_m", sc.chair.width_m, 0.2, 1.0, "m");
    c.Done();
  }
  {
    StrictMap c = root.Sub("contact");
    sc.foot_floor = ParseContact(c.Sub("foot_floor"), sc.foot_floor);
    sc.body_chair = ParseContact(c.Sub("body_chair"), sc.body_chair);
    c.Done();
  }
  {
    StrictMap s = root.Sub("start");
    const std::string posture = s.Choice("posture", "seated", {"seated", "standing"});
    sc.start.posture =
        posture == "seated" ? StartSpec::Posture::kSeated : StartSpec::Posture::kStanding;
    sc.start.knee_rad = s.Number("knee_deg", 90.0, 60.0, 110.0, "deg") * kRadPerDeg;
    sc.start.trunk_rad = s.Number("trunk_deg", 0.0, -20.0, 45.0, "deg") * kRadPerDeg;
    sc.start.settle_s = s.Number("settle_s", sc.start.settle_s, 0.0, 5.0, "s");
    sc.start.settle_hold = s.Bool("settle_hold", sc.start.settle_hold);
    sc.start.settle_release_s =
        s.Number("settle_release_s", sc.start.settle_release_s, 0.0, 2.0, "s");
    s.Done();
    if (sc.start.posture == StartSpec::Posture::kSeated && !sc.chair.present) {
      Fail(src, s.Mark(), "start.posture", "seated needs chair.present: true");
    }
  }
  {
    StrictMap d = root.Sub("devices");
    {
      StrictMap shoe = d.Sub("shoe");
      ShoeParams base = sc.devices.shoes[0];
      ParseShoe(shoe, &base);
      for (int side = 0; side < 2; ++side) {
        ShoeParams one = base;
        StrictMap s = d.Sub(side == 0 ? "shoe_l" : "shoe_r");
        ParseShoe(s, &one);
        sc.devices.shoes[side] = one;
      }
    }
    {
      StrictMap a = d.Sub("accelerometer");
      AccelParams& ap = sc.devices.accelerometer;
      const auto pos = a.Numbers<3>(
          "position_m",
          {ap.position_in_root_m.x(), ap.position_in_root_m.y(), ap.position_in_root_m.z()}, -0.5,
          0.8, "m (root frame)");
      ap.position_in_root_m = Eigen::Vector3d(pos[0], pos[1], pos[2]);
      const auto bias = a.Numbers<3>("bias_mps2", {0.0, 0.0, 0.0}, -10.0, 10.0, "m/s^2");
      ap.bias_mps2 = Eigen::Vector3d(bias[0], bias[1], bias[2]);
      ap.noise_mps2 = a.Number("noise_mps2", ap.noise_mps2, 0.0, 5.0, "m/s^2");
      ap.range_mps2 = a.Number("range_g", ap.range_mps2 / 9.80665, 1.0, 16.0, "g") * 9.80665;
      ap.adc_bits =
          static_cast<int>(a.Unsigned("adc_bits", static_cast<uint64_t>(ap.adc_bits), 8, 16));
      ap.bandwidth_Hz = a.Number("bandwidth_Hz", ap.bandwidth_Hz, 1.0, 2000.0, "Hz");
      ParseSampling(a, &ap.sampling);
      a.Done();
    }
    d.Done();
  }
  ParsePatient(src, root.Sub("patient"), &sc.patient);
  ParseBars(src, root.Sub("bars"), sc.wearer.body == WearerSpec::Body::k3d, &sc.bars);
  {
    StrictMap h = root.Sub("hoist");
    HoistParams& hp = sc.hoist;
    hp.present = h.Bool("present", hp.present);
    hp.anchor_x_m = h.Number("anchor_x_m", hp.anchor_x_m, -2.0, 2.0, "m");
    hp.anchor_z_m = h.Number("anchor_z_m", hp.anchor_z_m, 1.0, 4.0, "m");
    hp.engage_height_m =
        h.Number("engage_height_m", hp.engage_height_m, 0.0, hp.anchor_z_m - 0.1, "m");
    hp.stiffness_N_per_m = h.Number("stiffness_N_per_m", hp.stiffness_N_per_m, 100.0, 1e6, "N/m");
    hp.damping_Ns_per_m = h.Number("damping_Ns_per_m", hp.damping_Ns_per_m, 0.0, 1e5, "N s/m");
    h.Done();
  }
  ParseFirmware(src, root.Sub("firmware"), &sc.firmware);
  // faults: each parsed strictly against the catalogue, then checked against the world
  {
    const YAML::Node list = root.List("faults");
    if (list) {
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string key = "faults[" + std::to_string(i) + "]";
        sc.faults.push_back(ParseFault(src, StrictMap(src, list[i], key, list[i].Mark())));
      }
    }
  }
  ParsePass(src, root.Sub("pass"), &sc.pass);
  ParseOracle(root.Sub("oracle"), &sc.oracle);
  // compare: read by `halemu compare` (its tolerances, docs/engines.md), not by a run
  if (const YAML::Node c = root.Raw("compare"); c && !c.IsNull() && !c.IsMap()) {
    Fail(src, c.Mark(), "compare", std::string("expected a map, got ") + KindName(c));
  }
  root.Done();
  for (const FaultSpec& f : sc.faults) CheckFaultApplicable(sc, f);
  return sc;
}

}  // namespace

const char* JointName(int joint) {
  static const char* const kNames[3] = {"hip", "knee", "ankle"};
  return joint >= 0 && joint < 3 ? kNames[joint] : "?";
}

std::string UnitName(int index) {
  return std::string(JointName(index % 3)) + (index / 3 == 0 ? "_l" : "_r");
}

void CheckFaultApplicable(const Scenario& sc, const FaultSpec& f) {
  const std::string where =
      f.source + (f.line > 0 ? ":" + std::to_string(f.line) : "") + ": " + f.Label() + ": ";
  const bool at_start = f.trigger.kind == FaultTriggerKind::kAtTime && f.trigger.at_s == 0.0;
  // a trigger that cannot fire within the run wastes it (and proves nothing): refused
  const bool timed = f.trigger.kind == FaultTriggerKind::kAtTime;
  const double trigger_s = timed ? f.trigger.at_s : f.trigger.after_s;
  if (trigger_s >= sc.duration_s) {
    throw ScenarioError(where + (timed ? "at_s" : "after_s") + ": " + FaultNum(trigger_s) +
                        " s is past the end of the run (allowed [0, " + FaultNum(sc.duration_s) +
                        ") s: the scenario's duration_s is " + FaultNum(sc.duration_s) + " s)");
  }
  if (f.id == "A7" && !at_start) {
    throw ScenarioError(where +
                        "A7 is a property of the units (their watchdog's action): it exists "
                        "from power-on, give at_s: 0");
  }
  if (f.id == "A4" && !at_start) {
    throw ScenarioError(where +
                        "A4 is a configuration fault (wrong direction or gear ratio): it exists "
                        "from power-on, give at_s: 0");
  }
  if (f.id == "W5") {
    if (!at_start || sc.start.posture != StartSpec::Posture::kStanding) {
      throw ScenarioError(where +
                          "the physics backends cannot move or remove the chair during a run: W5 "
                          "needs a standing start (start.posture: standing) and at_s: 0, so the "
                          "chair is changed before he first reaches for it");
    }
    if (!sc.chair.present)
      throw ScenarioError(where + "the scenario has no chair (chair.present: false)");
  }
  if (f.id == "B6" && f.target_kind == FaultTargetKind::kCommand) {
    throw ScenarioError(where + "B6 (masquerade) applies to device nodes, not to command frames");
  }
  if (f.id == "B6" && static_cast<int>(f.Param("as")) ==
                          (f.target_kind == FaultTargetKind::kUnit    ? f.target_index
                           : f.target_kind == FaultTargetKind::kShoe  ? 6 + f.target_index
                           : f.target_kind == FaultTargetKind::kAccel ? 8
                                                                      : 9)) {
    throw ScenarioError(where + "B6: 'as' must be another node than the target");
  }
  if (f.duration_s < std::numeric_limits<double>::infinity() && f.id == "P4") {
    throw ScenarioError(where + "P4 restores power after off_ms; it takes no duration_s");
  }
}

FaultSpec ParseFaultArgument(const std::string& text, const std::string& source_name) {
  // key=value,key=value -> a YAML flow map, parsed like a faults list entry
  std::string yaml = "{";
  std::stringstream ss(text);
  std::string item;
  bool first = true;
  while (std::getline(ss, item, ',')) {
    const size_t eq = item.find('=');
    if (item.empty() || eq == std::string::npos || eq == 0) {
      throw ScenarioError(source_name + ": '" + item +
                          "' is not key=value (e.g. id=S2,target=knee_l,at_s=2,offset_deg=15)");
    }
    yaml += (first ? "" : ", ") + item.substr(0, eq) + ": " + item.substr(eq + 1);
    first = false;
  }
  yaml += "}";
  Source src{source_name, std::filesystem::current_path()};
  YAML::Node doc;
  try {
    doc = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source_name + ": cannot read '" + text + "': " + e.msg);
  }
  return ParseFault(src, StrictMap(src, doc, "fault", YAML::Mark::null_mark()));
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& source_name) {
  Source src{source_name, std::filesystem::path(source_name).parent_path()};
  YAML::Node doc;
  try {
    doc = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    // yaml-cpp reports a tab in the indentation as whatever it makes of the line ("illegal
    // map value"): name the tab, the first at or before the error's line
    const int tab_line = IndentTabLine(yaml_text, e.mark.is_null() ? -1 : e.mark.line);
    if (tab_line > 0) {
      throw ScenarioError(src.name + ":" + std::to_string(tab_line) +
                          ": YAML syntax error: a tab in the indentation (YAML indents with "
                          "spaces only)");
    }
    throw ScenarioError(Where(src, e.mark) + ": YAML syntax error: " + e.msg);
  }
  return ParseRoot(src, doc);
}

Scenario LoadScenario(const std::string& path) {
  // a folder opens like a file but reads as nothing: it must not pass for an empty scenario
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ScenarioError(path + ": cannot read the scenario file: it is a directory");
  }
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open the scenario file");
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": cannot read the scenario file");
  return ParseScenario(text.str(), path);
}

}  // namespace halemu::emu
