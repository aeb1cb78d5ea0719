// SPDX-License-Identifier: MIT
// `halemu run`: the setup of a run and its order from start to end (Runner::Execute). The
// loop itself is in run_lockstep.cpp and run_realtime.cpp, the bus side in run_heard.cpp,
// the summary in run_summary.cpp.
#include "halemu/emu/app/run.hpp"

#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "halemu/emu/app/firmware_config.hpp"
#include "halemu/emu/perturbation.hpp"
#include "halemu/emu/report/report.hpp"
#include "cpu_placement.hpp"
#include "placement_choice.hpp"
#include "run_files.hpp"
#include "runner.hpp"
#include "halemu/emu/log.hpp"

#ifndef HALEMU_VERSION
#define HALEMU_VERSION "0.0.0"
#endif

namespace halemu::emu {

const char* HalemuVersion() { return HALEMU_VERSION; }

namespace run {

namespace br = halemu::bridge;

namespace {

// --perturb and --physics-step-us: a repetition of the scenario (halemu compare)
void ApplyRepetitionOptions(const RunOptions& opt, Scenario* scenario) {
  if (opt.physics_step_us != 0) {
    if (opt.physics_step_us < 50 || opt.physics_step_us > 5000 ||
        scenario->control_period_us % opt.physics_step_us != 0) {
      throw SetupError{"--physics-step-us " + std::to_string(opt.physics_step_us) +
                       ": must be in [50, 5000] us and divide the control period (" +
                       std::to_string(scenario->control_period_us) + " us of " +
                       scenario->source + ")"};
    }
    scenario->physics_step_us = opt.physics_step_us;
  }
  PerturbScenario(scenario, scenario->seed, opt.perturb);
}

// this process's CPU time, s
double ProcessCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace

Runner::Runner(const RunOptions& options) : opt_(options) {}

void Runner::Prepare() {
  // --cpu auto measures how busy the CPUs are while the run sets itself up
  placement_before_ = ReadCpuSample();
  placement_cpu_start_s_ = ProcessCpuS();
  // stale results go before anything can fail
  if (!opt_.out_dir.empty() && IsDirectory(opt_.out_dir)) RemoveOutputs(opt_.out_dir);
  // the bus profile
  profile_text_ = opt_.bus_profile;
  std::string error;
  if (!br::ParseBusProfile(opt_.bus_profile, &profile_, &error)) {
    throw SetupError{"--bus-profile " + opt_.bus_profile + ": " + error};
  }
  // the scenario (ScenarioError: file, line, key, range)
  try {
    scenario_ = LoadScenario(opt_.scenario_path);
  } catch (const ScenarioError& e) {
    throw SetupError{std::string("bad scenario: ") + e.what()};
  } catch (const std::exception& e) {
    throw SetupError{"cannot load scenario '" + opt_.scenario_path + "': " + e.what()};
  }
  if (opt_.has_seed) scenario_.seed = opt_.seed;
  ApplyRepetitionOptions(opt_, &scenario_);
  FaultSchedule::Prepare(opt_.faults, opt_.mode == RunMode::kLockstep, &scenario_);
  if (profile_.ControlPeriodUs() != scenario_.control_period_us) {
    throw SetupError{"--bus-profile " + opt_.bus_profile + " runs the bus at " +
                     std::to_string(profile_.control_rate_hz) + " Hz (" +
                     std::to_string(profile_.ControlPeriodUs()) + " us) but scenario " +
                     scenario_.source + " has control_period_us " +
                     std::to_string(scenario_.control_period_us) +
                     ": give a profile with the scenario's rate (e.g. fd:1M:5M:" +
                     std::to_string(1000000 / scenario_.control_period_us) + ")"};
  }
  if (opt_.compute_latency_us >= scenario_.control_period_us) {
    throw SetupError{"--latency-us " + std::to_string(opt_.compute_latency_us) +
                     " must be below the control period (" +
                     std::to_string(scenario_.control_period_us) + " us)"};
  }
  if (opt_.mode == RunMode::kRealtime && opt_.rtf != 0.0 && opt_.rtf != 1.0) {
    throw SetupError{"--rtf applies to lockstep; --mode realtime runs at 1x real time"};
  }
  if (!ParseCpuPlacement(opt_.cpu, &placement_, &error)) throw SetupError{error};
  if (opt_.rtf < 0.0 || !std::isfinite(opt_.rtf)) {
    throw SetupError{"--rtf must be >= 0 (0: as fast as possible)"};
  }
  // the firmware
  std::string tried;
  firmware_path_ = ResolveFirmwarePath(opt_, &tried);
  if (firmware_path_.empty()) {
    throw SetupError{"firmware binary not found (tried " + tried +
                     "); build it, or give --firmware PATH or $HALEMU_FIRMWARE"};
  }
  // its configuration
  try {
    // (checked with hal-firmware's own parser when the firmware is hal-firmware)
    firmware_yaml_ = FirmwareConfigYaml(
        scenario_, std::filesystem::path(firmware_path_).filename() == "hal-firmware");
  } catch (const ScenarioError& e) {
    throw SetupError{std::string("bad scenario: ") + e.what()};
  }
  // the world
  try {
    plant_ = std::make_unique<Plant>(scenario_, opt_.backend);
  } catch (const std::exception& e) {
    throw SetupError{"cannot build the world for " + scenario_.source + " with backend '" +
                     opt_.backend + "': " + e.what()};
  }
  oracle_ = std::make_unique<Oracle>(*plant_);
  faults_.Install(scenario_, profile_.nominal_bitrate_bps, plant_.get());

  // the output folder: stale results of an earlier run go first
  dir_ = Absolute(opt_.out_dir.empty() ? "runs/" + scenario_.name : opt_.out_dir);
  if (opt_.out_dir_result != nullptr) *opt_.out_dir_result = dir_;
  created_dir_ = !IsDirectory(dir_);
  if (!MakeDirs(dir_, &error)) throw SetupError{error};
  RemoveOutputs(dir_);
  summary_part_ = dir_ + "/summary.json.part";
  firmware_stderr_path_ = dir_ + "/firmware.stderr";
  ChoosePlacementAndSpin();
}

// --cpu and the shared-memory spin: the user's --cpu and $HALEMU_SHM_SPIN_US win; auto
// chooses by the CPUs' idle share over the setup just done (placement_choice.hpp)
void Runner::ChoosePlacementAndSpin() {
  const char* env = std::getenv("HALEMU_SHM_SPIN_US");
  const bool spin_given = env != nullptr && *env != '\0';
  const bool lockstep = opt_.mode == RunMode::kLockstep;
  auto measured = [&] {
    PlacementInputs in;
    in.allowed = AllowedCpus();
    in.current_cpu = sched_getcpu();
    in.before = placement_before_;
    in.after = ReadCpuSample();
    in.self_cpu_s = ProcessCpuS() - placement_cpu_start_s_;
    in.ticks_per_s = sysconf(_SC_CLK_TCK);
    return ChoosePlacement(in, br::kShmDefaultSpinUs);
  };
  if (placement_.kind == CpuPlacement::Kind::kAuto && !lockstep) {
    placement_ = CpuPlacement{};
    placement_reason_ = "auto: none (realtime mode: the scheduler decides)";
    spin_us_ = br::ResolveShmSpinUs(-1);
  } else if (placement_.kind == CpuPlacement::Kind::kAuto) {
    const PlacementChoice choice = measured();
    placement_ = choice.placement;
    placement_reason_ = choice.reason;
    spin_us_ = choice.spin_us;
  } else if (placement_.kind == CpuPlacement::Kind::kSame) {
    // on one core a spinning receiver only delays its peer; without a CPU named, the one
    // others left most idle during the setup (two runs of a campaign: two cores)
    placement_reason_ = "--cpu " + opt_.cpu + " given";
    if (placement_.emulator_cpu < 0 && lockstep) {
      const PlacementChoice choice = measured();
      placement_.emulator_cpu = choice.placement.emulator_cpu;
      placement_reason_ += "; CPU " + std::to_string(placement_.emulator_cpu) +
                           " the most idle (" + choice.reason + ")";
    }
    spin_us_ = 0;
  } else {
    placement_reason_ = "--cpu " + opt_.cpu + " given";
    spin_us_ = br::ResolveShmSpinUs(-1);
  }
  if (spin_given) {
    spin_us_ = br::ResolveShmSpinUs(-1);
    placement_reason_ += "; spin " + std::to_string(spin_us_) + " us from $HALEMU_SHM_SPIN_US";
  }
  log::Debug("halemu: cpu placement " + Describe(placement_) + ", spin " +
             std::to_string(spin_us_) + " us: " + placement_reason_);
}

void Runner::OpenBusAndNodes() {
  model_ = std::make_unique<br::BusTimingModel>(profile_);
  FirmwareLinkOptions lo;
  lo.bus = opt_.bus;
  lo.dir = dir_;
  lo.firmware_path = firmware_path_;
  lo.firmware_config = dir_ + "/firmware.yaml";
  lo.firmware_stderr = firmware_stderr_path_;
  lo.lockstep = opt_.mode == RunMode::kLockstep;
  lo.classic_frames = !profile_.fd;
  lo.fd = profile_.fd;
  lo.firmware_sync_timeout_ms = opt_.firmware_sync_timeout_ms;
  lo.firmware_args = opt_.firmware_args;
  lo.startup_timeout_ms = opt_.startup_timeout_ms;
  lo.shm_spin_us = spin_us_;
  lo.clock = [this] { return sim_now_us_.load(); };
  link_ = std::make_unique<FirmwareLink>(lo);
  link_->OpenBus();
  // split pays only with the spinning receive of the shared-memory bus: on another bus each
  // hand-over would be a cross-core wake-up, the slowest placement (docs/performance.md)
  if (opt_.cpu == "auto" && placement_.kind == CpuPlacement::Kind::kSplit &&
      link_->Interface().rfind("shm:", 0) != 0) {
    placement_.kind = CpuPlacement::Kind::kSame;
    placement_.firmware_cpu = placement_.emulator_cpu;
    placement_reason_ = "auto: same (a second core was free, but the bus " + link_->Interface() +
                        " has no spinning receive: " + placement_reason_ + ")";
    spin_us_ = 0;
  }
  std::cout << "halemu: bus " << link_->Interface() << " (" << link_->Description() << "), "
            << br::Describe(profile_) << std::endl;
  // the nodes
  for (auto& n : pu_nodes_) n.Reset();
  for (auto& n : shoe_nodes_) n.Reset();
  accel_node_.Reset();
  estop_.Reset();
  heartbeats_.clear();
  for (int node = 1; node <= 10; ++node) {
    // spread over the 100 ms cycle: one control period apart
    heartbeats_.emplace_back(
        static_cast<br::Node>(node),
        (static_cast<uint64_t>(node) * scenario_.control_period_us) % HeartbeatTimer::kCycleUs);
    heartbeats_.back().Reset();
  }
  commands_.Reset();
  monitor_.Reset();
}

void Runner::StartFirmware() {
  // firmware.yaml first (complete before the firmware reads it)
  const std::string yaml_part = dir_ + "/firmware.yaml.part";
  {
    std::ofstream out(yaml_part);
    out << firmware_yaml_;
    if (!out) throw SetupError{"cannot write " + yaml_part};
  }
  if (std::rename(yaml_part.c_str(), (dir_ + "/firmware.yaml").c_str()) != 0) {
    throw SetupError{"cannot rename " + yaml_part + ": " + std::strerror(errno)};
  }
  log::Debug("halemu: firmware.yaml in " + dir_ + " (" + std::to_string(firmware_yaml_.size()) +
             " bytes); starting " + firmware_path_ + " " + link_->FirmwareArgs());
  link_->StartFirmware();
  std::string error;
  cpu_set_t allowed;
  const bool have_allowed = sched_getaffinity(0, sizeof allowed, &allowed) == 0;
  if (!ApplyCpuPlacement(placement_, link_->Child().pid(), &error, &placement_applied_)) {
    // a placement asked for is a must; one auto chose is not worth failing the run for
    if (opt_.cpu != "auto") throw SetupError{error};
    if (have_allowed) sched_setaffinity(0, sizeof allowed, &allowed);
    log::Line(log::Level::kWarn) << "halemu: " << error << "; the scheduler places both";
    placement_applied_ = CpuPlacement{};
    placement_reason_ += "; not applied: " + error;
  }
  std::cout << "halemu: firmware " << firmware_path_ << " " << link_->FirmwareArgs() << " (pid "
            << link_->Child().pid() << ")" << std::endl;
}

int Runner::Execute() {
  InstallSignalHandlers();
  try {
    Prepare();
    log::Debug("halemu: as given: " + ReplayCommand());
    log::Debug("halemu: scenario " + scenario_.name + " (" + Absolute(opt_.scenario_path) +
               "), control period " + std::to_string(scenario_.control_period_us) +
               " us, physics step " + std::to_string(scenario_.physics_step_us) + " us, seed " +
               std::to_string(scenario_.seed) + ", out " + dir_);
    OpenBusAndNodes();
    // the outputs, written as the run goes
    if (!recording_.Open(dir_, opt_.recording, link_->LogInterface())) {
      throw SetupError{"cannot write in " + dir_};
    }
    if (opt_.monitor_port >= 0) {
      try {
        live_ = report::StartLiveMonitor({opt_.monitor_bind, opt_.monitor_port, 30.0}, scenario_,
                                         firmware_yaml_, std::cout);
      } catch (const report::ReportError& e) {
        throw SetupError{e.what()};
      }
    }
    StartFirmware();
    link_->WaitReady([this](const br::Frame& f) {
      HandleHeard(f, 0);
      Drain(0);
    });
  } catch (const SetupError& e) {
    log::Line(log::Level::kError) << "halemu: " << e.message;
    if (link_ && link_->Started()) link_->Child().Stop(opt_.stop_grace_ms);
    RemovePartial();
    if (link_) link_->Close();
    return kExitBadInput;
  }
  if (SignalCaught() == 0) {
    if (opt_.mode == RunMode::kRealtime) {
      RunRealtime();
    } else {
      RunLockstep();
    }
  }
  if (SignalCaught() != 0) {
    interrupted_ = true;
    interrupt_signal_ = SignalCaught();
  }
  if (wall_end_ns_ == 0) wall_end_ns_ = MonotonicNs();
  // a period cut short: what went on the bus is still logged
  if (!period_tx_.empty() || model_->PendingCount() > 0) {
    RunModel();
    FinishPeriod(plant_->TimeUs() * 1000U);
  }
  StopFirmware();
  // (a signal from here on ends nothing: the outputs are written in full)
  SigintForTest("outputs");
  WriteOutputs();
  SigintForTest("report");
  report::WriteRunReport(dir_, std::cout, std::cerr);
  if (live_) live_->Finish(&last_row_);
  link_->Close();
  const bool pass = failures_.empty();
  return pass ? kExitPass : kExitFail;
}

}  // namespace run

std::string ResolveFirmwarePath(const RunOptions& options, std::string* tried) {
  std::vector<std::string> candidates;
  if (!options.firmware_path.empty()) {
    candidates.push_back(run::Absolute(options.firmware_path));
  } else {
    const char* env = std::getenv("HALEMU_FIRMWARE");
    if (env != nullptr && *env != '\0') {
      candidates.push_back(run::Absolute(env));
    } else if (!options.self_path.empty()) {
      const std::string dir = run::Dirname(options.self_path);
      candidates.push_back(dir + "/../../firmware/app/hal-firmware");
      candidates.push_back(dir + "/hal-firmware");
    }
  }
  tried->clear();
  for (const auto& c : candidates) {
    if (run::IsExecutableFile(c)) {
      char resolved[4096];
      return realpath(c.c_str(), resolved) ? std::string(resolved) : c;
    }
    *tried += (tried->empty() ? "" : ", ") + c;
  }
  if (tried->empty()) *tried = "nothing: no --firmware, no $HALEMU_FIRMWARE";
  return "";
}

int Run(const RunOptions& options) {
  run::Runner runner(options);
  return runner.Execute();
}

}  // namespace halemu::emu
