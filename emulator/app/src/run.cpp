// SPDX-License-Identifier: MIT
#include "halemu/emu/app/run.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "halemu/bridge/bus_timing.hpp"
#include "halemu/bridge/port.hpp"
#include "halemu/bridge/protocol.hpp"
#include "halemu/bridge/protocol_frame.hpp"
#include "halemu/bridge/userspace_bus.hpp"
#include "halemu/emu/app/child_process.hpp"
#include "halemu/emu/app/firmware_config.hpp"
#include "halemu/emu/app/nodes.hpp"
#include "halemu/emu/fault_injector.hpp"
#include "halemu/emu/json_text.hpp"
#include "halemu/emu/oracle.hpp"
#include "halemu/emu/perturbation.hpp"
#include "halemu/emu/plant.hpp"
#include "halemu/emu/recorder.hpp"
#include "halemu/emu/report/live_monitor.hpp"
#include "halemu/emu/report/report.hpp"
#include "halemu/emu/scenario.hpp"
#include "loop_profile.hpp"

#ifndef HALEMU_VERSION
#define HALEMU_VERSION "0.0.0"
#endif

namespace halemu::emu {

const char* HalemuVersion() { return HALEMU_VERSION; }

namespace {

namespace br = halemu::bridge;

// ---- signals: Ctrl-C / SIGTERM end the run in order ----

std::atomic<int> g_signal{0};

extern "C" void OnSignal(int signo) { g_signal.store(signo); }

void InstallSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

// Test hook: HALEMU_TEST_SIGINT_AT=<moment> sends this process SIGINT at that moment of the
// run's end ("outputs": the firmware stopped, nothing written yet; "report": summary.json
// written, report.html not yet), so that a test can put a Ctrl-C exactly there
// (tests/emulator/run_halemu_test.cpp). Unset: nothing.
void SigintForTest(const char* moment) {
  const char* at = std::getenv("HALEMU_TEST_SIGINT_AT");
  if (at != nullptr && std::strcmp(at, moment) == 0) raise(SIGINT);
}

// ---- small helpers ----

uint64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

void SleepUntilNs(uint64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000ULL);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000ULL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (g_signal.load() != 0) return;
  }
}

bool IsExecutableFile(const std::string& path) {
  struct stat st {};
  return !path.empty() && stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
         access(path.c_str(), X_OK) == 0;
}

bool IsDirectory(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string Dirname(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string Absolute(const std::string& path) {
  if (path.empty() || path[0] == '/') return path;
  char cwd[4096];
  if (getcwd(cwd, sizeof cwd) == nullptr) return path;
  return std::string(cwd) + "/" + path;
}

// mkdir -p; returns false with *error
bool MakeDirs(const std::string& path, std::string* error) {
  std::string partial;
  std::stringstream ss(path);
  std::string part;
  if (!path.empty() && path[0] == '/') partial = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    partial += part + "/";
    if (mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
      *error = "cannot create output folder '" + partial + "': " + std::strerror(errno);
      return false;
    }
  }
  if (!IsDirectory(path)) {
    *error = "output folder '" + path + "' is not a directory";
    return false;
  }
  return true;
}

std::string ShellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_-./:=,+@%") == std::string::npos) {
    return s;
  }
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

// ---- JSON text (json::Str, json::Num: emulator/json) ----

/// Builds one JSON object, key by key, in insertion order.
class JsonObject {
 public:
  JsonObject& Raw(const std::string& key, const std::string& value) {
    text_ += (first_ ? "" : ",") + std::string("\n") + indent_ + json::Str(key) + ": " + value;
    first_ = false;
    return *this;
  }
  JsonObject& Str(const std::string& key, const std::string& v) { return Raw(key, json::Str(v)); }
  JsonObject& Num(const std::string& key, double v) { return Raw(key, json::Num(v)); }
  JsonObject& Int(const std::string& key, long long v) { return Raw(key, std::to_string(v)); }
  JsonObject& Bool(const std::string& key, bool v) { return Raw(key, json::Bool(v)); }
  std::string Text(const std::string& close_indent) const {
    return "{" + text_ + "\n" + close_indent + "}";
  }
  explicit JsonObject(std::string indent = "  ") : indent_(std::move(indent)) {}

 private:
  std::string text_;
  std::string indent_;
  bool first_ = true;
};

std::string JsonArray(const std::vector<std::string>& items, const std::string& indent) {
  if (items.empty()) return "[]";
  std::string s = "[";
  for (size_t i = 0; i < items.size(); ++i) s += (i ? ",\n" : "\n") + indent + items[i];
  return s + "\n" + indent.substr(0, indent.size() >= 2 ? indent.size() - 2 : 0) + "]";
}

// ---- bad input: an exception type carrying the message for exit 2 ----

struct SetupError {
  std::string message;
};

// ---- the run ----

/// Transport kind for the summary: "socketcan", "userspace", "loopback".
std::string TransportOf(const std::string& interface) {
  const size_t colon = interface.find(':');
  return colon == std::string::npos ? "socketcan" : interface.substr(0, colon);
}

/// One phase change shown by the firmware's telemetry.
struct PhaseMark {
  int phase = -1;
  double t_s = 0.0;
};

/// A controller frame (or anything else heard on the bus) in a period.
struct Heard {
  br::Frame frame;
};

class Runner {
 public:
  explicit Runner(const RunOptions& options) : opt_(options) {}
  int Execute();

 private:
  // setup (throws SetupError)
  void Prepare();
  void OpenBus();
  void StartFirmware();
  void WaitForFirmware();
  void OpenRecording();
  // the loop
  void RunLockstep();
  void ObserveAfterLoss(uint64_t k);
  void BusLost(const std::string& what);
  void BusSendResult(br::PortStatus st);
  void CommandAfterBusLoss(const br::Frame& frame);
  void RecordPeriod(double load);
  void PressButtons();
  void RunRealtime();
  void RealtimeSync(const br::Frame& frame, uint64_t now_ns);
  void SendDeviceFrames(uint8_t counter, uint64_t ready_ns, bool timers);
  uint64_t RunNs() const { return MonotonicNs() - wall_start_ns_; }
  const char* SyncArgument() const {
    return opt_.mode == RunMode::kRealtime ? "internal" : "external";
  }
  bool Period(uint64_t k);
  void SendPeriodFrames(uint64_t sync_ns, uint8_t counter, uint64_t* measurements_done_ns);
  bool WaitForCommands(uint64_t k, uint64_t ready_ns);
  void Drain(uint64_t ready_ns);
  void HandleHeard(const br::Frame& frame, uint64_t ready_ns);
  void RunModel();
  /// Plant::Advance, its wall time counted as physics.
  void AdvancePlant() {
    // the thread's CPU clock is a syscall here: read on every 16th period only (an estimate)
    const bool sample_cpu = (physics_calls_++ % kCpuSampleEvery) == 0;
    const uint64_t cpu0 = sample_cpu ? ThreadCpuNs() : 0;
    const ScopedProfile timed(&profile_ns_.physics_ns);
    plant_->Advance();
    if (sample_cpu) profile_ns_.physics_cpu_sampled_ns += ThreadCpuNs() - cpu0;
  }
  static constexpr uint64_t kCpuSampleEvery = 16;
  uint64_t physics_calls_ = 0;
  void FinishPeriod(uint64_t sync_ns);
  void Progress(bool final_line);
  // end
  bool CheckChild();
  void Fail(const std::string& reason);
  void StopFirmware();
  void WriteOutputs();
  std::string PerformanceJson(double wall_s) const;
  void RemovePartial();
  std::string ReplayCommand() const;
  // fault injection (docs/faults.md): separate so the loop above stays as it was
  void PrepareFaults();
  void InstallFaults();
  void UpdateFaults(uint64_t t_us);
  uint64_t SubmitDeviceFrame(const br::Frame& frame, uint64_t ready_ns, br::Node node);
  void DeliverCommand(const br::Frame& frame);
  void ObserveFaults();
  std::string FaultsJson() const;

