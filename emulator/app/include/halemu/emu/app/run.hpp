// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "halemu/emu/app/run_options.hpp"

/// `halemu run`: one scenario against the firmware over CAN (docs/running.md), leaving the
/// outputs of docs/outputs.md in the run's folder.
namespace halemu::emu {

/// Runs one scenario; returns the exit code (kExitPass, kExitFail, kExitBadInput). Messages
/// go to stdout (what was opened) and stderr (errors, progress).
int Run(const RunOptions& options);

/// The firmware executable `options` selects: --firmware, else $HALEMU_FIRMWARE, else
/// ../../firmware/app/hal-firmware or ./hal-firmware next to self_path. "" if none is an
/// executable file; *tried lists what was looked at.
std::string ResolveFirmwarePath(const RunOptions& options, std::string* tried);

/// The halemu version ("0.1.0").
const char* HalemuVersion();

}  // namespace halemu::emu
