// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

/// What `halemu run` takes and the exit codes it gives (docs/running.md lists the options).
namespace halemu::emu {

/// Exit codes of `halemu run`.
inline constexpr int kExitPass = 0;      ///< every pass criterion held
inline constexpr int kExitFail = 1;      ///< a criterion failed, the firmware died, deadline
                                         ///< misses beyond the allowed, or interrupted
inline constexpr int kExitBadInput = 2;  ///< bad input or broken setup; no summary.json

/// How simulated time relates to the wall clock.
enum class RunMode : uint8_t {
  kLockstep,  ///< the emulator sends SYNC and waits for the commands of every period
  kRealtime,  ///< paced by the wall clock; the firmware's own timer sends SYNC
};

/// Everything `halemu run` takes (docs/running.md lists the command-line options).
struct RunOptions {
  std::string scenario_path;       ///< worlds/*.yaml
  std::string backend = "bullet";  ///< physics engine
  /// auto | socketcan:IFACE | IFACE | userspace[:PATH] | shm[:NAME]
  std::string bus = "auto";
  RunMode mode = RunMode::kLockstep;
  bool has_seed = false;  ///< seed given: replaces the scenario's
  uint64_t seed = 0;
  std::string out_dir;                  ///< "" = runs/<scenario name>
  std::string firmware_path;            ///< "" = $HALEMU_FIRMWARE, else next to halemu
  std::string bus_profile = "default";  ///< default | fd:N:D[:HZ] | classic:B[:HZ]
  double rtf = 0.0;                     ///< lockstep pacing: X times real time, 0 = unpaced
  uint64_t compute_latency_us = 200;    ///< modelled firmware compute time after its last
                                        ///< measurement frame, us (0 .. control period)
  int answer_timeout_ms = 2000;         ///< lockstep: wall time to wait for a period's commands
  int startup_timeout_ms = 5000;        ///< wall time to wait for the firmware's first frame
  int stop_grace_ms = 2000;             ///< SIGTERM to SIGKILL
  /// Lockstep: the firmware's --sync-timeout-ms (wall time without a SYNC before it declares
  /// the emulator lost), 0 = the firmware's default (100 ms). A loaded machine that stalls
  /// the emulator longer ends the run; benchmarks on shared machines raise it. (Not passed
  /// by default: another firmware binary need not know the option.)
  int firmware_sync_timeout_ms = 0;
  /// Lockstep: simulated time the world goes on after the firmware died or stopped answering
  /// (killed, crashed, hung past --answer-timeout-ms), s, 0 .. 600: SYNC and the devices go
  /// on, nobody commands, the power units perform their own command-timeout reaction and the
  /// oracle judges what happens to the patient (docs/running.md, deadline).
  double after_loss_s = 3.0;
  /// Lockstep: where halemu's loop and the firmware run (auto | none | same[:CPU] |
  /// split[:CPU,CPU], docs/performance.md); auto: split with a short spin where a second
  /// core was free during the setup, else same.
  std::string cpu = "auto";
  uint64_t max_deadline_misses = 0;     ///< deadline misses allowed for a pass
  /// The therapist presses the e-stop at this simulated time, s, and keeps it pressed
  /// (< 0: never).
  double estop_at_s = -1.0;
  /// Repetition K of the seed's small perturbations of the start posture and the patient's
  /// timing (PerturbScenario, docs/running.md); 0 = the scenario unchanged.
  uint64_t perturb = 0;
  /// Physics step override, us (0 = the scenario's physics_step_s); must divide the control
  /// period, 50 .. 5000 us. `halemu compare` halves it for the convergence floor.
  uint64_t physics_step_us = 0;
  /// Faults to inject besides the scenario's (`--fault`, docs/faults.md: key=value,...).
  std::vector<std::string> faults;
  /// Extra arguments for the firmware's command line (`--firmware-arg`, repeatable).
  std::vector<std::string> firmware_args;
  std::string self_path;  ///< the halemu executable (default firmware path, replay)
  bool progress = true;   ///< progress line on stderr
  /// Live patient monitor (docs/report.md): serve it on this TCP port (0 = any free port),
  /// < 0 = no monitor.
  int monitor_port = -1;
  std::string monitor_bind = "127.0.0.1";  ///< the monitor's listen address (loopback)
  /// Write trace.csv and can.log (false: a long soak, where 1 kHz for hours would be tens of
  /// GB; summary.json is written as always and says so in `outputs`).
  bool recording = true;
  /// The flags `halemu run` handles around Run() itself (--no-progress, --mcap, --quiet,
  /// --verbose, --json), as given: summary.json's command_line repeats them so that it
  /// replays the command exactly.
  std::vector<std::string> replay_flags;
  /// If set: receives the absolute output folder once it is known (`--json`).
  std::string* out_dir_result = nullptr;
};

}  // namespace halemu::emu
