// SPDX-License-Identifier: MIT
// halemu: the HAL hardware-in-the-loop emulator's command line. `halemu run SCENARIO ...`
// runs one scenario against the firmware (docs/running.md).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <climits>
#include <iostream>
#include <string>

#include "halemu/emu/app/run.hpp"

namespace {

std::string SelfPath(const char* argv0) {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) {
    buf[n] = '\0';
    return buf;
  }
  return argv0;
}

}  // namespace

int main(int argc, char** argv) {
  using halemu::emu::RunMode;
  halemu::emu::RunOptions opt;
  opt.self_path = SelfPath(argv[0]);

  CLI::App app{"halemu: hardware-in-the-loop emulator for the HAL suit's firmware"};
  app.set_version_flag("--version", halemu::emu::HalemuVersion());
  app.require_subcommand(1);
  CLI::App* run = app.add_subcommand("run", "run one scenario against the firmware over CAN");
  std::string mode = "lockstep";
  uint64_t seed = 0;
  run->add_option("scenario", opt.scenario_path, "scenario file (worlds/*.yaml)")->required();
  run->add_option("--backend", opt.backend, "physics engine")
      ->check(CLI::IsMember({"bullet"}))
      ->capture_default_str();
  run->add_option("--bus", opt.bus,
                  "auto (SocketCAN vcan0 if it exists, else userspace) | socketcan:IFACE | "
                  "userspace[:SOCKET]")
      ->capture_default_str();
  run->add_option("--mode", mode, "lockstep (emulator sends SYNC) | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  CLI::Option* seed_opt = run->add_option("--seed", seed, "noise seed (default: the scenario's)");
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
  bool no_progress = false;
  run->add_flag("--no-progress", no_progress, "no progress line on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help / --version: 0; bad arguments: 2 (bad input)
    const int code = app.exit(e);
    return code == 0 ? 0 : halemu::emu::kExitBadInput;
  }
  opt.mode = mode == "realtime" ? RunMode::kRealtime : RunMode::kLockstep;
  opt.has_seed = seed_opt->count() > 0;
  opt.seed = seed;
  opt.progress = !no_progress;
  return halemu::emu::Run(opt);
}
