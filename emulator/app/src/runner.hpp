// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fault_schedule.hpp"
#include "firmware_link.hpp"
#include "halemu/bridge/bus_timing.hpp"
#include "halemu/bridge/port.hpp"
#include "halemu/bridge/protocol.hpp"
#include "halemu/emu/app/nodes.hpp"
#include "halemu/emu/app/run.hpp"
#include "halemu/emu/json.hpp"
#include "halemu/emu/oracle.hpp"
#include "halemu/emu/plant.hpp"
#include "halemu/emu/recorder.hpp"
#include "halemu/emu/report/live_monitor.hpp"
#include "halemu/emu/scenario.hpp"
#include "loop_profile.hpp"
#include "placement_choice.hpp"
#include "run_recording.hpp"

/// The runner of one `halemu run` (run.hpp): setup (run.cpp), the lockstep period and the
/// world after a loss (run_lockstep.cpp), the realtime loop (run_realtime.cpp), the frames
/// heard on the bus (run_heard.cpp) and summary.json (run_summary.cpp). The firmware link,
/// the fault schedule and the output writers are units of their own.
namespace halemu::emu::run {

/// One phase change shown by the firmware's telemetry.
struct PhaseMark {
  int phase = -1;
  double t_s = 0.0;
};

/// One run, from the options to its exit code.
class Runner {
 public:
  explicit Runner(const RunOptions& options);
  /// The whole run; the exit code (kExitPass, kExitFail, kExitBadInput).
  int Execute();

 private:
  // ---- setup (run.cpp; throw SetupError) ----
  void Prepare();
  void ChoosePlacementAndSpin();
  void OpenBusAndNodes();
  void StartFirmware();

  // ---- the lockstep loop (run_lockstep.cpp) ----
  void RunLockstep();
  bool Period(uint64_t k);
  void BeginPeriod(uint64_t t_us);
  void SendPeriodFrames(uint64_t sync_ns, uint8_t counter, uint64_t* measurements_done_ns);
  bool WaitForCommands(uint64_t k, uint64_t ready_ns);
  void NoteCommandArrival(uint64_t sync_ns, uint64_t period_ns);
  void AdvancePlant();
  void EndPeriod(uint64_t sync_ns, uint64_t period_ns, LapClock* clock);
  void ObserveAfterLoss(uint64_t k);
  void PressButtons();
  void Progress(bool final_line);

  // ---- the bus (run_heard.cpp) ----
  void HandleHeard(const bridge::Frame& frame, uint64_t ready_ns);
  void Drain(uint64_t ready_ns);
  void RunModel();
  void FinishPeriod(uint64_t sync_ns);
  void BusLost(const std::string& what);
  void BusSendResult(bridge::PortStatus st);
  void CommandAfterBusLoss(const bridge::Frame& frame);
  bool CheckChild();
  void Fail(const std::string& reason);
  void RecordPeriod(double load);

  // ---- the realtime loop (run_realtime.cpp) ----
  void RunRealtime();
  void RealtimeSync(const bridge::Frame& frame, uint64_t now_ns);
  void SendDeviceFrames(uint8_t counter, uint64_t ready_ns, bool timers);
  uint64_t RunNs() const;

  // ---- the end (run_summary.cpp) ----
  void StopFirmware();
  void WriteOutputs();
  json::Json Performance(double wall_s) const;
  std::string ReplayCommand() const;
  void RemovePartial();

  const RunOptions& opt_;
  // inputs
  Scenario scenario_;
  bridge::BusProfile profile_;
  std::string profile_text_;
  std::string firmware_path_;
  std::string firmware_yaml_;
  std::unique_ptr<Plant> plant_;
  // outputs
  std::string dir_;
  bool created_dir_ = false;
  std::string summary_part_;
  std::string firmware_stderr_path_;
  RunRecording recording_;
  // the bus and the firmware
  std::unique_ptr<FirmwareLink> link_;
  std::atomic<uint64_t> sim_now_us_{0};
  std::unique_ptr<bridge::BusTimingModel> model_;
  std::vector<bridge::Transmission> period_tx_;
  bool child_died_ = false;
  bool firmware_hung_ = false;  // alive, but did not answer a period within the wall timeout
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
  FaultSchedule faults_;
  bool fault_estop_ = false;
  // per period
  std::array<bool, 2> got_command_{};
  std::vector<uint64_t> command_seq_;  // model sequence numbers of this period's commands
  std::vector<uint64_t> measurement_seq_;  // ... of this period's measurement frames
  std::vector<bridge::Frame> period_out_;  // this period's frames for the transport
  std::array<bridge::Frame, 32> heard_frames_;  // a receive's frames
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
  bridge::CounterTracker rt_sync_tracker_{1, 0, false};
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
  // the live patient monitor (--monitor), fed the newest trace row
  std::unique_ptr<report::LiveMonitor> live_;
  TraceRow last_row_;
  // where the two processes run (--cpu, summary.json "performance")
  CpuSample placement_before_;
  double placement_cpu_start_s_ = 0.0;
  CpuPlacement placement_;          // as given, or as auto chose it
  CpuPlacement placement_applied_;  // with the CPUs it was pinned to
  std::string placement_reason_;
  int spin_us_ = 0;                 // the shared-memory receivers' spin, us
  // performance (summary.json "performance")
  static constexpr uint64_t kCpuSampleEvery = 256;
  uint64_t physics_calls_ = 0;
  LoopProfile profile_ns_;
  double setup_cpu_s_ = 0.0;  // the emulator's CPU time before the first period
};

}  // namespace halemu::emu::run
