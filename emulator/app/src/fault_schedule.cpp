// SPDX-License-Identifier: MIT
#include "fault_schedule.hpp"

#include <cmath>
#include <cstdio>

#include "halemu/bridge/protocol_frame.hpp"
#include "halemu/emu/json_text.hpp"
#include "run_files.hpp"

namespace halemu::emu::run {

namespace br = halemu::bridge;

void FaultSchedule::Prepare(const std::vector<std::string>& fault_args, bool lockstep,
                            Scenario* scenario) {
  // --fault arguments join the scenario's list; every one is checked before anything runs
  for (size_t i = 0; i < fault_args.size(); ++i) {
    try {
      FaultSpec f = ParseFaultArgument(fault_args[i], "--fault " + std::to_string(i + 1));
      CheckFaultApplicable(*scenario, f);
      scenario->faults.push_back(f);
    } catch (const ScenarioError& e) {
      throw SetupError{std::string("bad fault: ") + e.what()};
    }
  }
  if (scenario->faults.empty()) return;
  if (!lockstep) {
    throw SetupError{
        "fault injection needs --mode lockstep (faults are applied period by "
        "period on simulated time)"};
  }
  try {
    FaultInjector::ApplyWorldFaults(scenario);
  } catch (const ScenarioError& e) {
    throw SetupError{std::string("bad fault: ") + e.what()};
  }
}

void FaultSchedule::Install(const Scenario& scenario, uint32_t nominal_bitrate_bps, Plant* plant) {
  if (scenario.faults.empty()) return;
  try {
    injector_ = std::make_unique<FaultInjector>(scenario, scenario.seed, nominal_bitrate_bps);
  } catch (const ScenarioError& e) {
    throw SetupError{std::string("bad fault: ") + e.what()};
  }
  plant->SetDeviceHooks(injector_.get());
  judge_ = std::make_unique<FaultJudge>(scenario, plant->TotalMassKg());
  // faults at t = 0 act from power-on (the samples of the quiet first period)
  injector_->Update(0, plant->Truth(), -1);
}

void FaultSchedule::Update(uint64_t t_us, int phase, Plant* plant, br::BusTimingModel* model,
                           TorqueCommandReceiver* commands) {
  if (!injector_) return;
  injector_->Update(t_us, plant->Truth(), phase);
  // delayed device frames go on the bus with this period's SYNC; delayed commands arrive now
  std::vector<br::Frame> held;
  injector_->DeviceBus().Release(t_us, &held);
  for (const br::Frame& f : held) {
    model->Submit(f, std::max(t_us * 1000U, model->now_ns()), 0);
  }
  held.clear();
  injector_->CommandBus().Release(t_us, &held);
  for (const br::Frame& f : held) {
    int side = 0;
    std::array<PowerUnitCommand, 3> cmds{};
    if (commands->Receive(f, &side, &cmds) == br::DecodeStatus::kOk) {
      for (int j = 0; j < 3; ++j) plant->ApplyCommand(side * 3 + j, cmds[j]);
    }
  }
}

uint64_t FaultSchedule::SubmitDeviceFrame(const br::Frame& frame, uint64_t ready_ns,
                                          br::Node node, uint64_t t_us,
                                          br::BusTimingModel* model) {
  const uint64_t ready = std::max(ready_ns, model->now_ns());
  if (!injector_) return model->Submit(frame, ready, static_cast<int>(node));
  // the node's frame through the bus faults: lost, changed, repeated, error frames first
  std::vector<br::Frame> out;
  injector_->DeviceBus().Offer(frame, t_us, &out);
  uint64_t seq = UINT64_MAX;
  for (const br::Frame& f : out) seq = model->Submit(f, ready, static_cast<int>(node));
  return seq;
}

void FaultSchedule::DeliverCommand(const br::Frame& frame, uint64_t t_us,
                                   TorqueCommandReceiver* commands, Plant* plant) {
  // what the firmware commanded (judged before the bus can change it)
  if (judge_) {
    br::TorqueCommand c;
    int sent_side = 0;
    if (br::UnpackTorqueCommand(frame.id, frame.data, frame.len, &c, &sent_side) ==
        br::DecodeStatus::kOk) {
      judge_->ObserveCommand(
          sent_side,
          {static_cast<double>(c.torque_Nm[0]), static_cast<double>(c.torque_Nm[1]),
           static_cast<double>(c.torque_Nm[2])},
          {c.enable[0], c.enable[1], c.enable[2]});
    }
  }
  // what the units of a leg receive: the command frame through the bus faults
  auto apply = [&](const br::Frame& f) {
    if (f.IsError()) return;
    int side = 0;
    std::array<PowerUnitCommand, 3> cmds{};
    if (commands->Receive(f, &side, &cmds) == br::DecodeStatus::kOk) {
      for (int j = 0; j < 3; ++j) plant->ApplyCommand(side * 3 + j, cmds[j]);
    }
  };
  if (!injector_) {
    apply(frame);
    return;
  }
  std::vector<br::Frame> frames;
  injector_->CommandBus().Offer(frame, t_us, &frames);
  for (const br::Frame& f : frames) apply(f);
}

void FaultSchedule::ObserveFaultBits(double t_s, uint32_t bits) {
  if (judge_) judge_->ObserveFaultBits(t_s, bits);
}

void FaultSchedule::Observe(const TelemetryView& view, const Plant& plant) {
  if (!judge_) return;
  // a telemetry frame's bits when they change (a held, older frame is not news)
  if (view.has_state && view.fault_bits != telemetry_fault_bits_) {
    telemetry_fault_bits_ = view.fault_bits;
    judge_->ObserveFaultBits(plant.TimeS(), view.fault_bits);
  }
  judge_->ObserveReaction(view.has_state ? view.reaction : -1);
  judge_->Observe(*injector_, plant.Truth(), view.has_state ? view.phase : -1);
}

std::vector<Verdict> FaultSchedule::Verdicts(const OracleSummary& oracle,
                                             const PassCriteria& pass) const {
  if (!judge_) return {};
  return judge_->Verdicts(*injector_, oracle, pass);
}

json::Json FaultSchedule::ToJson() const {
  json::Json items = json::Json::array();
  if (!injector_) return items;
  auto num = [](double v) { return json::Number(v, 9); };
  const auto& records = injector_->Records();
  auto hex = [](uint32_t v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08x", v);
    return std::string(buf);
  };
  const char* const kStates[] = {"error_active", "error_passive", "bus_off"};
  for (size_t k = 0; k < records.size(); ++k) {
    const FaultRecord& r = records[k];
    const FaultJudge::Seen& seen = judge_->SeenBy()[k];
    const FaultExpectation& e = judge_->Expectations()[k];
    const double applied = r.started ? static_cast<double>(r.applied_us) * 1e-6 : NAN;
    // bus rules: frames they acted on, and B8's confinement states
    long long matched = 0, affected = 0, error_frames = 0;
    json::Json states = json::Json::array();
    for (int rule : injector_->DeviceRules(static_cast<int>(k))) {
      const auto& st = injector_->DeviceBus().Stats(rule);
      matched += static_cast<long long>(st.matched);
      affected += static_cast<long long>(st.affected);
      error_frames += static_cast<long long>(st.error_frames);
      for (const auto& c : injector_->DeviceBus().StateChanges()) {
        if (c.rule != rule) continue;
        states.push_back({{"t", num(static_cast<double>(c.t_us) * 1e-6)},
                          {"state", kStates[static_cast<int>(c.state)]},
                          {"tec", c.tec}});
      }
    }
    items.push_back(
        {{"label", r.spec.Label()},
         {"id", r.spec.id},
         {"mode", r.spec.mode},
         {"target", r.spec.target},
         {"spec", r.spec.text},
         {"source", r.spec.source},
         {"line", r.spec.line},
         {"applied", r.started},
         {"t_applied", num(applied)},
         {"t_ended", num(r.ended ? static_cast<double>(r.ended_us) * 1e-6 : NAN)},
         {"phase_at_onset", r.started && r.phase_at_onset >= 0 ? json::Json(r.phase_at_onset)
                                                               : json::Json(nullptr)},
         {"t_first_seen", num(seen.first_seen_s)},
         {"first_seen_bits", hex(seen.first_bits)},
         {"first_seen_latency_s", num(seen.first_seen_s - applied)},
         {"expected_bits", hex(e.bits)},
         {"expected", e.why},
         {"detection_limit_s", num(e.limit_s)},
         {"t_detected", num(seen.detected_s)},
         {"detection_latency_s", num(seen.detected_s - applied)},
         {"bus_frames_matched", matched},
         {"bus_frames_affected", affected},
         {"bus_error_frames", error_frames},
         {"bus_states", std::move(states)}});
  }
  return items;
}

}  // namespace halemu::emu::run
