// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "halemu/emu/scenario.hpp"

/// The firmware's configuration file for one run (DIR/firmware.yaml), written from the
/// scenario's `firmware` section. The emulator does not know the firmware's parameters: it
/// passes them through and the firmware validates them (unknown keys: exit 2).
namespace halemu::emu {

/// The YAML text of firmware.yaml: the top-level map of `firmware.params_file` (if any),
/// overlaid with `firmware.overrides` (an override replaces the file's value of that key),
/// plus `control_period_us` = the scenario's control period when neither gives it.
/// Throws ScenarioError naming the file and key: params_file unreadable, not YAML, not a
/// map, or a `control_period_us` that differs from the scenario's `control_period_us`.
/// With check_with_hal_firmware (the run's firmware is hal-firmware) the result is checked
/// with hal-firmware's own parser (fw::ParseParamsYaml) before any run: a value it refuses
/// is a ScenarioError at the line that gave it (the scenario's `firmware.overrides` line, or
/// the params file's line), not at the generated file's. Another firmware (`--firmware`)
/// validates its own file.
std::string FirmwareConfigYaml(const Scenario& scenario, bool check_with_hal_firmware = true);

/// Wall time the firmware waits for a SYNC in lockstep before it declares the link lost,
/// unless told otherwise: in lockstep the emulator owns time, and a host stall (a loaded
/// machine) is not a lost link; 10 s still ends a firmware whose emulator has died.
inline constexpr int kLockstepSyncTimeoutMs = 10000;
/// The firmware's control-loop watchdog in lockstep, for the same reason, ms.
inline constexpr int kLockstepWatchdogMs = 10000;

/// The firmware's wall-clock monitor arguments for a run. Lockstep: --sync-timeout-ms
/// sync_timeout_ms (0: kLockstepSyncTimeoutMs) and --watchdog-ms kLockstepWatchdogMs, each
/// unless `firmware_args` (--firmware-arg) already sets it. Realtime (a real bus, real
/// time): none, the firmware keeps its own defaults (100 ms, 1000 ms).
std::vector<std::string> FirmwareMonitorArgs(bool lockstep, int sync_timeout_ms,
                                             const std::vector<std::string>& firmware_args);

}  // namespace halemu::emu
