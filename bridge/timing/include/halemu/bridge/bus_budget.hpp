// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "halemu/bridge/bus_timing.hpp"
#include "halemu/bridge/protocol.hpp"

/// The worst-case bus budget of the protocol under a bus profile, computed from the codec's
/// message table (so it cannot go stale): every message at its highest possible rate, every
/// frame at its worst-case bit-stuffed length (WorstCaseFrameBits).
namespace halemu::bridge {

/// Largest allowed worst-case bus load (ISSUE: <= 70 % at the default control rate).
inline constexpr double kMaxBusLoad = 0.70;

/// One message's share of the bus.
struct BudgetRow {
  const MessageDef* message = nullptr;  ///< the message
  double rate_hz = 0.0;   ///< highest rate: SYNC-driven control_rate / ticks; timer 1 / cycle;
                          ///< event and on-change messages 1 / min_interval
  bool event = false;     ///< rate bounded by an inhibit time, not a cycle
  FrameBits bits;         ///< worst-case bits per frame
  double frame_us = 0.0;  ///< worst-case time on the wire per frame, us
  double load = 0.0;      ///< rate * frame time, fraction of the bus
};

/// The budget of one profile.
struct BusBudget {
  BusProfile profile;           ///< the profile
  std::vector<BudgetRow> rows;  ///< one per message, in identifier order
  double total_load = 0.0;      ///< sum of rows, fraction of the bus
  double cycle_load = 0.0;      ///< the messages sent every control period only
  double period_busy_us = 0.0;  ///< worst-case bus time of one control period's SYNC-driven
                                ///< frames (in the period where every SYNC-driven message is due)
  /// Worst-case bus time of the busiest control period without faults: the SYNC-driven
  /// frames of period_busy_us plus the timer frames that can fall into the same period. The
  /// controller's timer messages all start at its first period and are due at
  /// cycle_offset_us + n cycle_time_us after it, each sent in the first period at or after
  /// its due time: controller_timer_peak_us is the most any one period of their common
  /// cycle carries (frames with equal offsets coincide, staggered offsets spread them).
  /// Added to it: one ESTOP_STATUS and one device heartbeat (the device nodes run their own
  /// clocks, so they may land in that period; their heartbeats are spread one period apart).
  /// This is the window the trace's bus_load measures (its max), with exact instead of
  /// worst-case bit stuffing.
  double peak_period_us = 0.0;
  /// The controller timer frames of the busiest period, us (part of peak_period_us).
  double controller_timer_peak_us = 0.0;
  /// Control periods in the controller timers' common cycle (lcm of their cycles / period).
  uint64_t timer_hyperperiod_periods = 0;
};

/// Computes the budget of the protocol (kMessages) under `profile`. In the FD profile every
/// frame is an FD frame with BRS; in the classic profile a classic frame.
BusBudget ComputeBudget(const BusProfile& profile);

/// The same for any message table (`messages[0..count)`, e.g. the protocol's with its timer
/// offsets changed, to see what they buy). Rows point into `messages`.
BusBudget ComputeBudget(const BusProfile& profile, const MessageDef* messages, size_t count);

/// The budget as a Markdown table (message, sender, rate, DLC, worst-case bits, load), with
/// a total line; the same text is in docs/protocol.md (a test compares them).
std::string FormatBudgetMarkdown(const BusBudget& budget);

}  // namespace halemu::bridge
