// SPDX-License-Identifier: MIT
// `halemu run SCENARIO ...`: one scenario against the firmware (docs/running.md).
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "halemu/emu/app/run.hpp"
#include "mcap_export.hpp"
#include "output_mode.hpp"
#include "trace_units_file.hpp"
#include "halemu/emu/log.hpp"

namespace halemu::emu::cli {

namespace {

// --json: the run's folder, result and verdicts, as summary.json has them
void PrintRunJson(const std::string& dir, int exit_code) {
  json::Json m = {{"command", "run"}, {"exit_code", exit_code}, {"out_dir", PathOrNull(dir)}};
  const std::string summary = dir + "/summary.json";
  std::string error;
  json::Json from = json::Json::object();
  if (!dir.empty() && access(summary.c_str(), R_OK) == 0) {
    from = JsonMembersOf(summary,
                         {"scenario", "backend", "mode", "seed", "sim_time_s", "real_time_factor",
                          "pass", "verdicts", "failures", "deadline_misses", "interrupted",
                          "command_line"},
                         false, &error);
  }
  m["summary"] = from.empty() ? json::Json(nullptr) : json::Json(summary);
  const std::string report = dir + "/report.html";
  m["report"] = PathOrNull(!dir.empty() && access(report.c_str(), R_OK) == 0 ? report : "");
  if (from.empty()) m["pass"] = false;
  m.update(from);
  if (!error.empty()) m["error"] = error;
  PrintJsonObject(m);
}

}  // namespace

void AddRunCommand(CLI::App& app, CliContext& ctx) {
  // The options live as long as the app: the callback runs after parsing.
  struct Args {
    RunOptions opt;
    std::string mode = "lockstep";
    uint64_t seed = 0;
    bool no_progress = false;
    std::string monitor_port = "8088";  // text: CLI11 reads a flag's "0" as false
    std::string port;                   // --port, text for the same message as --monitor=
    bool no_recording = false;
    bool mcap = false;
    OutputMode output;
  };
  auto args = std::make_shared<Args>();
  RunOptions& opt = args->opt;

  CLI::App* run = app.add_subcommand("run", "run one scenario against the firmware over CAN");
  run->add_option("scenario", opt.scenario_path, "scenario file (worlds/*.yaml)")->required();
  run->add_option("--backend", opt.backend, "physics engine")
      ->check(CLI::IsMember({"bullet", "ode", "mujoco"}))
      ->capture_default_str();
  run->add_option("--bus", opt.bus,
                  "auto (SocketCAN vcan0 if it exists, else userspace) | socketcan:IFACE | "
                  "userspace[:SOCKET]")
      ->capture_default_str();
  run->add_option("--mode", args->mode, "lockstep (emulator sends SYNC) | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  CLI::Option* seed_opt =
      run->add_option("--seed", args->seed, "noise seed (default: the scenario's)")
          ->check(CLI::Validator(
              [](std::string& text) -> std::string {
                // CLI11 converts "-1" to an unsigned by wrapping it: refuse a sign, and
                // anything but digits, before it does
                errno = 0;
                if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos ||
                    (std::strtoull(text.c_str(), nullptr, 10), errno == ERANGE)) {
                  return "expected a whole number in [0, 18446744073709551615], got '" + text + "'";
                }
                return {};
              },
              "UINT"));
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
  run->add_option("--firmware-sync-timeout-ms", opt.firmware_sync_timeout_ms,
                  "lockstep: the firmware's --sync-timeout-ms (0: 10000 ms in lockstep; realtime "
                  "keeps the firmware's 100 ms)")
      ->check(CLI::Range(0, 60000))
      ->capture_default_str();
  run->add_option("--cpu", opt.cpu,
                  "lockstep: auto | none | same[:CPU] | split[:CPU,CPU]: pin halemu and the firmware "
                  "(auto: split with a short spin where a second core was free during the "
                  "setup, else same)")
      ->capture_default_str();
  run->add_option("--after-loss-s", opt.after_loss_s,
                  "lockstep: simulated s the world goes on after the firmware died or hung")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  run->add_option("--max-deadline-misses", opt.max_deadline_misses,
                  "deadline misses allowed for a pass")
      ->capture_default_str();
  run->add_option("--estop-at", opt.estop_at_s,
                  "the therapist presses the e-stop at this simulated time, s (kept pressed; default: "
                  "never)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--perturb", opt.perturb,
                  "repetition K of the seed's small perturbations of start posture and patient "
                  "timing (0: none)")
      ->capture_default_str();
  run->add_option("--physics-step-us", opt.physics_step_us,
                  "physics step, us, instead of the scenario's (must divide the control period; "
                  "default: the scenario's physics_step_s)")
      ->check(CLI::Range(50, 5000));
  run->add_option("--fault", opt.faults,
                  "inject a fault (repeatable): id=S2,target=knee_l,at_s=2,offset_deg=15 "
                  "(docs/faults.md; default: the scenario's faults only)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run->add_option("--firmware-arg", opt.firmware_args,
                  "an extra argument for hal-firmware (repeatable; write it as "
                  "--firmware-arg=--sync-timeout-ms=2000; default: none)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run->add_flag("--no-progress", args->no_progress, "no progress line on stderr");
  CLI::Option* monitor_opt =
      run->add_flag("--monitor{8088}", args->monitor_port,
                    "serve the live patient monitor on http://127.0.0.1:PORT/ (--monitor: 8088, "
                    "--monitor=PORT; 0: any free port)");
  // the same two flags as `halemu view`'s, for the same page
  CLI::Option* port_opt =
      run->add_option("--port", args->port,
                      "the monitor's TCP port, as on halemu view (implies --monitor; 0: any "
                      "free port; default 8088)");
  run->add_option("--bind,--monitor-bind", opt.monitor_bind,
                  "the monitor's listen address, as on halemu view (default loopback only)")
      ->capture_default_str();
  run->add_flag("--no-recording", args->no_recording,
                "no trace.csv and can.log (long soak runs; summary.json as always)");
  run->add_flag(
      "--mcap", args->mcap,
      "also write DIR/run.mcap (halemu export mcap: Foxglove / PlotJuggler, docs/tools.md)");
  AddOutputFlags(run, &args->output);

  run->callback([args, seed_opt, monitor_opt, port_opt, &ctx] {
    RunOptions o = args->opt;
    o.self_path = ctx.self_path;
    o.mode = args->mode == "realtime" ? RunMode::kRealtime : RunMode::kLockstep;
    o.has_seed = seed_opt->count() > 0;
    o.seed = args->seed;
    o.progress = !args->no_progress && !args->output.Silent();
    o.monitor_port = -1;
    if (monitor_opt->count() > 0 || port_opt->count() > 0) {
      // --port P and --monitor=P are one setting: given both, they must agree
      const bool both = monitor_opt->count() > 0 && port_opt->count() > 0;
      if (both && args->monitor_port != "8088" && args->monitor_port != args->port) {
        log::Line(log::Level::kError) << "halemu run: --monitor=" << args->monitor_port
                                      << " and --port " << args->port
                                      << " name two ports for the one monitor; give one";
        ctx.exit_code = kExitBadInput;
        return;
      }
      const std::string text = port_opt->count() > 0 ? args->port : args->monitor_port;
      const std::string flag = port_opt->count() > 0 ? "--port " : "--monitor=";
      char* end = nullptr;
      const long port = std::strtol(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || port < 0 || port > 65535) {
        log::Line(log::Level::kError) << "halemu run: " << flag << text
                                      << ": PORT must be a TCP port 0..65535 (0: any free port)";
        ctx.exit_code = kExitBadInput;
        return;
      }
      o.monitor_port = static_cast<int>(port);
    }
    o.recording = !args->no_recording;
    if (args->no_progress) o.replay_flags.emplace_back("--no-progress");
    if (args->mcap) o.replay_flags.emplace_back("--mcap");
    if (args->output.quiet) o.replay_flags.emplace_back("--quiet");
    if (args->output.verbose) o.replay_flags.emplace_back("--verbose");
    if (args->output.json) o.replay_flags.emplace_back("--json");
    std::string dir;
    o.out_dir_result = &dir;
    {
      const SilenceStdout silence(args->output.Silent());
      ctx.exit_code = Run(o);
    }
    // trace.csv's sidecar: its columns' units, frames and signs (after the run's own files)
    if (!dir.empty()) {
      std::string error;
      if (!WriteTraceUnitsFile(dir, &error)) log::Line(log::Level::kError) << "halemu run: " << error;
    }
    // --mcap: the run as one MCAP file; if it cannot be made the run's result stays as it is
    if (args->mcap && !dir.empty() && access((dir + "/summary.json").c_str(), R_OK) == 0 &&
        access((dir + "/trace.csv").c_str(), R_OK) == 0) {
      McapExportOptions mcap = DefaultMcapExportOptions();
      mcap.run_dir = dir;
      mcap.out_path = dir + "/run.mcap";
      (void)ExportMcap(mcap, args->output.Silent());
    } else if (!dir.empty()) {
      // an earlier run's MCAP is not this run's
      std::remove((dir + "/run.mcap").c_str());
    }
    if (args->output.json) PrintRunJson(dir, ctx.exit_code);
  });
}

}  // namespace halemu::emu::cli
