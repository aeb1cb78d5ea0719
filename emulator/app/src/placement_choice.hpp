// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cpu_placement.hpp"

/// `halemu run --cpu auto` (the default): the lockstep placement chosen by measuring how busy
/// this process's CPUs were while the run set itself up (docs/performance.md, "The automatic
/// placement"). A second core that nobody else used gets the firmware and both receivers spin
/// a short while instead of sleeping (split: the hand-over costs ~1 us instead of ~11 us);
/// otherwise both processes share one core and hand the turn over with a futex (same: a
/// spinning receiver there would only keep its peer from running).
namespace halemu::emu::run {

/// One CPU's time counters from /proc/stat, in clock ticks (USER_HZ).
struct CpuTicks {
  int cpu = -1;         ///< the CPU number (the "cpuN" line)
  uint64_t idle = 0;    ///< idle + iowait
  uint64_t total = 0;   ///< every field of the line (steal included: the host took it)
};

/// What /proc/stat says at one instant.
struct CpuSample {
  std::vector<CpuTicks> cpus;  ///< the per-CPU lines, in file order
  int procs_running = -1;      ///< runnable tasks now, this one included (-1: not given)
  bool ok = false;             ///< at least one cpuN line was read
};

/// Parses the text of /proc/stat (the aggregate "cpu " line is skipped).
CpuSample ParseProcStat(const std::string& text);

/// Reads /proc/stat now (ok = false where it cannot be read).
CpuSample ReadCpuSample();

/// The measurement the choice is made from.
struct PlacementInputs {
  std::vector<int> allowed;  ///< the CPUs this process may run on
  int current_cpu = -1;      ///< the CPU this thread is on at the end of the window
  CpuSample before, after;   ///< /proc/stat at the window's start and end
  double self_cpu_s = 0.0;   ///< this process's own CPU time within the window, s
  int64_t ticks_per_s = 100; ///< USER_HZ (sysconf(_SC_CLK_TCK))
};

/// The automatic choice.
struct PlacementChoice {
  CpuPlacement placement;    ///< kSame or kSplit with both CPUs named
  int spin_us = 0;           ///< the shared-memory receivers' spin before they sleep, us
  double window_s = 0.0;     ///< the window measured, s (0: no measurement)
  double second_cpu_free = 0.0;  ///< the firmware's would-be core: its idle share, 0..1
  std::string reason;        ///< one line for summary.json and the log
};

/// A second core counts as free when others left it idle for this share of the window (and
/// halemu's own core too, counting halemu's own setup as its own): a spinning firmware needs
/// nearly a whole core, and a share lower than this is a user it would take the core from.
inline constexpr double kSplitMinIdleShare = 0.75;
/// Below this window the tick counters (10 ms each) say nothing: same.
inline constexpr double kMinWindowS = 0.02;

/// The choice from a measurement: split (halemu on the CPU with the most idle share, the
/// firmware on the next) when both shares are >= kSplitMinIdleShare and /proc/stat's
/// runnable count left a CPU for the firmware at the window's end; else same on the CPU with
/// the most idle share (ties: the current CPU). Spin: `split_spin_us` for split, 0 for same.
/// Pure: fed synthetic samples in the tests.
PlacementChoice ChoosePlacement(const PlacementInputs& in, int split_spin_us);

}  // namespace halemu::emu::run
