// SPDX-License-Identifier: MIT
#include "halemu/bridge/bus_budget.hpp"

#include <cstdio>

namespace halemu::bridge {

BusBudget ComputeBudget(const BusProfile& profile) {
  BusBudget budget;
  budget.profile = profile;
  double timers_us = 0.0, device_heartbeat_us = 0.0;
  for (size_t i = 0; i < kMessageCount; ++i) {
    const MessageDef& m = kMessages[i];
    BudgetRow row;
    row.message = &m;
    // highest rate the message can have
    if (m.min_interval_us != 0) {
      row.rate_hz = 1e6 / m.min_interval_us;
      row.event = true;
    } else if (m.cycle_sync_ticks != 0) {
      row.rate_hz = static_cast<double>(profile.control_rate_hz) / m.cycle_sync_ticks;
    } else if (m.cycle_time_us != 0) {
      row.rate_hz = 1e6 / m.cycle_time_us;
    }
    row.bits = WorstCaseFrameBits(profile.fd, false, profile.fd, m.dlc);
    row.frame_us = static_cast<double>(DurationNs(row.bits, profile)) / 1000.0;
    row.load = row.rate_hz * row.frame_us * 1e-6;
    budget.total_load += row.load;
    if (m.cycle_sync_ticks == 1) budget.cycle_load += row.load;
    if (m.cycle_sync_ticks != 0) budget.period_busy_us += row.frame_us;
    // the busiest fault-free period: controller timers coincide, one e-stop frame, one
    // device heartbeat (the longest); emergencies are fault traffic
    if (m.cycle_sync_ticks == 0 && m.cycle_time_us != 0) {
      if (m.kind == MessageKind::kHeartbeat && m.sender != Node::kController) {
        device_heartbeat_us = row.frame_us > device_heartbeat_us ? row.frame_us : device_heartbeat_us;
      } else if (m.kind != MessageKind::kNodeEmergency &&
                 m.kind != MessageKind::kControllerEmergency) {
        timers_us += row.frame_us;
      }
    }
    budget.rows.push_back(row);
  }
  budget.peak_period_us = budget.period_busy_us + timers_us + device_heartbeat_us;
  return budget;
}

std::string FormatBudgetMarkdown(const BusBudget& b) {
  std::string out;
  char line[512];
  out +=
      "| message | id | sender | rate (Hz) | DLC | worst-case bits (nominal + data) | "
      "time (us) | load (%) |\n";
  out += "|---|---|---|---:|---:|---:|---:|---:|\n";
  for (const BudgetRow& r : b.rows) {
    std::snprintf(line, sizeof line, "| %s | 0x%03X | %s | %g%s | %u | %u + %u | %.1f | %.2f |\n",
                  r.message->name, r.message->id, NodeName(r.message->sender), r.rate_hz,
                  r.event ? " (max)" : "", r.message->dlc, r.bits.nominal, r.bits.data, r.frame_us,
                  100.0 * r.load);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "| **total** | | | | | | | **%.2f** |\n\nProfile: %s. Every-period messages: "
                "%.2f %%; SYNC-driven frames of one period: %.1f us of %u us; busiest period "
                "(SYNC-driven + the timer frames that fall into it): %.1f us (%.1f %%).\n",
                100.0 * b.total_load, Describe(b.profile).c_str(), 100.0 * b.cycle_load,
                b.period_busy_us, b.profile.ControlPeriodUs(), b.peak_period_us,
                100.0 * b.peak_period_us / b.profile.ControlPeriodUs());
  out += line;
  return out;
}

}  // namespace halemu::bridge