  const RunOptions& opt_;
  // inputs
  Scenario scenario_;
  br::BusProfile profile_;
  std::string profile_text_;
  std::string firmware_path_;
  std::string firmware_yaml_;
  std::unique_ptr<Plant> plant_;
  // outputs
  std::string dir_;
  bool created_dir_ = false;
  std::string trace_part_, can_part_, summary_part_;
  std::FILE* trace_ = nullptr;
  std::FILE* can_log_ = nullptr;
  std::vector<char> trace_buffer_, can_buffer_;  // stdio buffers of trace_ and can_log_
  // bus
  std::string interface_;  // what the firmware and we open
  std::string bus_description_;
  std::string socket_dir_;  // a short /tmp folder for the socket, if used
  std::unique_ptr<br::UserspaceBusHub> hub_;
  std::unique_ptr<br::Port> port_;
  std::string log_iface_;
  std::atomic<uint64_t> sim_now_us_{0};
  std::unique_ptr<br::BusTimingModel> model_;
  std::vector<br::Transmission> period_tx_;
  // firmware
  ChildProcess child_;
  bool child_started_ = false;
  bool child_died_ = false;
  std::string firmware_stderr_path_;
  std::string firmware_args_;
  // nodes
  std::array<PowerUnitNodeAdapter, 6> pu_nodes_{PowerUnitNodeAdapter(0), PowerUnitNodeAdapter(1),
                                                PowerUnitNodeAdapter(2), PowerUnitNodeAdapter(3),
                                                PowerUnitNodeAdapter(4), PowerUnitNodeAdapter(5)};
  std::array<ShoeNodeAdapter, 2> shoe_nodes_{ShoeNodeAdapter(0), ShoeNodeAdapter(1)};
  AccelNodeAdapter accel_node_;
  EstopPanel estop_;
  std::vector<HeartbeatTimer> heartbeats_;
  TorqueCommandReceiver commands_;
  PatientMonitorNode monitor_;
  std::unique_ptr<Oracle> oracle_;
  std::unique_ptr<FaultInjector> injector_;  // null without faults
  std::unique_ptr<FaultJudge> judge_;
  bool fault_estop_ = false;
  uint32_t telemetry_fault_bits_ = 0;
  // per period
  std::array<bool, 2> got_command_{};
  std::vector<uint64_t> command_seq_;  // model sequence numbers of this period's commands
  // figures
  uint64_t periods_ = 0;
  uint64_t frames_ = 0;
  uint64_t error_frames_ = 0;
  uint64_t foreign_frames_ = 0;
  uint64_t deadline_misses_ = 0;
  uint64_t late_commands_ = 0;       // modelled arrival after the period's end
  uint64_t unanswered_periods_ = 0;  // no commands within the wall timeout
  double load_max_ = 0.0, load_sum_ = 0.0;
  double arrival_max_us_ = 0.0, arrival_sum_us_ = 0.0;
  uint64_t arrival_count_ = 0;
  double frame_latency_max_us_ = 0.0;
  std::vector<PhaseMark> phases_;
  std::vector<OracleEvent> run_events_;  // run-level events (controller emergencies)
  uint32_t last_controller_faults_ = 0;
  uint64_t wall_start_ns_ = 0, wall_end_ns_ = 0;
  uint64_t last_progress_ns_ = 0;
  bool progress_tty_ = false;
  // result
  bool running_ = false;  // the first SYNC is out
  bool estop_pressed_ = false;
  // realtime: the firmware's SYNCs on the wall clock (ns since the run's start)
  bool rt_have_sync_ = false;
  bool rt_answered_ = false;
  uint64_t rt_sync_ns_ = 0;
  uint64_t rt_syncs_ = 0;
  br::CounterTracker rt_sync_tracker_{1, 0, false};
  uint64_t rt_sync_counter_errors_ = 0;
  double rt_jitter_max_us_ = 0.0, rt_jitter_sq_sum_ = 0.0, rt_interval_sum_us_ = 0.0;
  uint64_t rt_intervals_ = 0;
  uint64_t rt_overruns_ = 0;  // physics periods that started late (emulator behind)
  // the bus lost during the run (a send or receive error), and whether it came back
  bool bus_lost_ = false;
  bool bus_down_ = false;  // lost, and sending still fails
  uint64_t bus_lost_us_ = 0, bus_back_us_ = 0;
  uint64_t bus_down_periods_ = 0;  // periods whose frames could not be sent
  uint64_t commands_after_bus_loss_ = 0;
  bool motion_resumed_ = false;
  bool interrupted_ = false;
  int interrupt_signal_ = 0;
  std::vector<std::string> failures_;
  uint64_t trace_rows_ = 0;
  // the live patient monitor (--monitor), fed the newest trace row
  std::unique_ptr<report::LiveMonitor> live_;
  TraceRow last_row_;
  // performance (summary.json "performance")
  LoopProfile profile_ns_;
  ProcessResources firmware_resources_;
  double setup_cpu_s_ = 0.0;  // the emulator's CPU time before the first period
};

// ---- setup ----

// the run's outputs; an earlier run's must not pass for this one's
const char* const kOutputNames[] = {"summary.json",   "trace.csv",       "can.log",
                                    "firmware.yaml",  "firmware.stderr", "summary.json.part",
                                    "trace.csv.part", "can.log.part",    "firmware.yaml.part",
                                    "report.html",    "report.html.part"};

void RemoveOutputs(const std::string& dir) {
  for (const char* name : kOutputNames) std::remove((dir + "/" + name).c_str());
}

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

void Runner::OpenRecording() {
  // --no-recording (a long soak): the rows and frames go nowhere, the summary says so
  trace_ = std::fopen(opt_.recording ? trace_part_.c_str() : "/dev/null", "w");
  can_log_ = std::fopen(opt_.recording ? can_part_.c_str() : "/dev/null", "w");
}

void Runner::Prepare() {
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
  PrepareFaults();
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
  InstallFaults();

  // the output folder: stale results of an earlier run go first
  dir_ = Absolute(opt_.out_dir.empty() ? "runs/" + scenario_.name : opt_.out_dir);
  if (opt_.out_dir_result != nullptr) *opt_.out_dir_result = dir_;
  created_dir_ = !IsDirectory(dir_);
  if (!MakeDirs(dir_, &error)) throw SetupError{error};
  RemoveOutputs(dir_);
  trace_part_ = dir_ + "/trace.csv.part";
  can_part_ = dir_ + "/can.log.part";
  summary_part_ = dir_ + "/summary.json.part";
  firmware_stderr_path_ = dir_ + "/firmware.stderr";
}

