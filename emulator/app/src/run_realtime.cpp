// SPDX-License-Identifier: MIT
// The realtime loop of `halemu run --mode realtime` (docs/running.md): simulated time runs
// with the wall clock and the firmware's own timer sends SYNC.
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "halemu/bridge/protocol_frame.hpp"
#include "run_files.hpp"
#include "runner.hpp"

namespace halemu::emu::run {

namespace br = halemu::bridge;

uint64_t Runner::RunNs() const { return MonotonicNs() - wall_start_ns_; }

void Runner::SendDeviceFrames(uint8_t counter, uint64_t ready_ns, bool timers) {
  std::vector<br::Frame> out;
  br::Payload p;
  auto add = [&](br::Node node) {
    br::Frame f = br::ToFrame(p, profile_);
    model_->Submit(f, std::max(ready_ns, model_->now_ns()), static_cast<int>(node));
    out.push_back(f);
  };
  if (timers) {
    // the timer frames of the period starting now (simulated time)
    const uint64_t t_us = plant_->TimeUs();
    if (estop_.Poll(t_us, &p)) add(br::Node::kEstop);
    for (auto& hb : heartbeats_) {
      if (hb.Poll(t_us, &p)) add(hb.node());
    }
  } else {
    // the devices' answer to a SYNC: their newest samples
    const PlantMeasurements& m = plant_->Measurements();
    for (int i = 0; i < 6; ++i) {
      if (pu_nodes_[i].OnSync(m.power_units[i], &p)) add(br::PowerUnitNode(i));
    }
    for (int side = 0; side < 2; ++side) {
      if (shoe_nodes_[side].OnSync(counter, m.shoes[side], &p)) add(br::ShoeNode(side));
    }
    if (accel_node_.OnSync(counter, m.accel, &p)) add(br::Node::kAccel);
  }
  if (out.empty()) return;
  size_t sent = 0;
  BusSendResult(link_->Port().SendBatch(out.data(), out.size(), &sent));
}

void Runner::RealtimeSync(const br::Frame& frame, uint64_t now_ns) {
  br::Sync sync;
  const br::DecodeStatus st =
      br::UnpackSync(frame.id, frame.data, frame.len, &sync, &rt_sync_tracker_);
  if (st != br::DecodeStatus::kOk && st != br::DecodeStatus::kCounterJump) {
    ++rt_sync_counter_errors_;
    return;  // the devices ignore a SYNC that fails its checks
  }
  if (st == br::DecodeStatus::kCounterJump) ++rt_sync_counter_errors_;
  // the previous SYNC unanswered before this one: a deadline miss
  if (rt_have_sync_ && !rt_answered_) {
    ++deadline_misses_;
    ++unanswered_periods_;
  }
  // jitter: the interval's deviation from the control period
  if (rt_have_sync_) {
    const double interval_us = static_cast<double>(now_ns - rt_sync_ns_) * 1e-3;
    const double dev = interval_us - static_cast<double>(scenario_.control_period_us);
    rt_jitter_max_us_ = std::max(rt_jitter_max_us_, std::fabs(dev));
    rt_jitter_sq_sum_ += dev * dev;
    rt_interval_sum_us_ += interval_us;
    ++rt_intervals_;
  }
  ++rt_syncs_;
  rt_have_sync_ = true;
  rt_answered_ = false;
  rt_sync_ns_ = now_ns;
  got_command_ = {false, false};
  SendDeviceFrames(sync.counter, now_ns + 10000, false);
}

void Runner::RunRealtime() {
  // simulated time runs with the wall clock: the period starting at t is stepped at wall
  // time start + t + period, with the commands received by then; the firmware's own timer
  // sends SYNC and the devices answer each one at once with their newest samples
  progress_tty_ = isatty(2) != 0;
  wall_start_ns_ = MonotonicNs();
  last_progress_ns_ = wall_start_ns_;
  running_ = true;
  model_ = std::make_unique<br::BusTimingModel>(profile_);
  const uint64_t period_ns = scenario_.control_period_us * 1000U;
  std::array<br::Frame, 32> frames;
  PressButtons();
  SendDeviceFrames(0, 0, true);
  uint64_t boundary_ns = period_ns;
  while (!plant_->Finished() && failures_.empty() && SignalCaught() == 0) {
    // listen until the period's end
    for (;;) {
      const uint64_t now = RunNs();
      if (now >= boundary_ns) break;
      size_t n = 0;
      const int64_t wait_us = static_cast<int64_t>((boundary_ns - now) / 1000U) + 1;
      const br::PortStatus st =
          link_->Port().ReceiveBatch(frames.data(), frames.size(), &n, wait_us);
      if (st == br::PortStatus::kOk) {
        const uint64_t at = RunNs();
        for (size_t i = 0; i < n; ++i) HandleHeard(frames[i], at);
      } else if (st == br::PortStatus::kClosed || st == br::PortStatus::kIoError) {
        BusLost("the bus " + link_->Interface() + " failed: " + br::ToString(st) + " " +
                link_->Port().LastError());
      }
      if (SignalCaught() != 0 || !failures_.empty()) break;
    }
    if (SignalCaught() != 0 || !failures_.empty()) break;
    if (!CheckChild()) break;
    // one period of physics with the commands received so far
    const uint64_t start_ns = boundary_ns - period_ns;
    {
      const ScopedProfile timed(&profile_ns_.physics_ns);
      AdvancePlant();
    }
    ++periods_;
    if (RunNs() > boundary_ns + period_ns) ++rt_overruns_;
    for (auto& tx : model_->AdvanceTo(std::max(boundary_ns, model_->now_ns()))) {
      period_tx_.push_back(tx);
    }
    const double load = model_->LoadInWindow(start_ns, boundary_ns);
    load_max_ = std::max(load_max_, load);
    load_sum_ += load;
    FinishPeriod(start_ns);
    plant_->SetMonitor(monitor_.Display());
    RecordPeriod(load);
    boundary_ns += period_ns;
    PressButtons();
    SendDeviceFrames(0, RunNs(), true);
    Progress(false);
  }
  Progress(true);
  wall_end_ns_ = MonotonicNs();
}

}  // namespace halemu::emu::run
