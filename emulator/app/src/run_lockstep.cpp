// SPDX-License-Identifier: MIT
// The lockstep loop of `halemu run` (docs/running.md, timing): the emulator owns time; each
// control period it sends SYNC and the devices' samples, waits for the firmware's commands,
// then steps the world one period with them in force. After a loss (the firmware dead, the
// bus gone) the world goes on without them for a while (ObserveAfterLoss).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "halemu/bridge/protocol_frame.hpp"
#include "halemu/emu/json_text.hpp"
#include "halemu/emu/log.hpp"
#include "run_files.hpp"
#include "runner.hpp"

namespace halemu::emu::run {

namespace br = halemu::bridge;

void Runner::RunLockstep() {
  setup_cpu_s_ = SelfResources().cpu_s;
  wall_start_ns_ = MonotonicNs();
  last_progress_ns_ = wall_start_ns_;
  progress_tty_ = isatty(2) != 0;
  running_ = true;
  // power-on period: the devices sample for one period before the controller's first SYNC,
  // so SYNC 1 finds a sample in every node, as on the suit (the plant's first samples become
  // available only after their latency); the bus is quiet, the units get no command
  {
    const ScopedProfile timed(&profile_ns_.physics_ns);
    AdvancePlant();
  }
  ++periods_;
  RecordPeriod(0.0);
  uint64_t k = 1;  // SYNC counter = period index: SYNC k at t = k periods
  while (!plant_->Finished()) {
    if (SignalCaught() != 0) break;
    // --rtf: simulated time t runs at rtf x the wall clock
    if (opt_.rtf > 0.0) {
      SleepUntilNs(wall_start_ns_ + static_cast<uint64_t>(static_cast<double>(plant_->TimeUs()) *
                                                          1000.0 / opt_.rtf));
    }
    if (!Period(k)) break;
    ++k;
    Progress(false);
  }
  if ((child_died_ || firmware_hung_ || bus_lost_) && SignalCaught() == 0) ObserveAfterLoss(k);
  Progress(true);
  wall_end_ns_ = MonotonicNs();
}

// One lockstep period k, SYNC at t = k periods: the whole exchange with the firmware. Each
// block's wall time goes to its part of the loop profile (one clock read per block).
bool Runner::Period(uint64_t k) {
  LapClock clock(ProfileNowNs());
  const uint64_t sync_ns = plant_->TimeUs() * 1000U;
  const uint64_t period_ns = scenario_.control_period_us * 1000U;
  BeginPeriod(plant_->TimeUs());
  // 1. SYNC, the devices' measurements and the timers' frames go out
  uint64_t measurements_done_ns = sync_ns;
  PressButtons();
  SendPeriodFrames(sync_ns, static_cast<uint8_t>(k & 0xFFU), &measurements_done_ns);
  clock.Lap(&profile_ns_.bus_ns);
  if (!failures_.empty()) return false;
  // 2. the controller's answer; its compute time after the last measurement is modelled
  const uint64_t command_ready_ns = measurements_done_ns + opt_.compute_latency_us * 1000U;
  const bool answered = WaitForCommands(k, command_ready_ns);
  clock.Lap(&profile_ns_.answer_ns);
  if (!answered) return false;
  NoteCommandArrival(sync_ns, period_ns);
  clock.Lap(&profile_ns_.bus_ns);
  // 3. physics: one period with the commands in force
  AdvancePlant();
  clock.Lap(&profile_ns_.physics_ns);
  ++periods_;
  // 4. what the controller sent after its commands (telemetry) belongs to this period
  Drain(command_ready_ns);
  EndPeriod(sync_ns, period_ns, &clock);
  profile_ns_.period_max_ns = std::max(profile_ns_.period_max_ns, clock.Elapsed());
  return true;
}

// The period at t_us starts: the hub's clock, nothing heard yet, the faults' schedule.
void Runner::BeginPeriod(uint64_t t_us) {
  sim_now_us_.store(t_us);
  got_command_ = {false, false};
  command_seq_.clear();
  const TelemetryView& view = monitor_.View();
  faults_.Update(t_us, view.has_state ? view.phase : -1, plant_.get(), model_.get(), &commands_);
}

// The commands' modelled arrival on the bus: late after the period's end is a deadline miss.
void Runner::NoteCommandArrival(uint64_t sync_ns, uint64_t period_ns) {
  RunModel();
  uint64_t arrival_ns = 0;
  for (const auto& tx : period_tx_) {
    if (std::find(command_seq_.begin(), command_seq_.end(), tx.sequence) != command_seq_.end()) {
      arrival_ns = std::max(arrival_ns, tx.delivered_ns);
    }
  }
  const double arrival_us = static_cast<double>(arrival_ns - sync_ns) * 1e-3;
  arrival_max_us_ = std::max(arrival_max_us_, arrival_us);
  arrival_sum_us_ += arrival_us;
  ++arrival_count_;
  if (arrival_ns > sync_ns + period_ns) {
    ++late_commands_;
    ++deadline_misses_;
  }
}

// Plant::Advance (the caller times it), its thread CPU time sampled.
void Runner::AdvancePlant() {
  // the thread's CPU clock is a system call (~4-5 us on this guest, and the code after it
  // runs cold): read around every kCpuSampleEvery-th call only (an estimate)
  const bool sample_cpu = (physics_calls_++ % kCpuSampleEvery) == 0;
  const uint64_t cpu0 = sample_cpu ? ThreadCpuNs() : 0;
  plant_->Advance();
  if (sample_cpu) {
    profile_ns_.physics_cpu_sampled_ns += ThreadCpuNs() - cpu0;
    ++profile_ns_.physics_cpu_samples;
  }
}

// The period's end: its bus load, can.log, the monitor's display, the trace row and oracle.
void Runner::EndPeriod(uint64_t sync_ns, uint64_t period_ns, LapClock* clock) {
  RunModel();
  clock->Lap(&profile_ns_.bus_ns);  // (with the Drain before)
  const double load = model_->LoadInWindow(sync_ns, sync_ns + period_ns);
  load_max_ = std::max(load_max_, load);
  load_sum_ += load;
  FinishPeriod(sync_ns);
  // the monitor shows the telemetry from the next period on
  plant_->SetMonitor(monitor_.Display());
  RecordPeriod(load);
  clock->Lap(&profile_ns_.record_ns);
}

void Runner::SendPeriodFrames(uint64_t sync_ns, uint8_t counter, uint64_t* measurements_done_ns) {
  const uint64_t t_us = sync_ns / 1000U;
  auto submit = [&](const br::Payload& p, uint64_t ready_ns, br::Node node) {
    return faults_.SubmitDeviceFrame(br::ToFrame(p, profile_), ready_ns, node, plant_->TimeUs(),
                                     model_.get());
  };
  // SYNC (the controller's timer: never faulted) and the timer frames due now
  br::Payload p;
  br::Sync sync;
  sync.counter = counter;
  if (br::PackSync(sync, &p) != br::PackStatus::kOk) return;
  const uint64_t sync_seq = model_->Submit(br::ToFrame(p, profile_),
                                           std::max(sync_ns, model_->now_ns()),
                                           static_cast<int>(br::Node::kController));
  if (estop_.Poll(t_us, &p)) submit(p, sync_ns, br::Node::kEstop);
  for (auto& hb : heartbeats_) {
    if (hb.Poll(t_us, &p)) submit(p, sync_ns, hb.node());
  }
  // the devices answer once the SYNC is delivered
  const size_t first = period_tx_.size();
  uint64_t sync_delivered_ns = sync_ns;
  bool sync_seen = false;
  while (!sync_seen && model_->PendingCount() > 0) {
    const size_t from = period_tx_.size();
    model_->AdvanceTo(model_->NextDeliveryNs(), &period_tx_);
    for (size_t i = from; i < period_tx_.size(); ++i) {
      if (period_tx_[i].sequence == sync_seq) {
        sync_seen = true;
        sync_delivered_ns = period_tx_[i].delivered_ns;
      }
    }
  }
  constexpr uint64_t kDeviceResponseNs = 10000;  // SYNC received to frame queued, 10 us
  const uint64_t answer_ns = sync_delivered_ns + kDeviceResponseNs;
  const PlantMeasurements& m = plant_->Measurements();
  std::vector<uint64_t>& measurement_seqs = measurement_seq_;  // (kept: no allocation)
  measurement_seqs.clear();
  for (int i = 0; i < 6; ++i) {
    if (pu_nodes_[i].OnSync(m.power_units[i], &p)) {
      measurement_seqs.push_back(submit(p, answer_ns, br::PowerUnitNode(i)));
    }
  }
  for (int side = 0; side < 2; ++side) {
    if (shoe_nodes_[side].OnSync(counter, m.shoes[side], &p)) {
      measurement_seqs.push_back(submit(p, answer_ns, br::ShoeNode(side)));
    }
  }
  if (accel_node_.OnSync(counter, m.accel, &p)) {
    measurement_seqs.push_back(submit(p, answer_ns, br::Node::kAccel));
  }
  RunModel();
  // the last measurement frame the controller waits for
  *measurements_done_ns = sync_delivered_ns;
  for (size_t i = first; i < period_tx_.size(); ++i) {
    const auto& tx = period_tx_[i];
    if (std::find(measurement_seqs.begin(), measurement_seqs.end(), tx.sequence) !=
        measurement_seqs.end()) {
      *measurements_done_ns = std::max(*measurements_done_ns, tx.delivered_ns);
    }
  }
  // on the real transport, in the modelled bus order
  period_out_.clear();
  for (size_t i = first; i < period_tx_.size(); ++i) period_out_.push_back(period_tx_[i].frame);
  size_t sent = 0;
  BusSendResult(link_->Port().SendBatch(period_out_.data(), period_out_.size(), &sent));
}

bool Runner::WaitForCommands(uint64_t k, uint64_t ready_ns) {
  uint64_t now = MonotonicNs();
  const uint64_t deadline = now + static_cast<uint64_t>(opt_.answer_timeout_ms) * 1000000ULL;
  std::array<br::Frame, 32>& frames = heard_frames_;  // (kept: not zeroed every period)
  for (bool first = true; !(got_command_[0] && got_command_[1]); first = false) {
    if (SignalCaught() != 0 || !failures_.empty()) return false;
    if (!first) now = MonotonicNs();
    if (now >= deadline) {
      ++deadline_misses_;
      ++unanswered_periods_;
      firmware_hung_ = true;
      Fail("the firmware did not answer SYNC " + std::to_string(k & 0xFF) + " (period " +
           std::to_string(k) + ", t = " + json::Num(plant_->TimeS()) + " s) within " +
           std::to_string(opt_.answer_timeout_ms) + " ms: got TORQUE_CMD_L " +
           (got_command_[0] ? "yes" : "no") + ", TORQUE_CMD_R " + (got_command_[1] ? "yes" : "no"));
      return false;
    }
    const int64_t slice_us =
        std::min<int64_t>(50000, static_cast<int64_t>((deadline - now) / 1000U) + 1);
    size_t n = 0;
    const br::PortStatus st =
        link_->Port().ReceiveBatch(frames.data(), frames.size(), &n, slice_us);
    if (st == br::PortStatus::kOk) {
      for (size_t i = 0; i < n; ++i) HandleHeard(frames[i], ready_ns);
    } else if (st == br::PortStatus::kClosed || st == br::PortStatus::kIoError) {
      BusLost("the bus " + link_->Interface() + " failed: " + br::ToString(st) + " " +
              link_->Port().LastError());
      return false;
    }
    // (a syscall: only while the answer is still incomplete)
    if (!(got_command_[0] && got_command_[1]) && !CheckChild()) {
      // it died without answering this period
      ++deadline_misses_;
      ++unanswered_periods_;
      return false;
    }
  }
  return true;
}

// The firmware died or hung, or the bus went away, during period k (its frames are out, its
// physics not): the world goes on without them, as the suit would. After a firmware death or
// hang: for --after-loss-s of simulated time, SYNC keeps coming (the emulator produces it), the devices
// answer, nobody commands, each power unit drops its torque after its own command timeout, and
// the oracle records what happens to the patient (a fall, the hoist taking his weight). After
// a bus loss the same, with the frames sent as long as the bus takes them: while it is down
// for at most kBusDownMaxS, then for --after-loss-s from when it is back, paced no faster than
// the wall clock (the outage is wall-clock time), watching that no command enables torque
// again (CommandAfterBusLoss) and that the firmware ends (CheckChild). Stops at the
// scenario's end or a signal. The run has already failed; this makes its record complete.
void Runner::ObserveAfterLoss(uint64_t k) {
  const auto after_loss_us = static_cast<uint64_t>(std::llround(opt_.after_loss_s * 1e6));
  constexpr uint64_t kBusDownMaxUs = 10000000;
  const uint64_t period_us = scenario_.control_period_us;
  const uint64_t period_ns = period_us * 1000U;
  const uint64_t start_us = plant_->TimeUs();
  const uint64_t start_wall_ns = MonotonicNs();
  bool controller_noted = false;
  // a controller_lost event when the firmware's end is first seen
  auto note_controller = [&] {
    if (!(child_died_ || firmware_hung_) || controller_noted) return;
    controller_noted = true;
    run_events_.push_back(OracleEvent{
        plant_->TimeS(), "controller_lost",
        child_died_ ? link_->Child().Describe()
                    : "no answer within --answer-timeout-ms " +
                          std::to_string(opt_.answer_timeout_ms) + " (running: hung)"});
  };
  note_controller();
  // how long to go on: after a bus loss, while it is down, then from its return
  auto end_us = [&] {
    uint64_t end = start_us + after_loss_us;
    if (bus_lost_) {
      end = std::max(end, bus_down_ ? bus_lost_us_ + kBusDownMaxUs : bus_back_us_ + after_loss_us);
    }
    return end;
  };
  bool period_open = true;  // period k was cut short: its frames are out, its physics not
  while (!plant_->Finished() && plant_->TimeUs() < end_us() && SignalCaught() == 0) {
    const uint64_t sync_ns = plant_->TimeUs() * 1000U;
    if (!period_open) {
      // after a bus loss, no faster than the wall clock
      if (bus_lost_) SleepUntilNs(start_wall_ns + (plant_->TimeUs() - start_us) * 1000U);
      sim_now_us_.store(plant_->TimeUs());
      got_command_ = {false, false};
      command_seq_.clear();
      uint64_t measurements_done_ns = sync_ns;
      PressButtons();
      // (a send failure loses the bus, or counts while it is lost: BusSendResult)
      SendPeriodFrames(sync_ns, static_cast<uint8_t>(k & 0xFFU), &measurements_done_ns);
    }
    period_open = false;
    // anything still heard (nothing from a dead controller) and the period's physics
    Drain(sync_ns);
    if (!child_died_) (void)CheckChild();
    note_controller();
    RunModel();
    plant_->Advance();
    ++periods_;
    const double load = model_->LoadInWindow(sync_ns, sync_ns + period_ns);
    load_max_ = std::max(load_max_, load);
    load_sum_ += load;
    FinishPeriod(sync_ns);
    plant_->SetMonitor(monitor_.Display());
    RecordPeriod(load);
    ++k;
    Progress(false);
  }
  if (bus_lost_ && bus_down_) {
    log::Line(log::Level::kError) << "halemu: the bus " << link_->Interface()
                                  << " did not come back within "
                                  << static_cast<double>(kBusDownMaxUs) * 1e-6 << " s";
  }
}

void Runner::PressButtons() {
  // W3: the e-stop pressed for the fault's duration
  if (faults_.Active() && faults_.EstopPressed() != fault_estop_) {
    fault_estop_ = faults_.EstopPressed();
    estop_.SetButtons(fault_estop_ || estop_pressed_, false);
  }
  // the therapist presses the e-stop at --estop-at (simulated time) and keeps it pressed
  if (estop_pressed_ || opt_.estop_at_s < 0.0 || plant_->TimeS() < opt_.estop_at_s - 1e-9) return;
  estop_pressed_ = true;
  estop_.SetButtons(true, false);
  run_events_.push_back(OracleEvent{plant_->TimeS(), "estop_pressed", "therapist's e-stop panel"});
}

void Runner::Progress(bool final_line) {
  if (!opt_.progress) return;
  const uint64_t now = MonotonicNs();
  const uint64_t every = progress_tty_ ? 200000000ULL : 5000000000ULL;
  if (!final_line && now - last_progress_ns_ < every) return;
  last_progress_ns_ = now;
  const double wall_s = static_cast<double>(now - wall_start_ns_) * 1e-9;
  const double rtf = wall_s > 0 ? plant_->TimeS() / wall_s : 0.0;
  const int phase = monitor_.View().phase;
  char line[160];
  std::snprintf(line, sizeof line, "halemu: t = %7.3f / %.3f s  phase %s  %.2fx real time",
                plant_->TimeS(), scenario_.duration_s,
                phase < 0 ? "?" : std::to_string(phase).c_str(), rtf);
  if (progress_tty_) {
    std::fprintf(stderr, "\r%s%s", line, final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line);
  }
  std::fflush(stderr);
}

}  // namespace halemu::emu::run