void Runner::OpenBus() {
  // which bus: auto = SocketCAN vcan0 if it exists, else our own userspace hub
  std::string bus = opt_.bus;
  std::string why;
  if (bus == "auto" || bus.rfind("auto:", 0) == 0) {
    const std::string iface = bus == "auto" ? "vcan0" : bus.substr(5);
    if (br::SocketCanInterfaceExists(iface)) {
      bus = "socketcan:" + iface;
      why = "auto: SocketCAN interface " + iface + " exists";
    } else {
      bus = "userspace";
      why = "auto: no SocketCAN interface '" + iface +
            "' on this machine (no kernel CAN support or not created): userspace bus";
    }
  }
  if (bus == "userspace" || bus.rfind("userspace:", 0) == 0) {
    std::string path = bus == "userspace" ? dir_ + "/bus.sock" : bus.substr(10);
    if (path.size() > 100) {
      // sun_path is 108 bytes: a short private folder instead
      char tmpl[] = "/tmp/halemu-bus-XXXXXX";
      if (mkdtemp(tmpl) == nullptr) {
        throw SetupError{std::string("cannot create a folder for the bus socket: ") +
                         std::strerror(errno)};
      }
      socket_dir_ = tmpl;
      path = socket_dir_ + "/bus.sock";
    }
    br::HubOptions hub_options;
    hub_options.log_interface = "userspace";
    hub_options.clock = [this] { return sim_now_us_.load(); };
    hub_ = std::make_unique<br::UserspaceBusHub>(path, hub_options);
    std::string error;
    if (!hub_->Start(&error)) throw SetupError{"cannot start the userspace bus: " + error};
    interface_ = "userspace:" + path;
    log_iface_ = "userspace";
    bus_description_ = (why.empty() ? std::string("userspace bus") : why) +
                       " (hub started by halemu on " + path + ")";
  } else if (bus.rfind("loopback:", 0) == 0) {
    throw SetupError{"--bus " + bus +
                     ": the loopback bus is in-process; the firmware runs as "
                     "a separate process (use userspace or socketcan:IFACE)"};
  } else {
    const std::string iface = bus.rfind("socketcan:", 0) == 0 ? bus.substr(10) : bus;
    if (!br::SocketCanInterfaceExists(iface)) {
      throw SetupError{"--bus " + opt_.bus + ": no SocketCAN interface '" + iface +
                       "' (create it: ip link add dev " + iface + " type vcan; ip link set up " +
                       iface + "; or use --bus userspace)"};
    }
    interface_ = "socketcan:" + iface;
    log_iface_ = iface;
    bus_description_ = why.empty() ? "SocketCAN " + iface : why;
  }
  // FD-capable even for a classic profile, so a firmware sending FD frames is told, not unheard
  br::PortOptions port_options;
  port_options.fd = true;
  port_options.receive_errors = true;
  // on our own hub our port is the hub's local member: no socket, no hub-thread hop
  br::OpenResult r;
  if (hub_) {
    r.port = hub_->OpenLocalPort(port_options, &r.error);
  } else {
    r = br::OpenPort(interface_, port_options);
  }
  if (!r.port) throw SetupError{"cannot open the bus " + interface_ + ": " + r.error};
  if (profile_.fd && !r.port->SupportsFd()) {
    throw SetupError{"the bus " + interface_ +
                     " does not carry CAN FD frames (MTU 16): set "
                     "its MTU to 72 or use --bus-profile classic:1M:250 with a 250 Hz scenario"};
  }
  port_ = std::move(r.port);
  std::cout << "halemu: bus " << interface_ << " (" << bus_description_ << "), "
            << br::Describe(profile_) << std::endl;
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
  std::vector<std::string> args{"--can",  interface_,    "--config", dir_ + "/firmware.yaml",
                                "--sync", SyncArgument()};
  // the wall-clock monitors set for lockstep (a host stall is not a lost link; firmware_config)
  for (std::string& a : FirmwareMonitorArgs(opt_.mode == RunMode::kLockstep,
                                            opt_.firmware_sync_timeout_ms, opt_.firmware_args)) {
    args.push_back(std::move(a));
  }
  // hal-firmware sends FD frames unless told otherwise
  if (!profile_.fd) {
    args.emplace_back("--frame-format");
    args.emplace_back("classic");
  }
  // --firmware-arg: passed through (e.g. --sync-timeout-ms=2000 on a loaded machine)
  args.insert(args.end(), opt_.firmware_args.begin(), opt_.firmware_args.end());
  firmware_args_.clear();
  for (const auto& a : args) firmware_args_ += (firmware_args_.empty() ? "" : " ") + a;
  std::string error;
  if (!child_.Start(firmware_path_, args, firmware_stderr_path_, &error)) {
    throw SetupError{"firmware: " + error};
  }
  child_started_ = true;
  std::cout << "halemu: firmware " << firmware_path_ << " " << firmware_args_ << " (pid "
            << child_.pid() << ")" << std::endl;
}

void Runner::WaitForFirmware() {
  // the firmware is ready when its first frame (a boot-up heartbeat) arrives; on the
  // userspace bus also 500 ms after it connected (its socket queues SYNC 0 from then on); on
  // SocketCAN, where a silent listener cannot be seen, after 1.5 s of it running
  const uint64_t start = MonotonicNs();
  const uint64_t deadline = start + static_cast<uint64_t>(opt_.startup_timeout_ms) * 1000000ULL;
  uint64_t connected_ns = 0;
  while (MonotonicNs() < deadline) {
    if (g_signal.load() != 0) return;
    if (!child_.Running()) {
      const std::string tail = FileTail(firmware_stderr_path_);
      throw SetupError{"the firmware ended before the run started (" + child_.Describe() +
                       "); its output:\n" + tail};
    }
    br::Frame f;
    const br::PortStatus st = port_->Receive(&f, 20000);
    if (st == br::PortStatus::kOk) {
      HandleHeard(f, 0);
      Drain(0);
      return;
    }
    if (st == br::PortStatus::kClosed) throw SetupError{"the bus closed before the run started"};
    if (!hub_ && MonotonicNs() - start > 1500000000ULL) return;
    if (hub_ && hub_->Stats().members >= 2) {
      if (connected_ns == 0) connected_ns = MonotonicNs();
      if (MonotonicNs() - connected_ns > 500000000ULL) {
        std::cerr << "halemu: the firmware connected but sent no frame in 500 ms; starting"
                  << std::endl;
        return;
      }
    }
  }
  if (hub_ && hub_->Stats().members < 2) {
    throw SetupError{"the firmware did not connect to the bus " + interface_ + " within " +
                     std::to_string(opt_.startup_timeout_ms) + " ms; its output:\n" +
                     FileTail(firmware_stderr_path_)};
  }
  std::cerr << "halemu: no frame from the firmware within " << opt_.startup_timeout_ms
            << " ms; starting anyway" << std::endl;
}

// ---- the lockstep loop ----

void Runner::HandleHeard(const br::Frame& frame_in, uint64_t ready_ns) {
  br::Frame frame = frame_in;
  if (frame.IsError()) {
    ++error_frames_;
    frame.t_us = std::max<uint64_t>(ready_ns, model_->now_ns()) / 1000U;
    if (can_log_) {
      std::fprintf(can_log_, "%s\n", br::FormatCandumpLine(frame, log_iface_).c_str());
    }
    ++frames_;
    return;
  }
  // everything heard goes through the timing model (it is on the bus); before the first
  // SYNC straight into the log at t = 0
  uint64_t seq = 0;
  if (running_) {
    const uint64_t ready = std::max(ready_ns, model_->now_ns());
    seq = model_->Submit(frame, ready, static_cast<int>(br::Node::kController));
  } else {
    frame.t_us = 0;
    std::fprintf(can_log_, "%s\n", br::FormatCandumpLine(frame, log_iface_).c_str());
    ++frames_;
  }
  if (!br::IsProtocolCandidate(frame)) {
    ++foreign_frames_;
    return;
  }
  if (frame.IsFd() != profile_.fd) {
    char id[16];
    std::snprintf(id, sizeof id, "0x%03x", frame.id);
    Fail(std::string("frame ") + id + " on the bus is " +
         (frame.IsFd() ? "CAN FD" : "classic CAN") + " but the bus profile is " +
         br::Describe(profile_) + ": the firmware and --bus-profile disagree");
    return;
  }
  if (TorqueCommandReceiver::IsTorqueCommand(frame)) {
    if (bus_lost_ && !bus_down_) CommandAfterBusLoss(frame);
    const int side = static_cast<int>(frame.id - br::kTorqueCommandBaseId);
    got_command_[side] = true;
    command_seq_.push_back(seq);
    if (opt_.mode == RunMode::kRealtime && running_ && rt_have_sync_ && !rt_answered_ &&
        got_command_[0] && got_command_[1]) {
      // the controller's answer to its last SYNC: latency on the wall clock
      rt_answered_ = true;
      const double latency_us = static_cast<double>(ready_ns - rt_sync_ns_) * 1e-3;
      arrival_max_us_ = std::max(arrival_max_us_, latency_us);
      arrival_sum_us_ += latency_us;
      ++arrival_count_;
      if (latency_us > static_cast<double>(scenario_.control_period_us)) ++late_commands_;
    }
    DeliverCommand(frame);
    return;
  }
  if (PatientMonitorNode::IsTelemetry(frame)) {
    (void)monitor_.Receive(frame);
    return;
  }
  if (frame.id == br::kSyncId && opt_.mode == RunMode::kRealtime) {
    if (running_) RealtimeSync(frame, ready_ns);
    return;
  }
  if (frame.id == br::kSyncId) {
    Fail("another node sends SYNC (id 0x040) on " + interface_ +
         ": in lockstep the emulator is the SYNC producer (is the firmware running with "
         "--sync internal, or a second emulator on the bus?)");
    return;
  }
  if (frame.id == br::kControllerEmergencyId) {
    br::ControllerEmergency e;
    if (br::UnpackControllerEmergency(frame.id, frame.data, frame.len, &e) ==
            br::DecodeStatus::kOk &&
        e.fault_bits != last_controller_faults_) {
      char detail[64];
      std::snprintf(detail, sizeof detail, "fault_bits 0x%08x", e.fault_bits);
      run_events_.push_back(OracleEvent{plant_->TimeS(), "controller_emergency", detail});
      last_controller_faults_ = e.fault_bits;
      if (judge_) judge_->ObserveFaultBits(plant_->TimeS(), e.fault_bits);
    }
    return;
  }
  if (frame.id == br::HeartbeatId(br::Node::kController)) return;
  // a frame no controller sends: another node on the bus
  ++foreign_frames_;
}

