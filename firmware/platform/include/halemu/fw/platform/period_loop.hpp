// SPDX-License-Identifier: MIT
#pragma once

#include <csignal>
#include <cstdint>
#include <string>

#include "halemu/bridge/port.hpp"
#include "halemu/fw/params.hpp"
#include "halemu/fw/platform/input_collector.hpp"

/// The firmware's period loop: tick source (external SYNC or its own timer), collection of
/// the period's measurements, one fw::Step, the period's frames, and the process-level
/// reactions (emulator lost, stop requested, bus gone). docs/firmware-process.md describes
/// the rules; the exit codes are ExitCode.
namespace halemu::fw {

/// Who produces the SYNC tick.
enum class SyncMode : uint8_t {
  kExternal = 0,  ///< another node (the emulator in lockstep) sends SYNC; each starts a period
  kInternal = 1,  ///< our monotonic timer sends SYNC every period (a real board, real time)
};

/// Process exit codes (stable: `halemu run` relies on them).
enum ExitCode : int {
  kExitStopped = 0,    ///< clean stop requested (SIGTERM / SIGINT): disable commands sent
  kExitSafeState = 1,  ///< safe-state exit after a fault: SYNC lost (emulator gone), watchdog
  kExitUsage = 2,      ///< bad config file or arguments
  kExitBus = 3,        ///< bus error: port closed, interface down, send / receive failed
};

/// Stderr verbosity.
enum class LogLevel : uint8_t { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

/// Platform parameters of the loop (command-line options; fw::Params are the core's).
struct LoopOptions {
  SyncMode sync = SyncMode::kExternal;  ///< tick source
  uint32_t period_us = 1000;            ///< control period, us (= Params::control_period_us)
  /// Collection deadline after the period's SYNC, us: Step runs when every expected frame is
  /// in or this much time has passed (external: also when the next SYNC arrives).
  uint32_t collect_us = 0;
  uint32_t sync_timeout_us = 100000;       ///< external: no SYNC this long -> emulator lost
  uint32_t startup_timeout_us = 10000000;  ///< external: wait this long for the first SYNC
  uint64_t watchdog_us = 1000000;          ///< loop silent this long -> _exit(1) (0: off)
  CollectorOptions collector{};            ///< e-stop panel silence
  bool fd_frames = true;                   ///< send CAN FD (BRS) frames if the port can
  LogLevel log_level = LogLevel::kInfo;    ///< stderr verbosity
};

/// Default collection deadline for a mode and period: external 50 ms (lockstep: normally
/// ended by "all frames in"), internal 80 % of the period.
uint32_t DefaultCollectUs(SyncMode mode, uint32_t period_us);

/// Runs the loop on `port` until a stop request (`*stop_flag` != 0, set by a signal
/// handler), emulator loss or a bus error; returns the ExitCode. Writes the startup line,
/// fault changes and the exit reason to stderr (the caller prints the startup line).
int RunPeriodLoop(bridge::Port* port, const Params& params, const LoopOptions& options,
                  const volatile std::sig_atomic_t* stop_flag);

}  // namespace halemu::fw
