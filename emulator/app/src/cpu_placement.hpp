// SPDX-License-Identifier: MIT
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

/// Where the two processes of a lockstep run execute (`halemu run --cpu`, docs/performance.md
/// has the figures that chose the default): a lockstep period is a round trip between halemu
/// and the firmware, and its cost depends mostly on whether the wake crosses cores.
namespace halemu::emu::run {

/// A CPU placement.
struct CpuPlacement {
  /// auto: chosen by measurement at the start of the run (placement_choice.hpp)
  enum class Kind { kNone, kAuto, kSame, kSplit };
  Kind kind = Kind::kNone;  ///< none: the scheduler decides
  int emulator_cpu = -1;    ///< same / split: halemu's loop thread (-1: the CPU it runs on)
  int firmware_cpu = -1;    ///< split: the firmware (-1: another allowed CPU)
};

/// Parses "auto" | "none" | "same[:CPU]" | "split[:CPU,CPU]"; false with *error naming the allowed
/// forms and this machine's CPUs.
bool ParseCpuPlacement(const std::string& text, CpuPlacement* out, std::string* error);

/// Pins this thread and process `firmware_pid` as `placement` says; false with *error (a CPU
/// outside this process's affinity, or split on a single allowed CPU). kNone: nothing
/// (kAuto must be chosen first: nothing either). *applied (optional): the placement with
/// the CPUs it picked filled in.
bool ApplyCpuPlacement(const CpuPlacement& placement, pid_t firmware_pid, std::string* error,
                       CpuPlacement* applied = nullptr);

/// The CPUs this process may run on, in order (empty where they cannot be read).
std::vector<int> AllowedCpus();

/// "auto", "none", "same:0", "split:0,1" (for summary.json and the replay command).
std::string Describe(const CpuPlacement& placement);

}  // namespace halemu::emu::run