void Runner::RunModel() {
  while (model_->PendingCount() > 0) {
    auto delivered = model_->AdvanceTo(model_->NextDeliveryNs());
    for (auto& tx : delivered) {
      frame_latency_max_us_ =
          std::max(frame_latency_max_us_, static_cast<double>(tx.LatencyNs()) * 1e-3);
      period_tx_.push_back(tx);
    }
  }
}

void Runner::SendPeriodFrames(uint64_t sync_ns, uint8_t counter, uint64_t* measurements_done_ns) {
  const uint64_t t_us = sync_ns / 1000U;
  auto submit = [&](const br::Payload& p, uint64_t ready_ns, br::Node node) {
    return SubmitDeviceFrame(br::ToFrame(p, profile_), ready_ns, node);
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
    auto delivered = model_->AdvanceTo(model_->NextDeliveryNs());
    for (auto& tx : delivered) {
      if (tx.sequence == sync_seq) {
        sync_seen = true;
        sync_delivered_ns = tx.delivered_ns;
      }
      period_tx_.push_back(tx);
    }
  }
  constexpr uint64_t kDeviceResponseNs = 10000;  // SYNC received to frame queued, 10 us
  const uint64_t answer_ns = sync_delivered_ns + kDeviceResponseNs;
  const PlantMeasurements& m = plant_->Measurements();
  std::vector<uint64_t> measurement_seqs;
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
  std::vector<br::Frame> out;
  for (size_t i = first; i < period_tx_.size(); ++i) out.push_back(period_tx_[i].frame);
  size_t sent = 0;
  BusSendResult(port_->SendBatch(out.data(), out.size(), &sent));
}

// A send's outcome: the first failure loses the bus (the run fails, the world goes on); while
// it is lost, a failure only counts and the first success brings it back.
void Runner::BusSendResult(br::PortStatus st) {
  if (st != br::PortStatus::kOk) {
    if (bus_down_) {
      ++bus_down_periods_;
    } else {
      BusLost(std::string("cannot send on ") + interface_ + ": " + br::ToString(st) + " " +
              port_->LastError());
    }
    return;
  }
  if (!bus_down_) return;
  bus_down_ = false;
  bus_back_us_ = plant_->TimeUs();
  run_events_.push_back(
      OracleEvent{plant_->TimeS(), "bus_back",
                  "frames go out on " + interface_ + " again, after " +
                      std::to_string(bus_down_periods_) + " periods without (" +
                      json::Num(static_cast<double>(bus_back_us_ - bus_lost_us_) * 1e-6) + " s)"});
  std::cerr << "halemu: the bus " << interface_ << " is back at t = " << plant_->TimeS()
            << " s; watching that no motion resumes" << std::endl;
}

// The bus failed (interface down, hub gone): the run fails with the reason, once.
void Runner::BusLost(const std::string& what) {
  if (bus_lost_) return;
  bus_lost_ = true;
  bus_down_ = true;
  bus_lost_us_ = plant_->TimeUs();
  run_events_.push_back(OracleEvent{plant_->TimeS(), "bus_lost", what});
  Fail(what);
}

// A torque command heard once the lost bus is back: enabled torque means the controller
// resumed motion by itself (it must stop, and move again only after a restart). (What is heard
// while the bus is still down was sent before it went down: a down interface carries nothing.)
void Runner::CommandAfterBusLoss(const br::Frame& frame) {
  ++commands_after_bus_loss_;
  br::TorqueCommand c;
  int side = 0;
  if (br::UnpackTorqueCommand(frame.id, frame.data, frame.len, &c, &side) !=
      br::DecodeStatus::kOk) {
    return;
  }
  if (motion_resumed_ || !(c.enable[0] || c.enable[1] || c.enable[2])) return;
  motion_resumed_ = true;
  const std::string what =
      std::string("TORQUE_CMD_") + (side == 0 ? "L" : "R") + " enabled torque at t = " +
      json::Num(plant_->TimeS()) + " s, after the bus loss at t = " +
      json::Num(static_cast<double>(bus_lost_us_) * 1e-6) + " s and its return at t = " +
      json::Num(static_cast<double>(bus_back_us_) * 1e-6) + " s: motion resumed without a restart";
  run_events_.push_back(OracleEvent{plant_->TimeS(), "motion_resumed", what});
  Fail(what);
}

bool Runner::CheckChild() {
  if (child_.Running()) return true;
  if (!child_died_) {
    child_died_ = true;
    Fail("the firmware ended during the run (" + child_.Describe() +
         ") at t = " + json::Num(plant_->TimeS()) + " s; last lines of firmware.stderr:\n" +
         FileTail(firmware_stderr_path_));
  }
  return false;
}

