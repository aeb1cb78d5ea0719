// SPDX-License-Identifier: MIT
// hal-firmware: the firmware controller as a host process. The core (halemu_fw_core) behind
// the platform layer (firmware/platform): CAN port, clock, watchdog. Bench and suit differ
// only in the command line and the parameter file. docs/firmware-process.md.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <string>

#include "halemu/bridge/port.hpp"
#include "halemu/fw/app/params_file.hpp"
#include "halemu/fw/params.hpp"
#include "halemu/fw/platform/period_loop.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

const char* SyncText(halemu::fw::SyncMode mode) {
  return mode == halemu::fw::SyncMode::kExternal ? "external" : "internal";
}

}  // namespace

int main(int argc, char** argv) {
  namespace fw = halemu::fw;
  namespace br = halemu::bridge;

  // command line
  CLI::App app{"hal-firmware: the HAL controller firmware (core + host platform layer)",
               "hal-firmware"};
  app.set_version_flag("--version", HALEMU_VERSION);
  std::string iface;
  std::string config_path;
  std::string sync_text = "external";
  uint32_t period_us = 0;
  int64_t collect_us = -1;
  uint32_t sync_timeout_ms = 100;
  uint32_t startup_timeout_ms = 10000;
  uint32_t estop_timeout_ms = 50;
  uint32_t watchdog_ms = 1000;
  std::string frame_format = "fd";
  std::string log_level = "info";
  bool print_config = false;
  app.add_option("--can", iface,
                 "CAN interface: socketcan:IFACE | IFACE (vcan0, can0) | userspace:PATH | "
                 "loopback:NAME | auto[:IFACE]");
  app.add_option("--config", config_path, "parameter file (YAML, fw::Params field names)");
  app.add_option("--sync", sync_text, "SYNC producer: external (lockstep, default) | internal")
      ->check(CLI::IsMember({"external", "internal"}));
  app.add_option("--period-us", period_us,
                 "control period, us (overrides control_period_us of the file) [250, 10000]");
  app.add_option("--collect-us", collect_us,
                 "collection deadline after SYNC, us (default: external 50000, internal 80 % "
                 "of the period)");
  app.add_option("--sync-timeout-ms", sync_timeout_ms,
                 "external: no SYNC this long -> safe state, exit 1")
      ->check(CLI::Range(1U, 60000U));
  app.add_option("--startup-timeout-ms", startup_timeout_ms,
                 "external: wait this long for the first SYNC")
      ->check(CLI::Range(1U, 3600000U));
  app.add_option("--estop-timeout-ms", estop_timeout_ms,
                 "e-stop panel silent this long -> e-stop (0: no panel fitted, bench only)")
      ->check(CLI::Range(0U, 10000U));
  app.add_option("--watchdog-ms", watchdog_ms, "control loop stalled this long -> exit 1 (0: off)")
      ->check(CLI::Range(0U, 60000U));
  app.add_option("--frame-format", frame_format, "fd (CAN FD with BRS, default) | classic")
      ->check(CLI::IsMember({"fd", "classic"}));
  app.add_option("--log-level", log_level, "error | warn | info (default) | debug")
      ->check(CLI::IsMember({"error", "warn", "info", "debug"}));
  app.add_flag("--print-config", print_config,
               "write the parameters (defaults, or --config's) as a valid file and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    // --help / --version: printed, exit 0
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);
    return fw::kExitUsage;
  }

  // parameters: defaults, the file, then --period-us
  fw::Params params = fw::DefaultParams();
  if (!config_path.empty()) {
    std::string error;
    if (!fw::LoadParamsFile(config_path, &params, &error)) {
      std::fprintf(stderr, "hal-firmware: %s\n", error.c_str());
      return fw::kExitUsage;
    }
  }
  if (period_us != 0) {
    params.control_period_us = period_us;
    const fw::ParamCheck check = fw::ValidateParams(params);
    if (check.status != fw::ParamStatus::kOk) {
      std::fprintf(stderr, "hal-firmware: --period-us %u: %s = %g not allowed (allowed [%g, %g])\n",
                   period_us, check.field, static_cast<double>(check.value),
                   static_cast<double>(check.min), static_cast<double>(check.max));
      return fw::kExitUsage;
    }
  }
  if (print_config) {
    std::fputs(fw::FormatParamsYaml(params).c_str(), stdout);
    return 0;
  }
  if (iface.empty()) {
    std::fprintf(stderr,
                 "hal-firmware: --can IFACE is required (e.g. --can vcan0, "
                 "--can userspace:/run/halemu/bus.sock)\n");
    return fw::kExitUsage;
  }

  // loop options
  fw::LoopOptions options;
  options.sync = sync_text == "internal" ? fw::SyncMode::kInternal : fw::SyncMode::kExternal;
  options.period_us = params.control_period_us;
  if (collect_us > static_cast<int64_t>(1000000)) {
    std::fprintf(stderr, "hal-firmware: --collect-us %lld: allowed [0, 1000000]\n",
                 static_cast<long long>(collect_us));
    return fw::kExitUsage;
  }
  options.collect_us = collect_us >= 0 ? static_cast<uint32_t>(collect_us)
                                       : fw::DefaultCollectUs(options.sync, options.period_us);
  if (options.sync == fw::SyncMode::kInternal && options.collect_us >= options.period_us) {
    std::fprintf(stderr,
                 "hal-firmware: --collect-us %u: with --sync internal it must be "
                 "shorter than the period (allowed [0, %u))\n",
                 options.collect_us, options.period_us);
    return fw::kExitUsage;
  }
  options.sync_timeout_us = sync_timeout_ms * 1000U;
  options.startup_timeout_us = startup_timeout_ms * 1000U;
  options.collector.estop_timeout_us = estop_timeout_ms * 1000U;
  options.watchdog_us = static_cast<uint64_t>(watchdog_ms) * 1000U;
  options.fd_frames = frame_format == "fd";
  options.log_level = log_level == "error"  ? fw::LogLevel::kError
                      : log_level == "warn" ? fw::LogLevel::kWarn
                      : log_level == "info" ? fw::LogLevel::kInfo
                                            : fw::LogLevel::kDebug;

  // the bus
  br::PortOptions port_options;
  port_options.fd = options.fd_frames;
  br::OpenResult opened = br::OpenPort(iface, port_options);
  if (!opened.port && opened.bad_interface) {
    // a malformed --can is a usage error (exit 2), not a bus that failed (exit 3)
    std::fprintf(stderr, "hal-firmware: --can %s: %s; exit 2\n", iface.c_str(),
                 opened.error.c_str());
    return fw::kExitUsage;
  }
  if (!opened.port) {
    std::fprintf(stderr, "hal-firmware: cannot open CAN interface '%s': %s; exit 3\n",
                 iface.c_str(), opened.error.c_str());
    return fw::kExitBus;
  }

  // signals: a clean stop sends disable commands first
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  // the one startup line
  std::fprintf(stderr,
               "hal-firmware: can %s (%s, %s frames), sync %s, period %u us, collect %u us, "
               "sync timeout %u ms, e-stop timeout %u ms, params %s\n",
               iface.c_str(), opened.description.c_str(),
               options.fd_frames && opened.port->SupportsFd() ? "FD" : "classic",
               SyncText(options.sync), options.period_us, options.collect_us, sync_timeout_ms,
               estop_timeout_ms, config_path.empty() ? "defaults" : config_path.c_str());
  return fw::RunPeriodLoop(opened.port.get(), params, options, &g_stop);
}
