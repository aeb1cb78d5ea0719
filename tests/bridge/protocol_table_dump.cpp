// SPDX-License-Identifier: MIT
// Prints the codec's message/signal table as JSON (stdout) for dbc_check.py, which compares
// it with halemu.dbc. Cycle times are given as the DBC states them: at the default 1 kHz
// control rate for SYNC-driven messages. Each message's framing is that of the frame the
// firmware and the emulator send under the default bus profile (ToFrame): FD, BRS, extended.
#include <cstdio>

#include "halemu/bridge/protocol.hpp"
#include "halemu/bridge/protocol_frame.hpp"

using halemu::bridge::kMessageCount;
using halemu::bridge::kMessages;
using halemu::bridge::kNodeCount;
using halemu::bridge::Node;
using halemu::bridge::NodeBit;
using halemu::bridge::NodeName;

int main() {
  constexpr unsigned kDefaultControlPeriodUs = 1000;
  std::printf("{\"messages\": [\n");
  for (size_t m = 0; m < kMessageCount; ++m) {
    const auto& d = kMessages[m];
    const unsigned cycle_us =
        d.cycle_sync_ticks != 0 ? d.cycle_sync_ticks * kDefaultControlPeriodUs : d.cycle_time_us;
    std::printf(
        "  {\"name\": \"%s\", \"id\": %u, \"dlc\": %u, \"sender\": \"%s\", \"receivers\": [",
        d.name, d.id, d.dlc, NodeName(d.sender));
    halemu::bridge::Payload payload{};
    payload.id = d.id;
    payload.dlc = d.dlc;
    const halemu::bridge::Frame frame =
        halemu::bridge::ToFrame(payload, halemu::bridge::DefaultBusProfile());
    bool first = true;
    for (int n = 0; n < kNodeCount; ++n) {
      if ((d.receivers & NodeBit(static_cast<Node>(n))) == 0) continue;
      std::printf("%s\"%s\"", first ? "" : ", ", NodeName(static_cast<Node>(n)));
      first = false;
    }
    std::printf(
        "], \"fd\": %s, \"brs\": %s, \"extended\": %s, "
        "\"cycle_time_ms\": %g, \"cycle_offset_ms\": %g, \"sync_ticks\": %u, "
        "\"min_interval_ms\": %g, "
        "\"e2e\": %s, \"e2e_data_id\": %u, \"signals\": [\n",
        (frame.flags & halemu::bridge::kFrameFd) != 0 ? "true" : "false",
        (frame.flags & halemu::bridge::kFrameBrs) != 0 ? "true" : "false",
        (frame.flags & halemu::bridge::kFrameExtended) != 0 ? "true" : "false", cycle_us / 1000.0,
        d.cycle_offset_us / 1000.0, d.cycle_sync_ticks, d.min_interval_us / 1000.0,
        d.e2e ? "true" : "false", d.e2e_data_id);
    for (uint8_t i = 0; i < d.signal_count; ++i) {
      const auto& s = d.signals[i];
      std::printf(
          "    {\"name\": \"%s\", \"start_bit\": %u, \"length\": %u, "
          "\"little_endian\": true, \"is_signed\": %s, \"factor\": %.9g, "
          "\"offset\": %.9g, \"min\": %.9g, \"max\": %.9g, \"unit\": \"%s\"}%s\n",
          s.name, s.start_bit, s.length, s.is_signed ? "true" : "false",
          static_cast<double>(s.factor), static_cast<double>(s.offset),
          static_cast<double>(s.minimum), static_cast<double>(s.maximum), s.unit,
          i + 1 < d.signal_count ? "," : "");
    }
    std::printf("  ]}%s\n", m + 1 < kMessageCount ? "," : "");
  }
  std::printf("]}\n");
  return 0;
}
