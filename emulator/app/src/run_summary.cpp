// SPDX-License-Identifier: MIT
// The end of `halemu run`: the firmware stopped, trace.csv and can.log under their final
// names, and summary.json (docs/outputs.md) with the verdicts, the bus, the firmware, the
// faults and the run's own cost.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "halemu/emu/json.hpp"
#include "halemu/emu/json_text.hpp"
#include "run_files.hpp"
#include "halemu/emu/schema_versions.hpp"
#include "runner.hpp"

namespace halemu::emu::run {

namespace br = halemu::bridge;

void Runner::StopFirmware() {
  const std::string why = link_->StopFirmware(opt_.stop_grace_ms, child_died_);
  if (!why.empty()) Fail(why);
}

std::string Runner::ReplayCommand() const {
  std::string self = opt_.self_path.empty() ? "halemu" : opt_.self_path;
  std::string c = ShellQuote(self) + " run " + ShellQuote(Absolute(opt_.scenario_path));
  c += " --backend " + ShellQuote(opt_.backend);
  c += " --bus " + ShellQuote(opt_.bus);
  c += std::string(" --mode ") + (opt_.mode == RunMode::kLockstep ? "lockstep" : "realtime");
  c += " --seed " + std::to_string(scenario_.seed);
  c += " --out " + ShellQuote(dir_);
  c += " --firmware " + ShellQuote(firmware_path_);
  c += " --bus-profile " + ShellQuote(profile_text_);
  c += " --latency-us " + std::to_string(opt_.compute_latency_us);
  c += " --answer-timeout-ms " + std::to_string(opt_.answer_timeout_ms);
  c += " --startup-timeout-ms " + std::to_string(opt_.startup_timeout_ms);
  c += " --stop-grace-ms " + std::to_string(opt_.stop_grace_ms);
  c += " --max-deadline-misses " + std::to_string(opt_.max_deadline_misses);
  c += " --after-loss-s " + json::Num(opt_.after_loss_s);
  if (opt_.cpu != RunOptions().cpu) c += " --cpu " + ShellQuote(opt_.cpu);
  if (opt_.firmware_sync_timeout_ms > 0) {
    c += " --firmware-sync-timeout-ms " + std::to_string(opt_.firmware_sync_timeout_ms);
  }
  if (opt_.rtf > 0.0) c += " --rtf " + json::Num(opt_.rtf);
  if (opt_.estop_at_s >= 0.0) c += " --estop-at " + json::Num(opt_.estop_at_s);
  if (opt_.perturb != 0) c += " --perturb " + std::to_string(opt_.perturb);
  if (opt_.physics_step_us != 0) c += " --physics-step-us " + std::to_string(opt_.physics_step_us);
  for (const std::string& a : opt_.firmware_args) c += " " + ShellQuote("--firmware-arg=" + a);
  for (const std::string& f : opt_.faults) c += " --fault " + ShellQuote(f);
  if (!opt_.recording) c += " --no-recording";
  if (opt_.monitor_port >= 0) c += " --monitor --port " + std::to_string(opt_.monitor_port);
  if (opt_.monitor_port >= 0 || opt_.monitor_bind != RunOptions().monitor_bind) {
    c += " --bind " + ShellQuote(opt_.monitor_bind);
  }
  for (const std::string& f : opt_.replay_flags) c += " " + ShellQuote(f);
  return c;
}

void Runner::WriteOutputs() {
  // trace.csv and can.log: complete, under their final names
  recording_.Finish();

  // verdicts and the overall result
  std::vector<Verdict> verdicts = oracle_->Verdicts();
  const auto more = faults_.Verdicts(oracle_->Summary(), scenario_.pass);
  verdicts.insert(verdicts.end(), more.begin(), more.end());
  bool pass = failures_.empty() && !interrupted_;
  for (const auto& v : verdicts) pass = pass && v.pass;
  if (deadline_misses_ > opt_.max_deadline_misses) {
    pass = false;
    failures_.push_back(std::to_string(deadline_misses_) + " deadline misses (allowed " +
                        std::to_string(opt_.max_deadline_misses) + ")");
  }
  for (const auto& v : verdicts) {
    if (!v.pass) failures_.push_back("verdict " + v.name + " failed");
  }
  if (interrupted_) {
    failures_.insert(failures_.begin(), std::string("interrupted by ") +
                                            (interrupt_signal_ == SIGINT ? "SIGINT" : "SIGTERM") +
                                            " at t = " + json::Num(plant_->TimeS()) + " s");
  }
  const double wall_s = static_cast<double>(wall_end_ns_ - wall_start_ns_) * 1e-9;

  // summary.json (docs/outputs.md, docs/schemas/summary.schema.json), key by key in the
  // documented order; numbers at 9 significant digits, NaN as null
  auto num = [](double v) { return json::Number(v, 9); };
  auto count = [](auto v) { return static_cast<long long>(v); };
  json::Json bus = {
      {"transport", link_->Transport()},
      {"interface", link_->Interface()},
      {"description", link_->Description()},
      {"profile", profile_text_},
      {"profile_description", br::Describe(profile_)},
      {"fd", profile_.fd},
      {"bitrate_bps", count(profile_.nominal_bitrate_bps)},
      {"data_bitrate_bps",
       count(profile_.fd ? profile_.data_bitrate_bps : profile_.nominal_bitrate_bps)},
      {"load_max", num(load_max_)},
      {"load_mean", num(periods_ ? load_sum_ / static_cast<double>(periods_) : 0.0)},
      {"frames", count(frames_)},
      {"error_frames", count(error_frames_)},
      {"foreign_frames", count(foreign_frames_)},
      {"frame_latency_max_us", num(frame_latency_max_us_)},
      {"command_arrival_max_us", num(arrival_max_us_)},
      {"command_arrival_mean_us",
       num(arrival_count_ ? arrival_sum_us_ / static_cast<double>(arrival_count_) : 0.0)},
      {"receive_dropped", count(link_->HasPort() ? link_->Port().DroppedCount() : 0)}};

  json::Json phase_items = json::Json::array();
  for (const auto& p : phases_) phase_items.push_back({{"phase", p.phase}, {"t", num(p.t_s)}});
  json::Json verdict_items = json::Json::array();
  for (const auto& v : verdicts) {
    verdict_items.push_back({{"name", v.name},
                             {"pass", v.pass},
                             {"value", num(v.value)},
                             {"limit", num(v.limit)},
                             {"unit", v.unit}});
  }
  std::vector<OracleEvent> events = oracle_->Events();
  events.insert(events.end(), run_events_.begin(), run_events_.end());
  std::stable_sort(events.begin(), events.end(),
                   [](const OracleEvent& a, const OracleEvent& b) { return a.t_s < b.t_s; });
  json::Json event_items = json::Json::array();
  for (const auto& e : events) {
    event_items.push_back({{"t", num(e.t_s)}, {"kind", e.kind}, {"detail", e.detail}});
  }
  json::Json failure_items = json::Json::array();
  for (const auto& f : failures_) failure_items.push_back(f);

  json::Json cmds = json::Json::object();
  for (int side = 0; side < 2; ++side) {
    const CommandStats& st = commands_.Stats(side);
    const std::string leg = side == 0 ? "left" : "right";
    cmds[leg + "_accepted"] = count(st.accepted);
    cmds[leg + "_dropped"] = count(st.Dropped());
    cmds[leg + "_dropped_e2e"] = count(st.dropped_e2e);
    cmds[leg + "_dropped_counter"] = count(st.dropped_counter);
    cmds[leg + "_dropped_dlc"] = count(st.dropped_dlc);
    cmds[leg + "_dropped_range"] = count(st.dropped_range);
  }
  cmds["late"] = count(late_commands_);
  cmds["unanswered_periods"] = count(unanswered_periods_);
  cmds["telemetry_rejected"] = count(monitor_.Rejected());

  json::Json rt = {
      {"syncs", count(rt_syncs_)},
      {"sync_interval_mean_us",
       num(rt_intervals_ ? rt_interval_sum_us_ / static_cast<double>(rt_intervals_) : 0.0)},
      {"sync_jitter_max_us", num(rt_jitter_max_us_)},
      {"sync_jitter_rms_us",
       num(rt_intervals_ ? std::sqrt(rt_jitter_sq_sum_ / static_cast<double>(rt_intervals_))
                         : 0.0)},
      {"sync_counter_errors", count(rt_sync_counter_errors_)},
      {"command_latency_max_us", num(arrival_max_us_)},
      {"command_latency_mean_us",
       num(arrival_count_ ? arrival_sum_us_ / static_cast<double>(arrival_count_) : 0.0)},
      {"late_commands", count(late_commands_)},
      {"unanswered_syncs", count(unanswered_periods_)},
      {"emulator_overruns", count(rt_overruns_)}};

  const auto& child = link_->Child();
  json::Json fw = {
      {"path", firmware_path_},
      {"args", link_->FirmwareArgs()},
      {"config", "firmware.yaml"},
      {"status", child.Describe()},
      {"exit_code", child.Ended() && child.Signal() == 0 ? json::Json(child.ExitCode())
                                                        : json::Json(nullptr)},
      {"signal", child.Signal() != 0 ? json::Json(child.Signal()) : json::Json(nullptr)},
      {"died_during_run", child_died_},
      {"stderr_tail", FileTail(firmware_stderr_path_)}};

  const OracleSummary& os = oracle_->Summary();
  json::Json osum = {{"first_standing_s", num(os.first_standing_s)},
                     {"transfer_started_s", num(os.transfer_started_s)},
                     {"falls", os.falls},
                     {"max_hoist_N", num(os.max_hoist_N)},
                     {"max_stop_excursion_rad", num(os.max_stop_excursion_rad)},
                     {"max_seat_force_N", num(os.max_seat_force_N)},
                     {"seated_at_end", os.seated},
                     {"standing_at_end", os.standing}};

  json::Json outputs = {{"trace", opt_.recording ? json::Json("trace.csv") : json::Json(nullptr)},
                        {"can_log", opt_.recording ? json::Json("can.log") : json::Json(nullptr)},
                        {"firmware_config", "firmware.yaml"},
                        {"firmware_stderr", "firmware.stderr"}};

  json::Json s = json::Json::object();
  s["schema_version"] = kSummarySchemaVersion;
  s["halemu_version"] = HalemuVersion();
  s["scenario"] = scenario_.name;
  s["scenario_file"] = Absolute(opt_.scenario_path);
  s["backend"] = opt_.backend;
  s["body_model"] = BodyModelName(scenario_.wearer.body);
  s["bus"] = std::move(bus);
  s["mode"] = opt_.mode == RunMode::kLockstep ? "lockstep" : "realtime";
  s["seed"] = scenario_.seed;
  s["control_period_us"] = scenario_.control_period_us;
  s["compute_latency_us"] = opt_.compute_latency_us;
  s["rtf_target"] = num(opt_.rtf);
  s["duration_s"] = num(scenario_.duration_s);
  s["sim_time_s"] = num(plant_->TimeS());
  s["wall_time_s"] = num(wall_s);
  s["real_time_factor"] = num(wall_s > 0 ? plant_->TimeS() / wall_s : 0.0);
  s["periods"] = count(periods_);
  s["phases"] = std::move(phase_items);
  s["verdicts"] = std::move(verdict_items);
  s["deadline_misses"] = count(deadline_misses_);
  s["max_deadline_misses"] = opt_.max_deadline_misses;
  s["commands"] = std::move(cmds);
  s["realtime"] = opt_.mode == RunMode::kRealtime ? std::move(rt) : json::Json(nullptr);
  s["firmware"] = std::move(fw);
  s["events"] = std::move(event_items);
  s["oracle"] = std::move(osum);
  s["faults"] = faults_.ToJson();
  s["interrupted"] = interrupted_;
  s["failures"] = std::move(failure_items);
  s["pass"] = pass;
  s["command_line"] = ReplayCommand();
  s["outputs"] = std::move(outputs);
  s["performance"] = Performance(wall_s);
  {
    // containers to depth 1 one member per line, their items (a verdict, an event) on one
    std::ofstream out(summary_part_);
    out << json::Dump(s, 2, 1) << "\n";
  }
  std::rename(summary_part_.c_str(), (dir_ + "/summary.json").c_str());

  std::cout << "halemu: " << (pass ? "PASS" : "FAIL") << " " << scenario_.name << " ("
            << verdicts.size() << " verdicts, " << deadline_misses_
            << " deadline misses, bus load max " << json::Num(load_max_ * 100.0) << " %) -> "
            << dir_ << "/summary.json" << std::endl;
  for (const auto& v : verdicts) {
    std::cout << "  " << (v.pass ? "pass" : "FAIL") << "  " << v.name << ": " << json::Num(v.value)
              << " (limit " << json::Num(v.limit) << (v.unit.empty() ? "" : " " + v.unit) << ")"
              << std::endl;
  }
  for (const auto& f : failures_) std::cout << "  reason: " << f << std::endl;
}

json::Json Runner::Performance(double wall_s) const {
  // docs/outputs.md "performance": the run's own cost split, for docs/performance.md
  const ProcessResources self = SelfResources();
  const ProcessResources& fw = link_->Resources();
  const double physics_s = static_cast<double>(profile_ns_.physics_ns) * 1e-9;
  auto num = [](double v) { return json::Number(v, 9); };
  auto or_null = [&](bool known, double v) { return known ? num(v) : json::Json(nullptr); };
  // the sampled calls' CPU time scaled to every call
  const double physics_cpu_s =
      profile_ns_.physics_cpu_samples == 0
          ? 0.0
          : static_cast<double>(profile_ns_.physics_cpu_sampled_ns) * 1e-9 *
                static_cast<double>(physics_calls_) /
                static_cast<double>(profile_ns_.physics_cpu_samples);
  const double all_cpu_s = self.cpu_s - setup_cpu_s_ + fw.cpu_s;
  return {
      {"cpu_placement", Describe(placement_applied_)},
      {"cpu_placement_requested", opt_.cpu},
      {"cpu_placement_reason", placement_reason_},
      {"shm_spin_us", link_->Interface().rfind("shm:", 0) == 0 ? json::Json(spin_us_)
                                                                : json::Json(nullptr)},
      {"physics_s", num(physics_s)},
      {"physics_cpu_s", num(physics_cpu_s)},
      {"answer_wait_s", num(static_cast<double>(profile_ns_.answer_ns) * 1e-9)},
      {"bus_s", num(static_cast<double>(profile_ns_.bus_ns) * 1e-9)},
      {"record_s", num(static_cast<double>(profile_ns_.record_ns) * 1e-9)},
      {"period_wall_max_ms", num(static_cast<double>(profile_ns_.period_max_ns) * 1e-6)},
      {"loop_over_physics", num(physics_s > 0.0 ? wall_s / physics_s : 0.0)},
      {"physics_us_per_period",
       num(periods_ ? physics_s * 1e6 / static_cast<double>(periods_) : 0.0)},
      {"loop_us_per_period", num(periods_ ? wall_s * 1e6 / static_cast<double>(periods_) : 0.0)},
      {"emulator_cpu_s", or_null(self.known, self.cpu_s)},
      {"emulator_setup_cpu_s", num(setup_cpu_s_)},
      {"emulator_peak_rss_kB", or_null(self.known, static_cast<double>(self.peak_rss_kB))},
      {"firmware_cpu_s", or_null(fw.known, fw.cpu_s)},
      {"firmware_peak_rss_kB", or_null(fw.known, static_cast<double>(fw.peak_rss_kB))},
      {"cpu_over_physics_cpu",
       or_null(self.known && fw.known && physics_cpu_s > 0.0, all_cpu_s / physics_cpu_s)},
      {"cpu_real_time_factor",
       or_null(self.known && fw.known && all_cpu_s > 0, plant_->TimeS() / all_cpu_s)}};
}

void Runner::RemovePartial() {
  // bad input: nothing that looks like a result stays behind
  recording_.RemovePartial();
  if (!dir_.empty()) {
    if (!summary_part_.empty()) std::remove(summary_part_.c_str());
    // an empty folder we made goes too; firmware.yaml / firmware.stderr stay for diagnosis
    if (created_dir_) rmdir(dir_.c_str());
  }
}

}  // namespace halemu::emu::run