bool Runner::WaitForCommands(uint64_t k, uint64_t ready_ns) {
  const uint64_t deadline =
      MonotonicNs() + static_cast<uint64_t>(opt_.answer_timeout_ms) * 1000000ULL;
  std::array<br::Frame, 32> frames;
  while (!(got_command_[0] && got_command_[1])) {
    if (g_signal.load() != 0 || !failures_.empty()) return false;
    const uint64_t now = MonotonicNs();
    if (now >= deadline) {
      ++deadline_misses_;
      ++unanswered_periods_;
      Fail("the firmware did not answer SYNC " + std::to_string(k & 0xFF) + " (period " +
           std::to_string(k) + ", t = " + json::Num(plant_->TimeS()) + " s) within " +
           std::to_string(opt_.answer_timeout_ms) + " ms: got TORQUE_CMD_L " +
           (got_command_[0] ? "yes" : "no") + ", TORQUE_CMD_R " + (got_command_[1] ? "yes" : "no"));
      return false;
    }
    const int64_t slice_us =
        std::min<int64_t>(50000, static_cast<int64_t>((deadline - now) / 1000U) + 1);
    size_t n = 0;
    const br::PortStatus st = port_->ReceiveBatch(frames.data(), frames.size(), &n, slice_us);
    if (st == br::PortStatus::kOk) {
      for (size_t i = 0; i < n; ++i) HandleHeard(frames[i], ready_ns);
    } else if (st == br::PortStatus::kClosed || st == br::PortStatus::kIoError) {
      BusLost("the bus " + interface_ + " failed: " + br::ToString(st) + " " + port_->LastError());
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

void Runner::Drain(uint64_t ready_ns) {
  std::array<br::Frame, 32> frames;
  for (;;) {
    size_t n = 0;
    if (port_->ReceiveBatch(frames.data(), frames.size(), &n, 0) != br::PortStatus::kOk) return;
    for (size_t i = 0; i < n; ++i) HandleHeard(frames[i], ready_ns);
  }
}

void Runner::FinishPeriod(uint64_t sync_ns) {
  // can.log: this period's frames in bus order, simulated time stamps
  for (auto& tx : period_tx_) {
    br::Frame f = tx.frame;
    f.t_us = tx.delivered_ns / 1000U;
    std::fprintf(can_log_, "%s\n", br::FormatCandumpLine(f, log_iface_).c_str());
    ++frames_;
  }
  period_tx_.clear();
  model_->ForgetBefore(sync_ns);
}

bool Runner::Period(uint64_t k) {
  const uint64_t period_us = scenario_.control_period_us;
  const uint64_t t_us = plant_->TimeUs();
  const uint64_t sync_ns = t_us * 1000U;
  const uint64_t period_ns = period_us * 1000U;
  sim_now_us_.store(t_us);
  got_command_ = {false, false};
  command_seq_.clear();
  UpdateFaults(t_us);

  // SYNC, the devices' measurements and the timers' frames
  uint64_t measurements_done_ns = sync_ns;
  {
    const ScopedProfile timed(&profile_ns_.bus_ns);
    PressButtons();
    SendPeriodFrames(sync_ns, static_cast<uint8_t>(k & 0xFFU), &measurements_done_ns);
  }
  if (!failures_.empty()) return false;

  // the controller's answer; its compute time is modelled
  const uint64_t command_ready_ns = measurements_done_ns + opt_.compute_latency_us * 1000U;
  {
    const ScopedProfile timed(&profile_ns_.answer_ns);
    if (!WaitForCommands(k, command_ready_ns)) return false;
  }
  uint64_t bus_start_ns = ProfileNowNs();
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

  profile_ns_.bus_ns += ProfileNowNs() - bus_start_ns;

  // physics: one period with the commands in force (see docs/running.md, timing)
  AdvancePlant();
  ++periods_;

  // what the controller sent after its commands (telemetry) belongs to this period
  bus_start_ns = ProfileNowNs();
  Drain(command_ready_ns);
  RunModel();
  const double load = model_->LoadInWindow(sync_ns, sync_ns + period_ns);
  load_max_ = std::max(load_max_, load);
  load_sum_ += load;
  profile_ns_.bus_ns += ProfileNowNs() - bus_start_ns;
  {
    const ScopedProfile timed(&profile_ns_.record_ns);
    FinishPeriod(sync_ns);
    // the monitor shows the telemetry from the next period on
    plant_->SetMonitor(monitor_.Display());
    RecordPeriod(load);
  }
  return true;
}

void Runner::RecordPeriod(double load) {
  const TelemetryView& view = monitor_.View();
  if (view.has_state && (phases_.empty() || phases_.back().phase != view.phase)) {
    phases_.push_back(PhaseMark{view.phase, plant_->TimeS()});
  }

  // trace row and oracle
  ExternalSignals ext;
  if (view.has_state) {
    ext.phase = view.phase;
    ext.x_cop_meas_m = view.x_cop_m;
    ext.cop_pct = view.cop_pct;
  }
  ext.theta_meas_rad = view.theta_rad;
  ext.bus_load = load;
  ext.trunk_angle_meas_rad = view.trunk_angle_rad;
  ext.cop_ref_x_meas_m = view.cop_ref_x_m;
  ext.theta_ref_rad = view.theta_ref_rad;
  if (view.has_state) {
    ext.fault_bits = view.fault_bits;
    ext.reaction = view.reaction;
  }
  const TraceRow row = MakeTraceRow(plant_->Truth(), plant_->Measurements(), ext);
  if (live_) {
    live_->Publish(row);
    last_row_ = row;
  }
  const std::string line = TraceCsvLine(row);
  std::fwrite(line.data(), 1, line.size(), trace_);
  std::fputc('\n', trace_);
  ++trace_rows_;
  oracle_->Observe(plant_->Truth(), view.has_state ? view.phase : -1,
                   view.has_state && view.reaction == br::kReactionLower,
                   view.has_state ? static_cast<int>(view.reaction) : -1);
  ObserveFaults();
  if (trace_rows_ % 250 == 0) {
    std::fflush(trace_);
    std::fflush(can_log_);
  }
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

void Runner::RunLockstep() {
  setup_cpu_s_ = SelfResources().cpu_s;
  wall_start_ns_ = MonotonicNs();
  last_progress_ns_ = wall_start_ns_;
  progress_tty_ = isatty(2) != 0;
  running_ = true;
  // power-on period: the devices sample for one period before the controller's first SYNC,
  // so SYNC 1 finds a sample in every node, as on the suit (the plant's first samples become
  // available only after their latency); the bus is quiet, the units get no command
  AdvancePlant();
  ++periods_;
  RecordPeriod(0.0);
  uint64_t k = 1;  // SYNC counter = period index: SYNC k at t = k periods
  while (!plant_->Finished()) {
    if (g_signal.load() != 0) break;
    // --rtf: simulated time t runs at rtf x the wall clock
    if (opt_.rtf > 0.0) {
      SleepUntilNs(wall_start_ns_ + static_cast<uint64_t>(static_cast<double>(plant_->TimeUs()) *
                                                          1000.0 / opt_.rtf));
    }
    const uint64_t period_start_ns = ProfileNowNs();
    if (!Period(k)) break;
    profile_ns_.period_max_ns =
        std::max(profile_ns_.period_max_ns, ProfileNowNs() - period_start_ns);
    ++k;
    Progress(false);
  }
  if ((child_died_ || bus_lost_) && g_signal.load() == 0) ObserveAfterLoss(k);
  Progress(true);
  wall_end_ns_ = MonotonicNs();
}

// The firmware died, or the bus went away, during period k (its frames are out, its physics
// not): the world goes on without them, as the suit would. After a firmware death: for
// kAfterLossS of simulated time, SYNC keeps coming (the emulator produces it), the devices
// answer, nobody commands, each power unit drops its torque after its own command timeout, and
// the oracle records what happens to the patient (a fall, the hoist taking his weight). After
// a bus loss the same, with the frames sent as long as the bus takes them: while it is down
// for at most kBusDownMaxS, then for kAfterLossS from when it is back, paced no faster than
// the wall clock (the outage is wall-clock time), watching that no command enables torque
// again (CommandAfterBusLoss) and that the firmware ends (CheckChild). Stops at the
// scenario's end or a signal. The run has already failed; this makes its record complete.
void Runner::ObserveAfterLoss(uint64_t k) {
  constexpr uint64_t kAfterLossUs = 3000000;
  constexpr uint64_t kBusDownMaxUs = 10000000;
  const uint64_t period_us = scenario_.control_period_us;
  const uint64_t period_ns = period_us * 1000U;
  const uint64_t start_us = plant_->TimeUs();
  const uint64_t start_wall_ns = MonotonicNs();
  bool controller_noted = false;
  // a controller_lost event when the firmware's end is first seen
  auto note_controller = [&] {
    if (!child_died_ || controller_noted) return;
    controller_noted = true;
    run_events_.push_back(OracleEvent{plant_->TimeS(), "controller_lost", child_.Describe()});
  };
  note_controller();
  // how long to go on: after a bus loss, while it is down, then from its return
  auto end_us = [&] {
    uint64_t end = start_us + kAfterLossUs;
    if (bus_lost_) {
      end = std::max(end, bus_down_ ? bus_lost_us_ + kBusDownMaxUs : bus_back_us_ + kAfterLossUs);
    }
    return end;
  };
  bool period_open = true;  // period k was cut short: its frames are out, its physics not
  while (!plant_->Finished() && plant_->TimeUs() < end_us() && g_signal.load() == 0) {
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
    std::cerr << "halemu: the bus " << interface_ << " did not come back within "
              << static_cast<double>(kBusDownMaxUs) * 1e-6 << " s" << std::endl;
  }
}

void Runner::PressButtons() {
  // W3: the e-stop pressed for the fault's duration
  if (injector_ && injector_->EstopPressed() != fault_estop_) {
    fault_estop_ = injector_->EstopPressed();
    estop_.SetButtons(fault_estop_ || estop_pressed_, false);
  }
  // the therapist presses the e-stop at --estop-at (simulated time) and keeps it pressed
  if (estop_pressed_ || opt_.estop_at_s < 0.0 || plant_->TimeS() < opt_.estop_at_s - 1e-9) return;
  estop_pressed_ = true;
  estop_.SetButtons(true, false);
  run_events_.push_back(OracleEvent{plant_->TimeS(), "estop_pressed", "therapist's e-stop panel"});
}

// ---- the realtime loop ----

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
  BusSendResult(port_->SendBatch(out.data(), out.size(), &sent));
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
  while (!plant_->Finished() && failures_.empty() && g_signal.load() == 0) {
    // listen until the period's end
    for (;;) {
      const uint64_t now = RunNs();
      if (now >= boundary_ns) break;
      size_t n = 0;
      const int64_t wait_us = static_cast<int64_t>((boundary_ns - now) / 1000U) + 1;
      const br::PortStatus st = port_->ReceiveBatch(frames.data(), frames.size(), &n, wait_us);
      if (st == br::PortStatus::kOk) {
        const uint64_t at = RunNs();
        for (size_t i = 0; i < n; ++i) HandleHeard(frames[i], at);
      } else if (st == br::PortStatus::kClosed || st == br::PortStatus::kIoError) {
        BusLost("the bus " + interface_ + " failed: " + br::ToString(st) + " " +
                port_->LastError());
      }
      if (g_signal.load() != 0 || !failures_.empty()) break;
    }
    if (g_signal.load() != 0 || !failures_.empty()) break;
    if (!CheckChild()) break;
    // one period of physics with the commands received so far
    const uint64_t start_ns = boundary_ns - period_ns;
    AdvancePlant();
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

// ---- end of the run ----

void Runner::Fail(const std::string& reason) {
  failures_.push_back(reason);
  std::cerr << "halemu: " << reason << std::endl;
}

void Runner::StopFirmware() {
  if (!child_started_) return;
  // its CPU time and peak memory, while /proc still has them
  if (child_.Running()) firmware_resources_ = ChildResources(child_.pid());
  const bool was_running = child_.Running();
  const bool clean = child_.Stop(opt_.stop_grace_ms);
  if (was_running && !clean) {
    Fail("the firmware did not stop within " + std::to_string(opt_.stop_grace_ms) +
         " ms of SIGTERM and was killed");
  } else if (was_running && child_.Signal() == 0 && child_.ExitCode() != 0 && !child_died_) {
    // the firmware's exit code after SIGTERM: 0 = clean stop, 1 = it was in a safe state
    Fail("the firmware stopped with " + child_.Describe() + " after SIGTERM (0 = clean stop)");
  } else if (was_running && child_.Signal() != 0) {
    Fail("the firmware " + child_.Describe() + " after SIGTERM");
  }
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
  c += " --max-deadline-misses " + std::to_string(opt_.max_deadline_misses);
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
  return c;
}

void Runner::WriteOutputs() {
  // trace.csv and can.log: complete, under their final names
  if (trace_) {
    std::fclose(trace_);
    trace_ = nullptr;
    if (opt_.recording) std::rename(trace_part_.c_str(), (dir_ + "/trace.csv").c_str());
  }
  if (can_log_) {
    std::fclose(can_log_);
    can_log_ = nullptr;
    if (opt_.recording) std::rename(can_part_.c_str(), (dir_ + "/can.log").c_str());
  }

  // verdicts and the overall result
  std::vector<Verdict> verdicts = oracle_->Verdicts();
  if (judge_) {
    const auto more = judge_->Verdicts(*injector_, oracle_->Summary(), scenario_.pass);
    verdicts.insert(verdicts.end(), more.begin(), more.end());
  }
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

  JsonObject bus("    ");
  bus.Str("transport", TransportOf(interface_))
      .Str("interface", interface_)
      .Str("description", bus_description_)
      .Str("profile", profile_text_)
      .Str("profile_description", br::Describe(profile_))
      .Bool("fd", profile_.fd)
      .Int("bitrate_bps", profile_.nominal_bitrate_bps)
      .Int("data_bitrate_bps",
           profile_.fd ? profile_.data_bitrate_bps : profile_.nominal_bitrate_bps)
      .Num("load_max", load_max_)
      .Num("load_mean", periods_ ? load_sum_ / static_cast<double>(periods_) : 0.0)
      .Int("frames", static_cast<long long>(frames_))
      .Int("error_frames", static_cast<long long>(error_frames_))
      .Int("foreign_frames", static_cast<long long>(foreign_frames_))
      .Num("frame_latency_max_us", frame_latency_max_us_)
      .Num("command_arrival_max_us", arrival_max_us_)
      .Num("command_arrival_mean_us",
           arrival_count_ ? arrival_sum_us_ / static_cast<double>(arrival_count_) : 0.0)
      .Int("receive_dropped", static_cast<long long>(port_ ? port_->DroppedCount() : 0));

  std::vector<std::string> phase_items;
  for (const auto& p : phases_) {
    phase_items.push_back("{\"phase\": " + std::to_string(p.phase) +
                          ", \"t\": " + json::Num(p.t_s) + "}");
  }
  std::vector<std::string> verdict_items;
  verdict_items.reserve(verdicts.size());
  for (const auto& v : verdicts) {
    verdict_items.push_back(
        "{\"name\": " + json::Str(v.name) + ", \"pass\": " + json::Bool(v.pass) +
        ", \"value\": " + json::Num(v.value) + ", \"limit\": " + json::Num(v.limit) +
        ", \"unit\": " + json::Str(v.unit) + "}");
  }
  std::vector<OracleEvent> events = oracle_->Events();
  events.insert(events.end(), run_events_.begin(), run_events_.end());
  std::stable_sort(events.begin(), events.end(),
                   [](const OracleEvent& a, const OracleEvent& b) { return a.t_s < b.t_s; });
  std::vector<std::string> event_items;
  event_items.reserve(events.size());
  for (const auto& e : events) {
    event_items.push_back("{\"t\": " + json::Num(e.t_s) + ", \"kind\": " + json::Str(e.kind) +
                          ", \"detail\": " + json::Str(e.detail) + "}");
  }
  std::vector<std::string> failure_items;
  for (const auto& f : failures_) failure_items.push_back(json::Str(f));

  JsonObject cmds("    ");
  for (int side = 0; side < 2; ++side) {
    const CommandStats& s = commands_.Stats(side);
    const std::string leg = side == 0 ? "left" : "right";
    cmds.Int(leg + "_accepted", static_cast<long long>(s.accepted))
        .Int(leg + "_dropped", static_cast<long long>(s.Dropped()))
        .Int(leg + "_dropped_e2e", static_cast<long long>(s.dropped_e2e))
        .Int(leg + "_dropped_counter", static_cast<long long>(s.dropped_counter))
        .Int(leg + "_dropped_dlc", static_cast<long long>(s.dropped_dlc))
        .Int(leg + "_dropped_range", static_cast<long long>(s.dropped_range));
  }
  cmds.Int("late", static_cast<long long>(late_commands_))
      .Int("unanswered_periods", static_cast<long long>(unanswered_periods_))
      .Int("telemetry_rejected", static_cast<long long>(monitor_.Rejected()));

  JsonObject rt("    ");
  rt.Int("syncs", static_cast<long long>(rt_syncs_))
      .Num("sync_interval_mean_us",
           rt_intervals_ ? rt_interval_sum_us_ / static_cast<double>(rt_intervals_) : 0.0)
      .Num("sync_jitter_max_us", rt_jitter_max_us_)
      .Num("sync_jitter_rms_us",
           rt_intervals_ ? std::sqrt(rt_jitter_sq_sum_ / static_cast<double>(rt_intervals_)) : 0.0)
      .Int("sync_counter_errors", static_cast<long long>(rt_sync_counter_errors_))
      .Num("command_latency_max_us", arrival_max_us_)
      .Num("command_latency_mean_us",
           arrival_count_ ? arrival_sum_us_ / static_cast<double>(arrival_count_) : 0.0)
      .Int("late_commands", static_cast<long long>(late_commands_))
      .Int("unanswered_syncs", static_cast<long long>(unanswered_periods_))
      .Int("emulator_overruns", static_cast<long long>(rt_overruns_));

  JsonObject fw("    ");
  fw.Str("path", firmware_path_)
      .Str("args", firmware_args_)
      .Str("config", "firmware.yaml")
      .Str("status", child_.Describe())
      .Raw("exit_code",
           child_.Ended() && child_.Signal() == 0 ? std::to_string(child_.ExitCode()) : "null")
      .Raw("signal", child_.Signal() != 0 ? std::to_string(child_.Signal()) : "null")
      .Bool("died_during_run", child_died_)
      .Str("stderr_tail", FileTail(firmware_stderr_path_));

  const OracleSummary& os = oracle_->Summary();
  JsonObject osum("    ");
  osum.Num("first_standing_s", os.first_standing_s)
      .Num("transfer_started_s", os.transfer_started_s)
      .Int("falls", os.falls)
      .Num("max_hoist_N", os.max_hoist_N)
      .Num("max_stop_excursion_rad", os.max_stop_excursion_rad)
      .Num("max_seat_force_N", os.max_seat_force_N)
      .Bool("seated_at_end", os.seated)
      .Bool("standing_at_end", os.standing);

  JsonObject s("  ");
  s.Str("halemu_version", HalemuVersion())
      .Str("scenario", scenario_.name)
      .Str("scenario_file", Absolute(opt_.scenario_path))
      .Str("backend", opt_.backend)
      .Raw("bus", bus.Text("  "))
      .Str("mode", opt_.mode == RunMode::kLockstep ? "lockstep" : "realtime")
      .Int("seed", static_cast<long long>(scenario_.seed))
      .Int("control_period_us", static_cast<long long>(scenario_.control_period_us))
      .Int("compute_latency_us", static_cast<long long>(opt_.compute_latency_us))
      .Num("rtf_target", opt_.rtf)
      .Num("duration_s", scenario_.duration_s)
      .Num("sim_time_s", plant_->TimeS())
      .Num("wall_time_s", wall_s)
      .Num("real_time_factor", wall_s > 0 ? plant_->TimeS() / wall_s : 0.0)
      .Int("periods", static_cast<long long>(periods_))
      .Raw("phases", JsonArray(phase_items, "    "))
      .Raw("verdicts", JsonArray(verdict_items, "    "))
      .Int("deadline_misses", static_cast<long long>(deadline_misses_))
      .Int("max_deadline_misses", static_cast<long long>(opt_.max_deadline_misses))
      .Raw("commands", cmds.Text("  "))
      .Raw("realtime", opt_.mode == RunMode::kRealtime ? rt.Text("  ") : "null")
      .Raw("firmware", fw.Text("  "))
      .Raw("events", JsonArray(event_items, "    "))
      .Raw("oracle", osum.Text("  "))
      .Raw("faults", FaultsJson())
      .Bool("interrupted", interrupted_)
      .Raw("failures", JsonArray(failure_items, "    "))
      .Bool("pass", pass)
      .Str("command_line", ReplayCommand())
      .Raw("outputs", opt_.recording
                          ? "{\"trace\": \"trace.csv\", \"can_log\": \"can.log\", "
                            "\"firmware_config\": \"firmware.yaml\", \"firmware_stderr\": "
                            "\"firmware.stderr\"}"
                          : "{\"trace\": null, \"can_log\": null, \"firmware_config\": "
                            "\"firmware.yaml\", \"firmware_stderr\": \"firmware.stderr\"}")
      .Raw("performance", PerformanceJson(wall_s));
  {
    std::ofstream out(summary_part_);
    out << s.Text("") << "\n";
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

std::string Runner::PerformanceJson(double wall_s) const {
  // docs/outputs.md "performance": the run's own cost split, for docs/performance.md
  const ProcessResources self = SelfResources();
  const double physics_s = static_cast<double>(profile_ns_.physics_ns) * 1e-9;
  auto or_null = [](bool known, double v) { return known ? json::Num(v) : std::string("null"); };
  JsonObject p("    ");
  const double physics_cpu_s =
      static_cast<double>(profile_ns_.physics_cpu_sampled_ns) * 1e-9 * kCpuSampleEvery;
  const double all_cpu_s = self.cpu_s - setup_cpu_s_ + firmware_resources_.cpu_s;
  p.Num("physics_s", physics_s)
      .Num("physics_cpu_s", physics_cpu_s)
      .Num("answer_wait_s", static_cast<double>(profile_ns_.answer_ns) * 1e-9)
      .Num("bus_s", static_cast<double>(profile_ns_.bus_ns) * 1e-9)
      .Num("record_s", static_cast<double>(profile_ns_.record_ns) * 1e-9)
      .Num("period_wall_max_ms", static_cast<double>(profile_ns_.period_max_ns) * 1e-6)
      .Num("loop_over_physics", physics_s > 0.0 ? wall_s / physics_s : 0.0)
      .Num("physics_us_per_period",
           periods_ ? physics_s * 1e6 / static_cast<double>(periods_) : 0.0)
      .Num("loop_us_per_period", periods_ ? wall_s * 1e6 / static_cast<double>(periods_) : 0.0)
      .Raw("emulator_cpu_s", or_null(self.known, self.cpu_s))
      .Num("emulator_setup_cpu_s", setup_cpu_s_)
      .Raw("emulator_peak_rss_kB", or_null(self.known, static_cast<double>(self.peak_rss_kB)))
      .Raw("firmware_cpu_s", or_null(firmware_resources_.known, firmware_resources_.cpu_s))
      .Raw("firmware_peak_rss_kB", or_null(firmware_resources_.known,
                                           static_cast<double>(firmware_resources_.peak_rss_kB)))
      .Raw("cpu_over_physics_cpu",
           or_null(self.known && firmware_resources_.known && physics_cpu_s > 0.0,
                   all_cpu_s / physics_cpu_s))
      .Raw("cpu_real_time_factor", or_null(self.known && firmware_resources_.known && all_cpu_s > 0,
                                           plant_->TimeS() / all_cpu_s));
  return p.Text("  ");
}

void Runner::RemovePartial() {
  // bad input: nothing that looks like a result stays behind
  if (trace_) std::fclose(trace_);
  if (can_log_) std::fclose(can_log_);
  trace_ = can_log_ = nullptr;
  if (!dir_.empty()) {
    for (const std::string& p : {trace_part_, can_part_, summary_part_}) {
      if (!p.empty()) std::remove(p.c_str());
    }
    // an empty folder we made goes too; firmware.yaml / firmware.stderr stay for diagnosis
    if (created_dir_) rmdir(dir_.c_str());
  }
}

// ---- fault injection (docs/faults.md) ----

void Runner::PrepareFaults() {
  // --fault arguments join the scenario's list; every one is checked before anything runs
  for (size_t i = 0; i < opt_.faults.size(); ++i) {
    try {
      FaultSpec f = ParseFaultArgument(opt_.faults[i], "--fault " + std::to_string(i + 1));
      CheckFaultApplicable(scenario_, f);
      scenario_.faults.push_back(f);
    } catch (const ScenarioError& e) {
      throw SetupError{std::string("bad fault: ") + e.what()};
    }
  }
  if (scenario_.faults.empty()) return;
  if (opt_.mode == RunMode::kRealtime) {
    throw SetupError{
        "fault injection needs --mode lockstep (faults are applied period by "
        "period on simulated time)"};
  }
  try {
    FaultInjector::ApplyWorldFaults(&scenario_);
  } catch (const ScenarioError& e) {
    throw SetupError{std::string("bad fault: ") + e.what()};
  }
}

void Runner::InstallFaults() {
  if (scenario_.faults.empty()) return;
  try {
    injector_ =
        std::make_unique<FaultInjector>(scenario_, scenario_.seed, profile_.nominal_bitrate_bps);
  } catch (const ScenarioError& e) {
    throw SetupError{std::string("bad fault: ") + e.what()};
  }
  plant_->SetDeviceHooks(injector_.get());
  judge_ = std::make_unique<FaultJudge>(scenario_, plant_->TotalMassKg());
  // faults at t = 0 act from power-on (the samples of the quiet first period)
  injector_->Update(0, plant_->Truth(), -1);
}

void Runner::UpdateFaults(uint64_t t_us) {
  if (!injector_) return;
  const TelemetryView& view = monitor_.View();
  injector_->Update(t_us, plant_->Truth(), view.has_state ? view.phase : -1);
  // delayed device frames go on the bus with this period's SYNC; delayed commands arrive now
  std::vector<br::Frame> held;
  injector_->DeviceBus().Release(t_us, &held);
  for (const br::Frame& f : held) {
    model_->Submit(f, std::max(t_us * 1000U, model_->now_ns()), 0);
  }
  held.clear();
  injector_->CommandBus().Release(t_us, &held);
  for (const br::Frame& f : held) {
    int side = 0;
    std::array<PowerUnitCommand, 3> cmds{};
    if (commands_.Receive(f, &side, &cmds) == br::DecodeStatus::kOk) {
      for (int j = 0; j < 3; ++j) plant_->ApplyCommand(side * 3 + j, cmds[j]);
    }
  }
}

uint64_t Runner::SubmitDeviceFrame(const br::Frame& frame, uint64_t ready_ns, br::Node node) {
  const uint64_t ready = std::max(ready_ns, model_->now_ns());
  if (!injector_) return model_->Submit(frame, ready, static_cast<int>(node));
  // the node's frame through the bus faults: lost, changed, repeated, error frames first
  std::vector<br::Frame> out;
  injector_->DeviceBus().Offer(frame, plant_->TimeUs(), &out);
  uint64_t seq = UINT64_MAX;
  for (const br::Frame& f : out) seq = model_->Submit(f, ready, static_cast<int>(node));
  return seq;
}

void Runner::DeliverCommand(const br::Frame& frame) {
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
  std::vector<br::Frame> frames;
  if (injector_) {
    injector_->CommandBus().Offer(frame, plant_->TimeUs(), &frames);
  } else {
    frames.push_back(frame);
  }
  for (const br::Frame& f : frames) {
    if (f.IsError()) continue;
    int side = 0;
    std::array<PowerUnitCommand, 3> cmds{};
    if (commands_.Receive(f, &side, &cmds) == br::DecodeStatus::kOk) {
      for (int j = 0; j < 3; ++j) plant_->ApplyCommand(side * 3 + j, cmds[j]);
    }
  }
}

void Runner::ObserveFaults() {
  if (!judge_) return;
  const TelemetryView& view = monitor_.View();
  // a telemetry frame's bits when they change (a held, older frame is not news)
  if (view.has_state && view.fault_bits != telemetry_fault_bits_) {
    telemetry_fault_bits_ = view.fault_bits;
    judge_->ObserveFaultBits(plant_->TimeS(), view.fault_bits);
  }
  judge_->Observe(*injector_, plant_->Truth(), view.has_state ? view.phase : -1);
}

std::string Runner::FaultsJson() const {
  if (!injector_) return "[]";
  std::vector<std::string> items;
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
    std::vector<std::string> states;
    for (int rule : injector_->DeviceRules(static_cast<int>(k))) {
      const auto& st = injector_->DeviceBus().Stats(rule);
      matched += static_cast<long long>(st.matched);
      affected += static_cast<long long>(st.affected);
      error_frames += static_cast<long long>(st.error_frames);
      for (const auto& c : injector_->DeviceBus().StateChanges()) {
        if (c.rule != rule) continue;
        states.push_back("{\"t\": " + json::Num(static_cast<double>(c.t_us) * 1e-6) +
                         ", \"state\": " + json::Str(kStates[static_cast<int>(c.state)]) +
                         ", \"tec\": " + std::to_string(c.tec) + "}");
      }
    }
    JsonObject o("      ");
    o.Str("label", r.spec.Label())
        .Str("id", r.spec.id)
        .Str("mode", r.spec.mode)
        .Str("target", r.spec.target)
        .Str("spec", r.spec.text)
        .Str("source", r.spec.source)
        .Int("line", r.spec.line)
        .Bool("applied", r.started)
        .Num("t_applied", applied)
        .Num("t_ended", r.ended ? static_cast<double>(r.ended_us) * 1e-6 : NAN)
        .Raw("phase_at_onset",
             r.started && r.phase_at_onset >= 0 ? std::to_string(r.phase_at_onset) : "null")
        .Num("t_first_seen", seen.first_seen_s)
        .Str("first_seen_bits", hex(seen.first_bits))
        .Num("first_seen_latency_s", seen.first_seen_s - applied)
        .Str("expected_bits", hex(e.bits))
        .Str("expected", e.why)
        .Num("detection_limit_s", e.limit_s)
        .Num("t_detected", seen.detected_s)
        .Num("detection_latency_s", seen.detected_s - applied)
        .Int("bus_frames_matched", matched)
        .Int("bus_frames_affected", affected)
        .Int("bus_error_frames", error_frames)
        .Raw("bus_states", JsonArray(states, "        "));
    items.push_back(o.Text("    "));
  }
  return JsonArray(items, "    ");
}

int Runner::Execute() {
  InstallSignalHandlers();
  try {
    Prepare();
    model_ = std::make_unique<br::BusTimingModel>(profile_);
    OpenBus();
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
    // the outputs, written as the run goes
    OpenRecording();
    if (!trace_ || !can_log_) throw SetupError{"cannot write in " + dir_};
    // buffers that hold the 250 periods between two flushes: a write per flush, not per 4 kB
    // (glibc ignores the size without a buffer of ours)
    trace_buffer_.resize(1 << 18);
    can_buffer_.resize(1 << 18);
    std::setvbuf(trace_, trace_buffer_.data(), _IOFBF, trace_buffer_.size());
    std::setvbuf(can_log_, can_buffer_.data(), _IOFBF, can_buffer_.size());
    std::fprintf(trace_, "%s\n", TraceCsvHeader().c_str());
    if (opt_.monitor_port >= 0) {
      try {
        live_ = report::StartLiveMonitor({opt_.monitor_bind, opt_.monitor_port, 30.0}, scenario_,
                                         firmware_yaml_, std::cout);
      } catch (const report::ReportError& e) {
        throw SetupError{e.what()};
      }
    }
    StartFirmware();
    WaitForFirmware();
  } catch (const SetupError& e) {
    std::cerr << "halemu: " << e.message << std::endl;
    if (child_started_) child_.Stop(opt_.stop_grace_ms);
    RemovePartial();
    port_.reset();
    if (hub_) hub_->Stop();
    if (!socket_dir_.empty()) rmdir(socket_dir_.c_str());
    return kExitBadInput;
  }
  if (g_signal.load() == 0) {
    if (opt_.mode == RunMode::kRealtime) {
      RunRealtime();
    } else {
      RunLockstep();
    }
  }
  if (g_signal.load() != 0) {
    interrupted_ = true;
    interrupt_signal_ = g_signal.load();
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
  port_.reset();
  if (hub_) hub_->Stop();
  if (!socket_dir_.empty()) rmdir(socket_dir_.c_str());
  const bool pass = failures_.empty();
  return pass ? kExitPass : kExitFail;
}

}  // namespace

std::string ResolveFirmwarePath(const RunOptions& options, std::string* tried) {
  std::vector<std::string> candidates;
  if (!options.firmware_path.empty()) {
    candidates.push_back(Absolute(options.firmware_path));
  } else {
    const char* env = std::getenv("HALEMU_FIRMWARE");
    if (env != nullptr && *env != '\0') {
      candidates.push_back(Absolute(env));
    } else if (!options.self_path.empty()) {
      const std::string dir = Dirname(options.self_path);
      candidates.push_back(dir + "/../../firmware/app/hal-firmware");
      candidates.push_back(dir + "/hal-firmware");
    }
  }
  tried->clear();
  for (const auto& c : candidates) {
    if (IsExecutableFile(c)) {
      char resolved[4096];
      return realpath(c.c_str(), resolved) ? std::string(resolved) : c;
    }
    *tried += (tried->empty() ? "" : ", ") + c;
  }
  if (tried->empty()) *tried = "nothing: no --firmware, no $HALEMU_FIRMWARE";
  return "";
}

int Run(const RunOptions& options) {
  Runner runner(options);
  return runner.Execute();
}

}  // namespace halemu::emu
