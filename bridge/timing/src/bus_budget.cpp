// SPDX-License-Identifier: MIT
#include "halemu/bridge/bus_budget.hpp"

#include <cstdio>

namespace halemu::bridge {

namespace {

uint64_t Gcd(uint64_t a, uint64_t b) {
  while (b != 0) {
    const uint64_t r = a % b;
    a = b;
    b = r;
  }
  return a;
}

// the controller's timer messages: cyclic, not SYNC-driven, not event traffic
bool IsControllerTimer(const MessageDef& m) {
  return m.sender == Node::kController && m.cycle_sync_ticks == 0 && m.cycle_time_us != 0 &&
         m.min_interval_us == 0;
}

}  // namespace

BusBudget ComputeBudget(const BusProfile& profile) {
  return ComputeBudget(profile, kMessages, kMessageCount);
}

BusBudget ComputeBudget(const BusProfile& profile, const MessageDef* messages, size_t count) {
  BusBudget budget;
  budget.profile = profile;
  const uint64_t period_us = profile.ControlPeriodUs();
  double device_timers_us = 0.0, device_heartbeat_us = 0.0;
  uint64_t hyper_us = period_us;
  for (size_t i = 0; i < count; ++i) {
    const MessageDef& m = messages[i];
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
    // the busiest fault-free period, device side: one e-stop frame, one device heartbeat (the
    // longest); emergencies are fault traffic
    if (m.cycle_sync_ticks == 0 && m.cycle_time_us != 0 && m.sender != Node::kController) {
      if (m.kind == MessageKind::kHeartbeat) {
        device_heartbeat_us = row.frame_us > device_heartbeat_us ? row.frame_us : device_heartbeat_us;
      } else if (m.kind != MessageKind::kNodeEmergency &&
                 m.kind != MessageKind::kControllerEmergency) {
        device_timers_us += row.frame_us;
      }
    }
    if (IsControllerTimer(m))
      hyper_us = hyper_us / Gcd(hyper_us, m.cycle_time_us) * m.cycle_time_us;
    budget.rows.push_back(row);
  }
  // the controller side: every period of the timers' common cycle, the frames due in it (a
  // frame due at offset + n cycle goes out in the first period at or after that time)
  const uint64_t periods = hyper_us / period_us;
  std::vector<double> slot_us(periods, 0.0);
  for (const BudgetRow& row : budget.rows) {
    const MessageDef& m = *row.message;
    if (!IsControllerTimer(m)) continue;
    for (uint64_t due = m.cycle_offset_us; due < m.cycle_offset_us + hyper_us;
         due += m.cycle_time_us) {
      slot_us[((due + period_us - 1) / period_us) % periods] += row.frame_us;
    }
  }
  for (const double us : slot_us) {
    budget.controller_timer_peak_us =
        us > budget.controller_timer_peak_us ? us : budget.controller_timer_peak_us;
  }
  budget.timer_hyperperiod_periods = periods;
  budget.peak_period_us = budget.period_busy_us + budget.controller_timer_peak_us +
                          device_timers_us + device_heartbeat_us;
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
    char offset[32] = "";
    if (r.message->cycle_offset_us != 0) {
      std::snprintf(offset, sizeof offset, " (+%g ms)", r.message->cycle_offset_us / 1000.0);
    }
    std::snprintf(line, sizeof line, "| %s | 0x%03X | %s | %g%s%s | %u | %u + %u | %.1f | %.2f |\n",
                  r.message->name, r.message->id, NodeName(r.message->sender), r.rate_hz,
                  r.event ? " (max)" : "", offset, r.message->dlc, r.bits.nominal, r.bits.data,
                  r.frame_us, 100.0 * r.load);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "| **total** | | | | | | | **%.2f** |\n\nProfile: %s. Every-period messages: "
                "%.2f %%; SYNC-driven frames of one period: %.1f us of %u us; busiest period "
                "(SYNC-driven + the timer frames that fall into it): %.1f us (%.1f %%), of "
                "which the controller's timer frames at their offsets %.1f us (the most of any "
                "of the %llu periods of their common cycle).\n",
                100.0 * b.total_load, Describe(b.profile).c_str(), 100.0 * b.cycle_load,
                b.period_busy_us, b.profile.ControlPeriodUs(), b.peak_period_us,
                100.0 * b.peak_period_us / b.profile.ControlPeriodUs(), b.controller_timer_peak_us,
                static_cast<unsigned long long>(b.timer_hyperperiod_periods));
  out += line;
  return out;
}

}  // namespace halemu::bridge
