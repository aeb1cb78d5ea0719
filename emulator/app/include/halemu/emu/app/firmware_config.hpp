// SPDX-License-Identifier: MIT
#pragma once

#include <string>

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
std::string FirmwareConfigYaml(const Scenario& scenario);

}  // namespace halemu::emu
