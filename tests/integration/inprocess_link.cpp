// SPDX-License-Identifier: MIT
#include "inprocess_link.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "halemu/emu/app/firmware_config.hpp"
#include "halemu/fw/app/params_file.hpp"

namespace halemu::test {
namespace {

uint32_t AgeUs(uint64_t now_us, uint64_t sample_us, uint32_t seq) {
  // a node not heard from since the start is as old as the run (the platform layer counts
  // from its own start the same way)
  const uint64_t since = seq == 0 ? 0 : sample_us;
  if (since > now_us) return 0;
  const uint64_t age = now_us - since;
  return age > UINT32_MAX ? UINT32_MAX : static_cast<uint32_t>(age);
}

}  // namespace

fw::Params ScenarioFirmwareParams(const emu::Scenario& scenario) {
  fw::Params params = fw::DefaultParams();
  std::string error;
  if (!fw::ParseParamsYaml(emu::FirmwareConfigYaml(scenario), scenario.source + " (firmware)",
                                &params, &error)) {
    throw std::runtime_error(error);
  }
  return params;
}

fw::Inputs InProcessLink::MakeInputs(const emu::PlantMeasurements& meas, uint64_t t_us) {
  fw::Inputs in{};
  in.t_us = t_us;
  // power units: pot counts, current, status
  for (int i = 0; i < emu::kNumJoints; ++i) {
    const auto& m = meas.power_units[static_cast<size_t>(i)];
    auto& u = in.power_unit[static_cast<size_t>(i)];
    u.pot_counts = m.pot_counts;
    u.current_A = static_cast<float>(m.current_A);
    u.status.enabled = m.enabled;
    u.status.fault_code = static_cast<uint8_t>(m.fault);
    u.fresh = m.seq != 0 && m.seq != unit_seq_[static_cast<size_t>(i)];
    u.age_us = AgeUs(t_us, m.t_us, m.seq);
    unit_seq_[static_cast<size_t>(i)] = m.seq;
  }
  // shoes: three pads and the air bag
  for (int s = 0; s < 2; ++s) {
    const auto& m = meas.shoes[static_cast<size_t>(s)];
    auto& shoe = in.shoe[static_cast<size_t>(s)];
    for (int p = 0; p < 3; ++p) {
      shoe.frf_N[static_cast<size_t>(p)] = static_cast<float>(m.frf_N[static_cast<size_t>(p)]);
    }
    shoe.airbag_kg = static_cast<float>(m.airbag_kg);
    shoe.fresh = m.seq != 0 && m.seq != shoe_seq_[static_cast<size_t>(s)];
    shoe.age_us = AgeUs(t_us, m.t_us, m.seq);
    shoe_seq_[static_cast<size_t>(s)] = m.seq;
  }
  // accelerometer
  for (int k = 0; k < 3; ++k) {
    in.accel.specific_force_mps2[static_cast<size_t>(k)] =
        static_cast<float>(meas.accel.specific_force_mps2[static_cast<size_t>(k)]);
  }
  in.accel.fresh = meas.accel.seq != 0 && meas.accel.seq != accel_seq_;
  in.accel.age_us = AgeUs(t_us, meas.accel.t_us, meas.accel.seq);
  accel_seq_ = meas.accel.seq;
  in.estop = estop;
  in.restart_request = restart_request;
  return in;
}

std::array<emu::PowerUnitCommand, emu::kNumJoints> InProcessLink::Commands(
    const fw::Outputs& out) {
  std::array<emu::PowerUnitCommand, emu::kNumJoints> cmds{};
  for (size_t i = 0; i < cmds.size(); ++i) {
    cmds[i].torque_Nm = out.torque_cmd_Nm[i];
    cmds[i].enable = out.enable[i];
  }
  return cmds;
}

emu::MonitorDisplay InProcessLink::Monitor(const fw::Telemetry& telemetry) {
  emu::MonitorDisplay d;
  d.valid = true;
  d.phase = static_cast<int>(telemetry.phase);
  d.x_cop_m = telemetry.cop_valid ? telemetry.x_cop_m : std::nan("");
  d.cop_pct = telemetry.cop_valid ? telemetry.cop_pct : std::nan("");
  return d;
}

emu::ExternalSignals InProcessLink::External(const fw::Telemetry& telemetry) {
  emu::ExternalSignals e;
  e.phase = static_cast<double>(telemetry.phase);
  for (size_t i = 0; i < e.theta_meas_rad.size(); ++i) {
    e.theta_meas_rad[i] = telemetry.joint_angle_rad[i];
  }
  if (telemetry.cop_valid) {
    e.x_cop_meas_m = telemetry.x_cop_m;
    e.cop_pct = telemetry.cop_pct;
  }
  // the references as the core has them (NaN: the ankle follows the COP)
  for (int side = 0; side < 2; ++side) {
    e.theta_ref_rad[side * 3 + 0] = telemetry.hip_ref_rad[side];
    e.theta_ref_rad[side * 3 + 1] = telemetry.knee_ref_rad[side];
    e.theta_ref_rad[side * 3 + 2] = telemetry.ankle_ref_rad[side];
  }
  return e;
}

bool InProcessResult::AllPass() const {
  if (verdicts.empty()) return false;
  for (const auto& v : verdicts) {
    if (!v.pass) return false;
  }
  return true;
}

std::string InProcessResult::Describe() const {
  std::string s = "phases:";
  char buf[160];
  for (const auto& p : phases) {
    std::snprintf(buf, sizeof buf, " %d@%.3fs", p.phase, p.t_s);
    s += buf;
  }
  std::snprintf(buf, sizeof buf, "\nfirmware fault bits seen: 0x%x\n", fault_bits_seen);
  s += buf;
  for (const auto& [t_s, bits] : fault_onsets) {
    std::snprintf(buf, sizeof buf, "  fault 0x%x latched @%.3fs\n", bits, t_s);
    s += buf;
  }
  for (const auto& v : verdicts) {
    std::snprintf(buf, sizeof buf, "  %-24s %s value %.4g limit %.4g %s\n", v.name.c_str(),
                  v.pass ? "PASS" : "FAIL", v.value, v.limit, v.unit.c_str());
    s += buf;
  }
  for (const auto& e : events) {
    std::snprintf(buf, sizeof buf, "  event %.3fs %s %s\n", e.t_s, e.kind.c_str(),
                  e.detail.c_str());
    s += buf;
  }
  return s;
}

InProcessResult RunInProcess(const emu::Scenario& scenario, const std::string& engine,
                             const fw::Params& params,
                             std::vector<fw::Telemetry>* telemetry) {
  emu::Plant plant(scenario, engine);
  emu::Oracle oracle(plant);
  fw::State state{};
  (void)fw::Init(params, &state);  // an invalid set shows as a fault bit and no enable
  InProcessLink link;
  InProcessResult result;
  result.rows.reserve(static_cast<size_t>(scenario.duration_s * 1e6 /
                                          static_cast<double>(plant.ControlPeriodUs())) + 2);
  int last_phase = -1;
  // lockstep: the core answers the samples of this period, then physics advances one period
  while (!plant.Finished()) {
    const fw::Inputs in = link.MakeInputs(plant.Measurements(), plant.TimeUs());
    const fw::Outputs out = fw::Step(params, in, &state);
    const int phase = static_cast<int>(out.telemetry.phase);
    if (phase != last_phase) {
      result.phases.push_back({phase, plant.TimeS()});
      last_phase = phase;
    }
    if ((out.telemetry.fault_bits & ~result.fault_bits_seen) != 0) {
      result.fault_onsets.emplace_back(plant.TimeS(),
                                       out.telemetry.fault_bits & ~result.fault_bits_seen);
    }
    result.fault_bits_seen |= out.telemetry.fault_bits;
    if (telemetry != nullptr) telemetry->push_back(out.telemetry);
    plant.ApplyCommands(InProcessLink::Commands(out));
    plant.SetMonitor(InProcessLink::Monitor(out.telemetry));
    plant.Advance();
    oracle.Observe(plant.Truth(), phase, out.telemetry.reaction == fw::Reaction::kLower ||
                                            out.telemetry.reaction == fw::Reaction::kReturnToSeat);
    result.rows.push_back(emu::MakeTraceRow(plant.Truth(), plant.Measurements(),
                                            InProcessLink::External(out.telemetry)));
  }
  result.verdicts = oracle.Verdicts();
  result.events = oracle.Events();
  result.summary = oracle.Summary();
  return result;
}

}  // namespace halemu::test
