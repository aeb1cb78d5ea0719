// SPDX-License-Identifier: MIT
#include "halemu/emu/fault_injector.hpp"

#include <algorithm>
#include <cmath>

#include "halemu/bridge/protocol.hpp"

namespace halemu::emu {

namespace br = halemu::bridge;

namespace {

uint64_t Us(double s) {
  return std::isfinite(s) ? static_cast<uint64_t>(std::llround(s * 1e6)) : UINT64_MAX;
}

uint16_t ClampCounts(double counts) {
  return static_cast<uint16_t>(
      std::clamp(std::lround(counts), 0L, static_cast<long>(kPotMaxCount)));
}

/// The status and heartbeat identifiers of a device node target (empty for kCommand).
std::vector<uint32_t> NodeIds(FaultTargetKind kind, int index, bool with_heartbeat) {
  std::vector<uint32_t> ids;
  int node = 0;
  switch (kind) {
    case FaultTargetKind::kUnit:
      ids.push_back(br::kPowerUnitStatusBaseId + static_cast<uint32_t>(index));
      node = 1 + index;
      break;
    case FaultTargetKind::kShoe:
      ids.push_back(br::kShoeFrfBaseId + static_cast<uint32_t>(index));
      node = 7 + index;
      break;
    case FaultTargetKind::kAccel:
      ids.push_back(br::kAccelerometerId);
      node = 9;
      break;
    case FaultTargetKind::kEstop:
      ids.push_back(br::kEstopId);
      node = 10;
      break;
    default:
      return ids;
  }
  if (with_heartbeat) ids.push_back(br::kHeartbeatBaseId + static_cast<uint32_t>(node));
  return ids;
}

/// The status identifier of B6's `as` word (kNodeWords order of fault_spec.cpp).
uint32_t NodeWordId(int word) {
  if (word < 6) return br::kPowerUnitStatusBaseId + static_cast<uint32_t>(word);
  if (word < 8) return br::kShoeFrfBaseId + static_cast<uint32_t>(word - 6);
  if (word == 8) return br::kAccelerometerId;
  return br::kEstopId;
}

bool IsPower(const std::string& id) { return id == "P1" || id == "P2" || id == "P4"; }

}  // namespace

FaultInjector::FaultInjector(const Scenario& scenario, uint64_t seed, uint32_t nominal_bitrate_bps)
    : scenario_(scenario),
      device_bus_(DeviceSeed(seed, kFaultStreamBase - 1)),
      command_bus_(DeviceSeed(seed, kFaultStreamBase - 2)),
      bitrate_bps_(nominal_bitrate_bps) {
  for (size_t k = 0; k < scenario.faults.size(); ++k) {
    // (a world fault, W5, was checked when ApplyWorldFaults changed the world: with the chair
    // removed the scenario it is checked against here no longer has one)
    if (scenario.faults[k].id != "W5") CheckFaultApplicable(scenario, scenario.faults[k]);
    FaultRecord r;
    r.spec = scenario.faults[k];
    records_.push_back(r);
    runtime_.emplace_back();
    active_.push_back(false);
    noise_.emplace_back(seed, kFaultStreamBase + k);
    rules_.emplace_back();
    AddBusRules(k);
  }
}

bool FaultInjector::ApplyWorldFaults(Scenario* scenario) {
  bool changed = false;
  for (const FaultSpec& f : scenario->faults) {
    if (f.id == "A7") {
      // the units' own reaction to a lost master degraded to safe torque off (the suit's
      // default is docs/safety.md's; torque_off is what a unit without it does)
      CheckFaultApplicable(*scenario, f);
      for (int u = 0; u < kNumJoints; ++u) {
        if (f.target_kind == FaultTargetKind::kAll || f.target_index == u) {
          scenario->suit.power_units[static_cast<size_t>(u)].timeout_action =
              TimeoutAction::kTorqueOff;
        }
      }
      changed = true;
      continue;
    }
    if (f.id != "W5") continue;
    CheckFaultApplicable(*scenario, f);
    if (f.mode == "missing") {
      scenario->chair.present = false;
    } else {
      scenario->chair.front_edge_x_m += f.Param("dx_m");
    }
    changed = true;
  }
  return changed;
}

void FaultInjector::AddBusRules(size_t k) {
  const FaultSpec& f = records_[k].spec;
  Rules& rules = rules_[k];
  const bool command = f.target_kind == FaultTargetKind::kCommand;
  br::BusFaultStage& stage = command ? command_bus_ : device_bus_;
  std::vector<int>& into = command ? rules.command : rules.device;
  const std::vector<uint32_t> ids =
      command
          ? std::vector<uint32_t>{br::kTorqueCommandBaseId + static_cast<uint32_t>(f.target_index)}
          : NodeIds(f.target_kind, f.target_index, f.id == "B2" || f.id == "B8");
  auto add = [&](br::BusFaultRule rule) {
    for (uint32_t id : ids) {
      rule.match_id = id;
      into.push_back(stage.AddRule(rule));
    }
  };
  br::BusFaultRule rule;
  if (f.id == "B1") {
    rule.kind = br::BusFaultKind::kDrop;
    rule.count = static_cast<uint32_t>(f.Param("count"));
    add(rule);
  } else if (f.id == "B2" || f.id == "B10") {
    rule.kind = br::BusFaultKind::kDrop;
    rule.count = 0;
    add(rule);
  } else if (f.id == "B3") {
    rule.kind = br::BusFaultKind::kDelay;
    rule.delay_us = Us(f.Param("delay_ms"));
    add(rule);
  } else if (f.id == "B4") {
    rule.kind = f.mode == "duplicate" ? br::BusFaultKind::kDuplicate
                : f.mode == "reorder" ? br::BusFaultKind::kReorder
                                      : br::BusFaultKind::kStale;
    if (f.mode == "stale") rule.age_frames = static_cast<uint32_t>(f.Param("age_frames"));
    add(rule);
  } else if (f.id == "B5") {
    rule.kind = br::BusFaultKind::kCorrupt;
    rule.bits = static_cast<uint32_t>(f.Param("bits"));
    rule.probability = f.Param("probability");
    add(rule);
  } else if (f.id == "B6") {
    rule.kind = br::BusFaultKind::kMasquerade;
    rule.as_id = NodeWordId(static_cast<int>(f.Param("as")));
    add(rule);
  } else if (f.id == "B7") {
    rule.kind = br::BusFaultKind::kBadDlc;
    rule.dlc = static_cast<uint8_t>(f.Param("dlc"));
    add(rule);
  } else if (f.id == "B8") {
    rule.kind = br::BusFaultKind::kErrorFrames;
    rule.probability = f.Param("probability");
    rule.bitrate_bps = bitrate_bps_;
    rule.restart_us = Us(f.Param("restart_ms"));
    add(rule);
  } else if (f.id == "B9") {
    // the babbler starves both directions
    rule.kind = br::BusFaultKind::kBabble;
    rule.flood_id = static_cast<uint32_t>(f.Param("flood_id"));
    rules.device.push_back(device_bus_.AddRule(rule));
    rules.command.push_back(command_bus_.AddRule(rule));
  } else if (f.id == "S8") {
    // a lost node sends no heartbeat either (its samples go in OnShoeSample)
    rule.kind = br::BusFaultKind::kDrop;
    rule.match_id = br::kHeartbeatBaseId + 7U + static_cast<uint32_t>(f.target_index);
    rules.device.push_back(device_bus_.AddRule(rule));
  } else if (IsPower(f.id)) {
    // unpowered or booting nodes send no heartbeat
    rule.kind = br::BusFaultKind::kDrop;
    for (uint32_t node = 1; node <= 9; ++node) {
      rule.match_id = br::kHeartbeatBaseId + node;
      rules.device.push_back(device_bus_.AddRule(rule));
    }
  }
}

void FaultInjector::SwitchRules(size_t k, bool on, uint64_t t_us) {
  for (int i : rules_[k].device) device_bus_.SetActive(i, on, t_us);
  for (int i : rules_[k].command) command_bus_.SetActive(i, on, t_us);
}

void FaultInjector::Start(size_t k, uint64_t t_us, const PlantTruth& truth, int phase) {
  FaultRecord& r = records_[k];
  r.started = true;
  r.applied_us = t_us;
  r.phase_at_onset = phase;
  r.cmd_at_onset_Nm = truth.tau_cmd_Nm;
  r.enabled_at_onset = truth.unit_enabled;
  r.pad_load_at_onset_N = truth.pad_normal_N;
  active_[k] = true;
  if (!IsPower(r.spec.id)) SwitchRules(k, true, t_us);
}

void FaultInjector::Update(uint64_t t_us, const PlantTruth& truth, int phase) {
  now_us_ = t_us;
  for (size_t k = 0; k < records_.size(); ++k) {
    FaultRecord& r = records_[k];
    Runtime& rt = runtime_[k];
    const FaultTrigger& tr = r.spec.trigger;
    // the trigger: a time, or a condition first holding plus a delay
    if (!r.started) {
      bool fire = false;
      if (tr.kind == FaultTriggerKind::kAtTime) {
        fire = t_us >= Us(tr.at_s);
      } else {
        if (!rt.armed) {
          const double q = truth.q_rad[static_cast<size_t>(tr.joint)];
          const bool holds = tr.kind == FaultTriggerKind::kOnPhase      ? phase == tr.phase
                             : tr.kind == FaultTriggerKind::kJointBelow ? q < tr.angle_rad
                                                                        : q > tr.angle_rad;
          if (holds) {
            rt.armed = true;
            rt.armed_us = t_us;
          }
        }
        fire = rt.armed && t_us >= rt.armed_us + Us(tr.after_s);
      }
      if (fire) Start(k, t_us, truth, phase);
    }
    // the end of a finite fault
    if (r.started && !r.ended && r.spec.duration_s < 1e300 &&
        t_us >= r.applied_us + Us(r.spec.duration_s)) {
      r.ended = true;
      r.ended_us = t_us;
      active_[k] = false;
      SwitchRules(k, false, t_us);
    }
    // power faults: heartbeats off while the nodes are unpowered or booting
    if (IsPower(r.spec.id) && r.started) {
      SwitchRules(k, Unpowered(t_us) || Booting(t_us), t_us);
    }
  }
  // a unit that finished booting waits for an enable edge
  const bool booting = Booting(t_us) || Unpowered(t_us);
  for (int u = 0; u < kNumJoints; ++u) {
    bool unit_booting = booting;
    for (size_t k = 0; k < records_.size(); ++k) {
      const FaultRecord& r = records_[k];
      if (r.spec.id == "A5" && r.started && r.spec.target_index == u &&
          t_us < r.applied_us + Us(r.spec.Param("boot_ms"))) {
        unit_booting = true;
      }
    }
    if (was_booting_[u] && !unit_booting) needs_enable_edge_[u] = true;
    was_booting_[u] = unit_booting;
  }
}

bool FaultInjector::Acts(size_t k, FaultTargetKind kind, int index) const {
  const FaultSpec& f = records_[k].spec;
  return active_[k] && f.target_kind == kind && f.target_index == index;
}

bool FaultInjector::Unpowered(uint64_t t_us) const {
  for (size_t k = 0; k < records_.size(); ++k) {
    const FaultRecord& r = records_[k];
    if (!r.started) continue;
    if (r.spec.id == "P2" && active_[k]) return true;
    if (r.spec.id == "P4" && t_us < r.applied_us + Us(r.spec.Param("off_ms"))) return true;
  }
  return false;
}

bool FaultInjector::Booting(uint64_t t_us) const {
  for (size_t k = 0; k < records_.size(); ++k) {
    const FaultRecord& r = records_[k];
    if (!r.started) continue;
    const uint64_t boot = Us(r.spec.Param("boot_ms"));
    if (r.spec.id == "P4") {
      const uint64_t on = r.applied_us + Us(r.spec.Param("off_ms"));
      if (t_us >= on && t_us < on + boot) return true;
    }
    if (r.spec.id == "P1" && r.ended && r.spec.Param("brownout") > 0.5 && t_us >= r.ended_us &&
        t_us < r.ended_us + boot) {
      return true;
    }
  }
  return false;
}

bool FaultInjector::EstopPressed() const {
  for (size_t k = 0; k < records_.size(); ++k) {
    if (active_[k] && records_[k].spec.id == "W3") return true;
  }
  return false;
}

// ---- the power units ----

bool FaultInjector::OnCommand(int unit, uint64_t t_us, PowerUnitCommand* command) {
  last_enable_[static_cast<size_t>(unit)] = command->enable;
  // no power, or booting: nobody listens
  if (Unpowered(t_us) || Booting(t_us)) return false;
  for (size_t k = 0; k < records_.size(); ++k) {
    const FaultRecord& r = records_[k];
    if (r.spec.id == "A5" && r.started && r.spec.target_index == unit &&
        t_us < r.applied_us + Us(r.spec.Param("boot_ms"))) {
      return false;
    }
  }
  // after a reboot the drive stays disabled until it sees enable false, then true
  if (needs_enable_edge_[static_cast<size_t>(unit)]) {
    if (!command->enable) {
      needs_enable_edge_[static_cast<size_t>(unit)] = false;
    } else {
      command->enable = false;
    }
  }
  return true;
}

bool FaultInjector::UnitPowered(int unit, uint64_t t_us) {
  if (Unpowered(t_us) || Booting(t_us)) return false;
  for (const FaultRecord& r : records_) {
    if (r.spec.id == "A5" && r.started && r.spec.target_index == unit &&
        t_us < r.applied_us + Us(r.spec.Param("boot_ms"))) {
      return false;
    }
  }
  return true;
}

void FaultInjector::OnUnitTorque(int unit, uint64_t t_us, double* tau) {
  const size_t u = static_cast<size_t>(unit);
  if (Unpowered(t_us) || Booting(t_us)) {
    *tau = 0.0;
    return;
  }
  for (size_t k = 0; k < records_.size(); ++k) {
    const FaultRecord& r = records_[k];
    const std::string& id = r.spec.id;
    if (id == "A5" && r.started && r.spec.target_index == unit &&
        t_us < r.applied_us + Us(r.spec.Param("boot_ms"))) {
      *tau = 0.0;
      continue;
    }
    if (id == "P1" && active_[k]) *tau *= r.spec.Param("torque_fraction");
    if (!Acts(k, FaultTargetKind::kUnit, unit)) continue;
    if (id == "A1") {
      // runaway: full torque whatever the command; a disable (safe torque off) still cuts
      // it unless the fault says otherwise
      double torque = r.spec.Param("torque_Nm");
      if (std::isnan(torque)) torque = scenario_.suit.power_units[u].torque_limit_Nm;
      if (r.spec.Param("ignores_disable") > 0.5 || last_enable_[u]) *tau = torque;
    } else if (id == "A3") {
      *tau *= r.spec.Param("fraction");
    } else if (id == "A4" && r.spec.mode == "gear") {
      *tau *= r.spec.Param("ratio");
    } else if (id == "A6") {
      *tau *= r.spec.Param("derate");
    }
  }
}

bool FaultInjector::OnPowerUnitSample(int unit, PowerUnitMeasurement* m) {
  const uint64_t t = m->t_us;
  if (Unpowered(t) || Booting(t)) return false;
  const PowerUnitParams& pu = scenario_.suit.power_units[static_cast<size_t>(unit)];
  for (size_t k = 0; k < records_.size(); ++k) {
    const FaultRecord& r = records_[k];
    const std::string& id = r.spec.id;
    if (id == "A5" && r.started && r.spec.target_index == unit &&
        t < r.applied_us + Us(r.spec.Param("boot_ms"))) {
      return false;
    }
    if (!Acts(k, FaultTargetKind::kUnit, unit)) continue;
    Runtime& rt = runtime_[k];
    NoiseSource& noise = noise_[k];
    const double dt_s = static_cast<double>(t - std::min(t, r.applied_us)) * 1e-6;
    if (id == "S1") {
      if (!rt.stuck_valid) {
        rt.stuck_counts = m->pot_counts;
        rt.stuck_valid = true;
      }
      m->pot_counts = rt.stuck_counts;
    } else if (id == "S2") {
      m->pot_counts = ClampCounts(m->pot_counts + r.spec.Param("offset_deg") / kPotRadPerCount);
    } else if (id == "S3") {
      m->pot_counts =
          ClampCounts(m->pot_counts + r.spec.Param("rate_deg_per_s") * dt_s / kPotRadPerCount);
    } else if (id == "S4") {
      if (r.spec.mode == "noise") {
        m->pot_counts = ClampCounts(m->pot_counts + noise.Gaussian(r.spec.Param("noise_counts")));
      } else if (noise.Uniform() < r.spec.Param("probability")) {
        if (r.spec.mode == "spike") {
          m->pot_counts = ClampCounts(m->pot_counts + r.spec.Param("spike_deg") / kPotRadPerCount);
        } else {
          int bit = static_cast<int>(r.spec.Param("bit"));
          if (bit < 0) bit = std::min(11, static_cast<int>(noise.Uniform() * 12.0));
          m->pot_counts = static_cast<uint16_t>(m->pot_counts ^ (1U << static_cast<unsigned>(bit)));
        }
      }
    } else if (id == "S5") {
      if (r.spec.mode == "open") {
        m->pot_counts = 0;
      } else if (r.spec.mode == "short") {
        m->pot_counts = kPotMaxCount;
      } else if (r.spec.mode == "dropout") {
        return false;
      } else {
        // slow: one sample per period_ms passes
        if (rt.passed_any && t < rt.last_pass_us + Us(r.spec.Param("period_ms"))) return false;
        rt.passed_any = true;
        rt.last_pass_us = t;
      }
    } else if (id == "A1" &&
               (r.spec.Param("ignores_disable") > 0.5 || last_enable_[static_cast<size_t>(unit)])) {
      // the runaway motor's current is its torque's
      double torque = r.spec.Param("torque_Nm");
      if (std::isnan(torque)) torque = pu.torque_limit_Nm;
      m->current_A = torque / pu.torque_constant_Nm_per_A;
      m->torque_estimate_Nm = torque;
    } else if (id == "A2") {
      m->current_A = r.spec.Param("factor") * pu.torque_limit_Nm / pu.torque_constant_Nm_per_A;
      m->torque_estimate_Nm = m->current_A * pu.torque_constant_Nm_per_A;
      m->fault = PowerUnitFault::kOverCurrent;
    } else if (id == "A3" && r.spec.Param("current") < 0.5) {
      // (current: commanded, the torque lost past the current sensor, a slipping
      // transmission: the current reads the command, only the motion shows the loss)
      m->current_A *= r.spec.Param("fraction");
      m->torque_estimate_Nm *= r.spec.Param("fraction");
    } else if (id == "A4" && r.spec.mode == "direction") {
      m->pot_counts = ClampCounts(2.0 * kPotZeroCount - m->pot_counts);
    } else if (id == "A6") {
      // a derating drive limits its current
      m->fault = PowerUnitFault::kOverTemperature;
      m->current_A *= r.spec.Param("derate");
      m->torque_estimate_Nm *= r.spec.Param("derate");
    }
  }
  // a sagging supply limits every drive's current
  for (size_t k = 0; k < records_.size(); ++k) {
    if (active_[k] && records_[k].spec.id == "P1") {
      m->current_A *= records_[k].spec.Param("torque_fraction");
      m->torque_estimate_Nm *= records_[k].spec.Param("torque_fraction");
    }
  }
  return true;
}

// ---- the shoes and the accelerometer ----

bool FaultInjector::OnShoeSample(int side, ShoeMeasurement* m) {
  const uint64_t t = m->t_us;
  if (Unpowered(t) || Booting(t)) return false;
  const ShoeParams& sp = scenario_.devices.shoes[static_cast<size_t>(side)];
  for (size_t k = 0; k < records_.size(); ++k) {
    if (!Acts(k, FaultTargetKind::kShoe, side)) continue;
    const FaultRecord& r = records_[k];
    const std::string& id = r.spec.id;
    if (id == "S8") return false;
    if (id == "S6") {
      const size_t pad = static_cast<size_t>(r.spec.Param("pad"));
      if (r.spec.mode == "frozen") {
        // the pad's ADC goes on reporting the sample it had when the fault began
        Runtime& rt = runtime_[k];
        if (!rt.stuck_valid) {
          rt.stuck_valid = true;
          rt.frozen_N = m->frf_N[pad];
        }
        m->frf_N[pad] = rt.frozen_N;
      } else {
        m->frf_N[pad] = r.spec.mode == "zero" ? 0.0 : sp.pads[pad].full_scale_N;
      }
    } else if (id == "S7") {
      const double dt_s = static_cast<double>(t - std::min(t, r.applied_us)) * 1e-6;
      const double add = r.spec.Param("offset_N") + r.spec.Param("drift_N_per_s") * dt_s;
      for (size_t p = 0; p < 3; ++p) {
        m->frf_N[p] = std::clamp(m->frf_N[p] + add, 0.0, sp.pads[p].full_scale_N);
      }
    }
  }
  return true;
}

bool FaultInjector::OnAccelSample(AccelMeasurement* m) {
  const uint64_t t = m->t_us;
  if (Unpowered(t) || Booting(t)) return false;
  const double range = scenario_.devices.accelerometer.range_mps2;
  for (size_t k = 0; k < records_.size(); ++k) {
    if (!Acts(k, FaultTargetKind::kAccel, 0)) continue;
    const FaultRecord& r = records_[k];
    Runtime& rt = runtime_[k];
    if (r.spec.mode == "dropout") return false;
    if (r.spec.mode == "stuck") {
      if (!rt.stuck_valid) {
        rt.stuck_accel = m->specific_force_mps2;
        rt.stuck_valid = true;
      }
      m->specific_force_mps2 = rt.stuck_accel;
    } else if (r.spec.mode == "bias") {
      m->specific_force_mps2[0] =
          std::clamp(m->specific_force_mps2[0] + r.spec.Param("bias_g"), -range, range);
    } else {
      for (double& f : m->specific_force_mps2) {
        f = std::clamp(f + noise_[k].Gaussian(r.spec.Param("noise_mps2")), -range, range);
      }
    }
  }
  return true;
}

// ---- the wearer ----

void FaultInjector::OnWearerTorque(int joint, uint64_t /*t_us*/, double* spasm_Nm) {
  const int side = joint / 3;
  for (size_t k = 0; k < records_.size(); ++k) {
    const FaultRecord& r = records_[k];
    if (!active_[k] || r.spec.id != "W2") continue;
    if (r.spec.target_index == 2 || r.spec.target_index == side)
      *spasm_Nm += r.spec.Param("torque_Nm");
  }
}

void FaultInjector::OnArmWrench(uint64_t /*t_us*/, ArmWrench* arms) {
  for (size_t k = 0; k < records_.size(); ++k) {
    if (active_[k] && records_[k].spec.id == "W1")
      arms->force_x_N -= records_[k].spec.Param("force_N");
  }
}

}  // namespace halemu::emu
