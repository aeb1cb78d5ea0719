// SPDX-License-Identifier: MIT
// `halemu run SCENARIO ...`: one scenario against the firmware (docs/running.md).
#include <memory>
#include <string>

#include "cli.hpp"
#include "halemu/emu/app/run.hpp"

namespace halemu::emu::cli {

void AddRunCommand(CLI::App& app, CliContext& ctx) {
  // The options live as long as the app: the callback runs after parsing.
  struct Args {
    RunOptions opt;
    std::string mode = "lockstep";
    uint64_t seed = 0;
    bool no_progress = false;
    bool no_recording = false;
  };
  auto args = std::make_shared<Args>();
  RunOptions& opt = args->opt;

  CLI::App* run = app.add_subcommand("run", "run one scenario against the firmware over CAN");
  run->add_option("scenario", opt.scenario_path, "scenario file (worlds/*.yaml)")->required();
  run->add_option("--backend", opt.backend, "physics engine")
      ->check(CLI::IsMember({"bullet", "ode"}))
      ->capture_default_str();
  run->add_option("--bus", opt.bus,
                  "auto (SocketCAN vcan0 if it exists, else userspace) | socketcan:IFACE | "
                  "userspace[:SOCKET]")
      ->capture_default_str();
  run->add_option("--mode", args->mode, "lockstep (emulator sends SYNC) | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  CLI::Option* seed_opt =
      run->add_option("--seed", args->seed, "noise seed (default: the scenario's)");
  run->add_option("--out", opt.out_dir, "output folder (default runs/<scenario name>)");
  run->add_option("--firmware", opt.firmware_path,
                  "hal-firmware executable (default $HALEMU_FIRMWARE, else the build tree's)");
  run->add_option("--bus-profile", opt.bus_profile,
                  "default | fd:NOMINAL:DATA[:HZ] | classic:BITRATE[:HZ]")
      ->capture_default_str();
  run->add_option("--rtf", opt.rtf, "lockstep: pace at X times real time (0: unpaced)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  run->add_option("--latency-us", opt.compute_latency_us,
                  "modelled firmware compute time after its last measurement frame, us")
      ->capture_default_str();
  run->add_option("--answer-timeout-ms", opt.answer_timeout_ms,
                  "lockstep: wall time to wait for a period's commands before failing")
      ->check(CLI::Range(1, 600000))
      ->capture_default_str();
  run->add_option("--startup-timeout-ms", opt.startup_timeout_ms,
                  "wall time to wait for the firmware's first frame")
      ->check(CLI::Range(1, 600000))
      ->capture_default_str();
  run->add_option("--stop-grace-ms", opt.stop_grace_ms, "SIGTERM to SIGKILL, ms")
      ->check(CLI::Range(1, 600000))
      ->capture_default_str();
  run->add_option("--max-deadline-misses", opt.max_deadline_misses,
                  "deadline misses allowed for a pass")
      ->capture_default_str();
  run->add_option("--estop-at", opt.estop_at_s,
                  "the therapist presses the e-stop at this simulated time, s (kept pressed)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--no-progress", args->no_progress, "no progress line on stderr");
  run->add_flag("--no-recording", args->no_recording,
                "no trace.csv and can.log (long soak runs; summary.json as always)");

  run->callback([args, seed_opt, &ctx] {
    RunOptions o = args->opt;
    o.self_path = ctx.self_path;
    o.mode = args->mode == "realtime" ? RunMode::kRealtime : RunMode::kLockstep;
    o.has_seed = seed_opt->count() > 0;
    o.seed = args->seed;
    o.progress = !args->no_progress;
    o.recording = !args->no_recording;
    ctx.exit_code = Run(o);
  });
}

}  // namespace halemu::emu::cli
