// SPDX-License-Identifier: MIT
#include "halemu/bridge/bus_timing.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "halemu/bridge/bus_budget.hpp"
#include "halemu/bridge/protocol_frame.hpp"

namespace halemu::bridge {
namespace {

Frame MakeFrame(uint32_t id, uint8_t len, uint8_t fill, uint8_t flags = 0) {
  Frame f;
  f.id = id;
  f.len = len;
  f.flags = flags;
  for (uint8_t i = 0; i < len; ++i) f.data[i] = fill;
  return f;
}

BusProfile Classic1M() {
  BusProfile p;
  p.fd = false;
  p.nominal_bitrate_bps = 1000000;
  p.data_bitrate_bps = 1000000;
  return p;
}

// ---- frame lengths, by hand ----

TEST(Crc15Can, MatchesTheCatalogueCheckValue) {
  // CRC-15/CAN check value (reveng catalogue): ASCII "123456789" -> 0x059E
  std::vector<uint8_t> bits;
  for (char c : std::string("123456789")) {
    for (int b = 7; b >= 0; --b) bits.push_back(static_cast<uint8_t>((c >> b) & 1));
  }
  EXPECT_EQ(Crc15Can(bits.data(), bits.size()), 0x059E);
}

TEST(ExactFrameBits, ClassicAllZeroFrameHasSixStuffBits) {
  // SOF..DLC = 19 zero bits and CRC-15 of zeros = 0: 34 zero bits, a stuff bit after every
  // 5th (bits 5, 10, .., 30): 34 + 6 + CRC del, ACK, ACK del (3) + EOF (7) + IFS (3) = 53
  const FrameBits bits = ExactFrameBits(MakeFrame(0x000, 0, 0));
  EXPECT_EQ(bits.nominal, 53U);
  EXPECT_EQ(bits.data, 0U);
  // canframelen's worst case for DLC 0: (269 + 0) / 5 = 53
  EXPECT_EQ(WorstCaseFrameBits(false, false, false, 0).nominal, 53U);
}

TEST(ExactFrameBits, FdAllZeroFrameSplitsAtTheBitRateSwitch) {
  // SOF + 11 id + RRS + IDE = 14 zeros (stuff after the 5th and 10th), FDF 1, res 0, BRS 1 |
  // ESI 0, DLC 0000: five zeros end the data-less dynamic part, so the due stuff bit is the
  // first fixed stuff bit. Nominal: 17 + 2 stuff + CRC del/ACK/ACK del/EOF (10) + IFS 3 = 32.
  // Data: ESI + DLC (5) + stuff count, CRC17 and fixed stuff bits (28 - delimiter) = 32.
  const FrameBits bits = ExactFrameBits(MakeFrame(0x000, 0, 0, kFrameFd | kFrameBrs));
  EXPECT_EQ(bits.nominal, 32U);
  EXPECT_EQ(bits.data, 32U);
  // without BRS everything is nominal, and BRS = 0 makes res, BRS, ESI and two DLC bits a run
  // of five zeros: one more stuff bit, 22 + 3 + 28 + 9 + 3 = 65
  const FrameBits slow = ExactFrameBits(MakeFrame(0x000, 0, 0, kFrameFd));
  EXPECT_EQ(slow.nominal, 65U);
  EXPECT_EQ(slow.data, 0U);
}

TEST(ExactFrameBits, FdFrameWithDataCountsStuffBitsInEachPhase) {
  // id 0x7FF, one zero byte: SOF 0, eleven 1s (stuff after the 5th and 10th: arbitration),
  // RRS IDE 0 0, FDF res BRS 1 0 1 | ESI 0, DLC 0001, data 00000000: ESI..DLC give no run
  // of five; the data's 5th zero is stuffed (data phase). 30 bits + 3 stuff.
  // Nominal 17 + 2 + 13 = 32; data 13 + 1 + 27 = 41.
  const FrameBits bits = ExactFrameBits(MakeFrame(0x7FF, 1, 0x00, kFrameFd | kFrameBrs));
  EXPECT_EQ(bits.nominal, 32U);
  EXPECT_EQ(bits.data, 41U);
  // kernel worst case for 1 byte: stuff(30) = 37, + 28 + 9 + 3 = 77; 34 of them nominal
  const FrameBits worst = WorstCaseFrameBits(true, false, true, 1);
  EXPECT_EQ(worst.nominal, 34U);
  EXPECT_EQ(worst.Total(), 77U);
}

TEST(WorstCaseFrameBits, MatchesCanframelenAndTheKernelFormulas) {
  // classic, canframelen CFL_WORSTCASE: (269 + 48 * 8) / 5 = 130; extended (389 + 384) / 5 = 154
  EXPECT_EQ(WorstCaseFrameBits(false, false, false, 8).nominal, 130U);
  EXPECT_EQ(WorstCaseFrameBits(false, true, false, 8).nominal, 154U);
  // FD, can_frame_bits: len 8: stuff(86) = 107, + 28 + 12 = 147; len 64: stuff(534) = 667,
  // + 33 + 12 = 712; extended len 8: stuff(105) = 131, + 40 = 171
  EXPECT_EQ(WorstCaseFrameBits(true, false, true, 8).Total(), 147U);
  EXPECT_EQ(WorstCaseFrameBits(true, false, false, 64).Total(), 712U);
  EXPECT_EQ(WorstCaseFrameBits(true, true, true, 8).Total(), 171U);
  // arbitration phase of an extended FD frame: stuff(36) = 44, + 13 = 57
  EXPECT_EQ(WorstCaseFrameBits(true, true, true, 8).nominal, 57U);
}

TEST(ExactFrameBits, NeverExceedsTheTrueWorstCaseNorUndercutsTheUnstuffedLength) {
  // the kernel's bound (a stuff bit every 4 bits after the first) holds for any payload;
  // without stuffing a classic frame has 47 + 8 len bits (SFF) or 67 + 8 len (EFF)
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 3000; ++trial) {
    Frame f;
    const bool fd = trial % 2 == 0;
    const bool ext = trial % 3 == 0;
    f.flags = static_cast<uint8_t>((fd ? kFrameFd | kFrameBrs : 0) | (ext ? kFrameExtended : 0));
    f.id = static_cast<uint32_t>(rng()) & (ext ? 0x1FFFFFFFU : 0x7FFU);
    static const uint8_t kFdLens[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
    f.len = fd ? kFdLens[rng() % 16] : static_cast<uint8_t>(rng() % 9);
    // biased payloads (runs of equal bits) as well as random ones
    for (int i = 0; i < f.len; ++i) {
      f.data[i] = static_cast<uint8_t>(trial % 5 == 0 ? (rng() % 2 ? 0x00 : 0xFF) : rng());
    }
    const FrameBits exact = ExactFrameBits(f);
    if (fd) {
      const FrameBits worst = WorstCaseFrameBits(true, ext, true, f.len);
      EXPECT_LE(exact.Total(), worst.Total());
      EXPECT_LE(exact.nominal, worst.nominal);
      EXPECT_GE(exact.Total(), (ext ? 41U : 22U) + 8U * f.len + (f.len <= 16 ? 28U : 33U) + 12U);
    } else {
      const uint32_t stuffable = (ext ? 54U : 34U) + 8U * f.len;
      EXPECT_LE(exact.nominal, stuffable + (stuffable - 1) / 4 + 13U);
      EXPECT_GE(exact.nominal, (ext ? 67U : 47U) + 8U * f.len);
    }
  }
}

// The bit-serial definition ExactFrameBits is held to: the frame's bits written out one by
// one, then stuffed and (classic) CRC'd bit by bit, as ISO 11898-1 describes them (the
// implementation steps bytes through tables instead).
FrameBits ReferenceFrameBits(const Frame& f) {
  std::vector<uint8_t> bits;
  auto push = [&bits](uint32_t v, int w) {
    for (int i = w - 1; i >= 0; --i) bits.push_back(static_cast<uint8_t>((v >> i) & 1U));
  };
  // stuff bits of bits[0..n), those triggered before `split` also in *before; with
  // drop_last, one due right after the last bit is not counted
  auto stuff_bits = [&bits](size_t split, bool drop_last, uint32_t* before) {
    uint32_t count = 0;
    *before = 0;
    uint8_t prev = bits[0];
    int run = 1;
    for (size_t i = 1; i < bits.size(); ++i) {
      if (bits[i] == prev) {
        ++run;
      } else {
        prev = bits[i];
        run = 1;
      }
      if (run == 5) {
        if (drop_last && i == bits.size() - 1) break;
        ++count;
        if (i < split) ++*before;
        prev = static_cast<uint8_t>(prev ^ 1U);
        run = 1;
      }
    }
    return count;
  };
  static const uint8_t kFdDlc[65] = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  9,  9,  9,  10, 10,
                                     10, 10, 11, 11, 11, 11, 12, 12, 12, 12, 13, 13, 13, 13, 13,
                                     13, 13, 13, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14,
                                     14, 14, 14, 14, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15,
                                     15, 15, 15, 15, 15};
  FrameBits out;
  const bool ext = f.IsExtended();
  push(0, 1);
  if (ext) {
    push(f.id >> 18, 11);
    push(3, 2);
    push(f.id & 0x3FFFFU, 18);
  } else {
    push(f.id, 11);
  }
  uint32_t before = 0;
  if (!f.IsFd()) {
    const bool remote = (f.flags & kFrameRemote) != 0;
    const uint8_t n = f.len > 8 ? 8 : f.len;
    push(remote ? 1 : 0, 1);
    push(0, 2);
    push(n, 4);
    for (uint8_t i = 0; i < n && !remote; ++i) push(f.data[i], 8);
    push(Crc15Can(bits.data(), bits.size()), 15);
    const uint32_t stuff = stuff_bits(bits.size(), false, &before);
    out.nominal = static_cast<uint32_t>(bits.size()) + stuff + 10U + 3U;
    return out;
  }
  const bool brs = (f.flags & kFrameBrs) != 0;
  push(0, 1);
  if (!ext) push(0, 1);
  push(2, 2);  // FDF, res
  push(brs ? 1 : 0, 1);
  const size_t after_brs = bits.size();
  push((f.flags & kFrameEsi) != 0 ? 1 : 0, 1);
  push(kFdDlc[f.len], 4);
  for (uint8_t i = 0; i < f.len; ++i) push(f.data[i], 8);
  const uint32_t stuff = stuff_bits(after_brs - 1, true, &before);
  const uint32_t total =
      static_cast<uint32_t>(bits.size()) + stuff + (f.len <= 16 ? 28U : 33U) + 9U + 3U;
  if (!brs) {
    out.nominal = total;
    return out;
  }
  out.nominal = static_cast<uint32_t>(after_brs) + before + 10U + 3U;
  out.data = total - out.nominal;
  return out;
}

TEST(ExactFrameBits, EqualsTheBitSerialDefinitionOnRandomFrames) {
  // every kind of frame, payloads random and with long runs (the stuffing's hard cases:
  // runs across the header / data and byte boundaries, a stuff bit due after the last bit)
  std::mt19937 rng(2026);
  static const uint8_t kFdLens[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  int compared = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Frame f;
    const bool fd = trial % 2 == 0;
    const bool ext = (trial / 2) % 3 == 0;
    uint8_t flags = ext ? kFrameExtended : 0;
    if (fd) {
      flags |= kFrameFd;
      if (trial % 4 != 2) flags |= kFrameBrs;
      if (trial % 7 == 0) flags |= kFrameEsi;
    } else if (trial % 11 == 1) {
      flags |= kFrameRemote;
    }
    f.flags = flags;
    const uint32_t r = static_cast<uint32_t>(rng());
    f.id = (trial % 5 == 0 ? (r % 2 ? 0x1FFFFFFFU : 0U) : r) & (ext ? 0x1FFFFFFFU : 0x7FFU);
    f.len = fd ? kFdLens[rng() % 16] : static_cast<uint8_t>(rng() % 9);
    for (int i = 0; i < f.len; ++i) {
      const uint32_t kind = rng() % 4;
      f.data[i] = static_cast<uint8_t>(kind == 0 ? 0x00 : kind == 1 ? 0xFF : kind == 2 ? 0xF0 : rng());
    }
    const FrameBits want = ReferenceFrameBits(f);
    const FrameBits got = ExactFrameBits(f);
    ASSERT_EQ(got.nominal, want.nominal) << "trial " << trial << " id " << f.id << " len " << int(f.len);
    ASSERT_EQ(got.data, want.data) << "trial " << trial << " id " << f.id << " len " << int(f.len);
    ++compared;
  }
  EXPECT_EQ(compared, 20000);
}

TEST(DurationNs, ChargesEachPhaseAtItsBitRate) {
  BusProfile fd = DefaultBusProfile();  // 1 M / 5 M
  EXPECT_EQ(DurationNs(FrameBits{34, 113}, fd), 34000U + 22600U);
  EXPECT_EQ(DurationNs(FrameBits{130, 0}, Classic1M()), 130000U);
}

// ---- arbitration and queueing ----

TEST(BusTimingModel, LowestIdentifierWinsWhenTheBusGoesIdle) {
  // GIVEN four frames ready at once WHEN the bus runs THEN they go out by identifier,
  // back to back (each starts when the previous intermission ends)
  BusTimingModel bus(Classic1M());
  bus.Submit(MakeFrame(0x100, 8, 0x55), 0, 1);
  bus.Submit(MakeFrame(0x700, 2, 0x55), 0, 2);
  bus.Submit(MakeFrame(0x040, 2, 0x55), 0, 3);
  bus.Submit(MakeFrame(0x050, 8, 0x55), 0, 4);
  const std::vector<Transmission> tx = bus.AdvanceTo(10000000);
  ASSERT_EQ(tx.size(), 4U);
  EXPECT_EQ(tx[0].frame.id, 0x040U);
  EXPECT_EQ(tx[1].frame.id, 0x050U);
  EXPECT_EQ(tx[2].frame.id, 0x100U);
  EXPECT_EQ(tx[3].frame.id, 0x700U);
  EXPECT_EQ(tx[0].start_ns, 0U);
  for (size_t i = 1; i < tx.size(); ++i) EXPECT_EQ(tx[i].start_ns, tx[i - 1].end_ns);
  // delivery is before the 3-bit intermission
  EXPECT_EQ(tx[0].end_ns - tx[0].delivered_ns, 3000U);
  EXPECT_EQ(tx[0].end_ns, tx[0].bits.nominal * 1000ULL);
  EXPECT_EQ(tx[3].LatencyNs(), tx[3].delivered_ns);
}

TEST(BusTimingModel, AStartedFrameIsNotPreemptedButWinsTheNextArbitration) {
  BusTimingModel bus(Classic1M());
  bus.Submit(MakeFrame(0x300, 8, 0), 0);
  bus.Submit(MakeFrame(0x200, 8, 0), 0);
  EXPECT_TRUE(bus.AdvanceTo(1000).empty());  // 0x200 on the wire
  bus.Submit(MakeFrame(0x010, 1, 0), 5000);  // arrives while 0x200 is being sent
  const auto tx = bus.AdvanceTo(10000000);
  ASSERT_EQ(tx.size(), 3U);
  EXPECT_EQ(tx[0].frame.id, 0x200U);
  EXPECT_EQ(tx[1].frame.id, 0x010U);  // overtakes 0x300, which was waiting longer
  EXPECT_EQ(tx[2].frame.id, 0x300U);
  EXPECT_EQ(tx[1].start_ns, tx[0].end_ns);
}

TEST(BusTimingModel, StandardBeatsExtendedWithTheSameBaseAndDataBeatsRemote) {
  Frame ext = MakeFrame(0x123U << 18, 0, 0, kFrameExtended);
  Frame std_frame = MakeFrame(0x123, 0, 0);
  Frame remote = MakeFrame(0x123, 0, 0, kFrameRemote);
  EXPECT_LT(ArbitrationKey(std_frame), ArbitrationKey(remote));
  EXPECT_LT(ArbitrationKey(remote), ArbitrationKey(ext));
  // a lower base identifier wins whatever the extension
  EXPECT_LT(ArbitrationKey(MakeFrame((0x122U << 18) | 0x3FFFF, 0, 0, kFrameExtended)),
            ArbitrationKey(std_frame));
}

TEST(BusTimingModel, IdleBusStartsAFrameWhenItIsReady) {
  BusTimingModel bus(Classic1M());
  bus.Submit(MakeFrame(0x000, 0, 0), 250000);
  EXPECT_EQ(bus.NextDeliveryNs(), 250000U + 50000U);  // 53 bits - 3 intermission
  const auto tx = bus.AdvanceTo(1000000);
  ASSERT_EQ(tx.size(), 1U);
  EXPECT_EQ(tx[0].start_ns, 250000U);
  EXPECT_EQ(tx[0].LatencyNs(), 50000U);
  EXPECT_EQ(tx[0].frame.t_us, 300U);
}

TEST(BusTimingModel, LoadOfAKnownScheduleIsItsBusyFraction) {
  // one 53-bit frame (53 us at 1 Mbit/s) every 100 us for 1 ms: 53 % in [0, 1 ms)
  BusTimingModel bus(Classic1M());
  for (int k = 0; k < 10; ++k) bus.Submit(MakeFrame(0x000, 0, 0), 100000ULL * k);
  const auto tx = bus.AdvanceTo(2000000);
  ASSERT_EQ(tx.size(), 10U);
  EXPECT_DOUBLE_EQ(bus.LoadInWindow(0, 1000000), 0.53);
  // a window half over a frame counts half of it
  EXPECT_DOUBLE_EQ(bus.LoadInWindow(0, 26500), 1.0);
  EXPECT_DOUBLE_EQ(bus.LoadInWindow(1000000, 2000000), 0.0);
  bus.ForgetBefore(500000);
  EXPECT_DOUBLE_EQ(bus.LoadInWindow(500000, 1000000), 0.53);
}

TEST(BusTimingModel, QueueBuildsUpWhenOfferedMoreThanTheBusCarries) {
  // 3 frames of 130 worst-case bits every 300 us on classic 1 Mbit/s: 130 % offered; the
  // lowest identifier always gets through within one frame time, the highest falls behind
  BusTimingModel bus(Classic1M(), StuffingMode::kWorstCase);
  for (int k = 0; k < 20; ++k) {
    for (uint32_t id : {0x100U, 0x200U, 0x300U}) bus.Submit(MakeFrame(id, 8, 0), 300000ULL * k);
  }
  const auto tx = bus.AdvanceTo(6000000);
  uint64_t worst_low = 0;
  uint64_t worst_high = 0;
  for (const Transmission& t : tx) {
    if (t.frame.id == 0x100) worst_low = std::max(worst_low, t.LatencyNs());
    if (t.frame.id == 0x300) worst_high = std::max(worst_high, t.LatencyNs());
  }
  EXPECT_LE(worst_low, 2 * 130000U);
  EXPECT_GT(worst_high, 1000000U);
  EXPECT_NEAR(bus.LoadInWindow(0, 5000000), 1.0, 1e-9);
}

TEST(ProtocolFrame, CarriesAPayloadAsClassicOrFdFrameAndBack) {
  Payload p;
  ASSERT_EQ(PackSync({42}, &p), PackStatus::kOk);
  const Frame fd = ToFrame(p, DefaultBusProfile());
  EXPECT_EQ(fd.flags, kFrameFd | kFrameBrs);
  EXPECT_EQ(fd.len, 2);
  EXPECT_TRUE(IsProtocolCandidate(fd));
  Sync s;
  ASSERT_EQ(UnpackSync(fd.id, fd.data, fd.len, &s), DecodeStatus::kOk);
  EXPECT_EQ(s.counter, 42);
  const Frame classic = ToFrame(p, Classic1M());
  EXPECT_EQ(classic.flags, 0);
  Frame err = classic;
  err.flags = kFrameError;
  EXPECT_FALSE(IsProtocolCandidate(err));
}

// ---- profiles ----

TEST(BusProfile, ParsesAndRejectsWithTheAllowedRange) {
  BusProfile p;
  std::string error;
  ASSERT_TRUE(ParseBusProfile("fd:1M:5M:1000", &p, &error)) << error;
  EXPECT_TRUE(p.fd);
  EXPECT_EQ(p.data_bitrate_bps, 5000000U);
  ASSERT_TRUE(ParseBusProfile("classic:500k:250", &p, &error)) << error;
  EXPECT_FALSE(p.fd);
  EXPECT_EQ(p.nominal_bitrate_bps, 500000U);
  EXPECT_EQ(p.ControlPeriodUs(), 4000U);
  EXPECT_FALSE(ParseBusProfile("classic:2M", &p, &error));
  EXPECT_NE(error.find("10000..1000000"), std::string::npos) << error;
  EXPECT_FALSE(ParseBusProfile("fd:1M:9M", &p, &error));
  EXPECT_NE(error.find("8000000"), std::string::npos) << error;
  EXPECT_FALSE(ParseBusProfile("fd:1M:5M:300", &p, &error));
  EXPECT_NE(error.find("control rate"), std::string::npos) << error;
  EXPECT_FALSE(ParseBusProfile("flexray", &p, &error));
}

// ---- the budget (docs/protocol.md) ----

TEST(BusBudget, DefaultProfileStaysWithinSeventyPercentWorstCase) {
  // the long-run load (every message at its highest rate, worst-case stuffing) <= 70 %
  const BusBudget budget = ComputeBudget(DefaultBusProfile());
  EXPECT_LE(budget.total_load, kMaxBusLoad) << FormatBudgetMarkdown(budget);
  // every SYNC-driven frame of a period plus the controller's modelled compute time (halemu
  // run --latency-us 200) fits the period: the commands arrive before the next SYNC
  EXPECT_LT(budget.period_busy_us + 200.0, DefaultBusProfile().ControlPeriodUs());
}

TEST(BusBudget, BusiestPeriodAddsTheTimerFramesThatFallIntoIt) {
  // a single 1 ms window is not the long-run average: in the busiest fault-free period the
  // SYNC-driven frames (SYNC 44.6 + 11 eight-byte frames x 56.6 = 667.2 us) share the bus
  // with the controller's timer frames due in that period (at offset 0 of its 20 ms and
  // 100 ms timers: the three telemetry frames 3 x 56.6 and its heartbeat 44.6 = 214.4 us;
  // the joint references, +10 ms, are in another period), one device heartbeat and the
  // e-stop panel's frame (2 x 44.6): 970.8 us, by hand
  const BusBudget budget = ComputeBudget(DefaultBusProfile());
  EXPECT_NEAR(budget.period_busy_us, 667.2, 1e-9);
  EXPECT_NEAR(budget.controller_timer_peak_us, 3 * 56.6 + 44.6, 1e-9);
  EXPECT_EQ(budget.timer_hyperperiod_periods, 100U);  // lcm(20 ms, 100 ms) / 1 ms
  EXPECT_NEAR(budget.peak_period_us, 667.2 + 3 * 56.6 + 3 * 44.6, 1e-9);
  // it still fits one period with worst-case stuffing (its lowest-priority frames may end
  // after the controller's compute time pushed them late: they delay the next SYNC by at
  // most one frame, never the commands, which win arbitration)
  EXPECT_LE(budget.peak_period_us, DefaultBusProfile().ControlPeriodUs());
  EXPECT_GT(budget.peak_period_us / DefaultBusProfile().ControlPeriodUs(), kMaxBusLoad);
}

TEST(BusBudget, TheJointReferencesNeedTheirTimerOffset) {
  // the same protocol with every timer offset 0: TELEMETRY_JOINT_REFS joins the other three
  // telemetry frames and the busiest period is 970.8 + 56.6 = 1027.4 us, over the 1000 us
  // period; the long-run load is the same either way (offsets move frames, not add them)
  const MessageDef* refs = FindMessage(kTelemetryJointRefsId);
  ASSERT_NE(refs, nullptr);
  EXPECT_EQ(refs->cycle_time_us, 20000U);
  EXPECT_EQ(refs->cycle_offset_us, 10000U);
  std::vector<MessageDef> no_offsets(kMessages, kMessages + kMessageCount);
  for (MessageDef& m : no_offsets) m.cycle_offset_us = 0;
  const BusBudget with = ComputeBudget(DefaultBusProfile());
  const BusBudget without =
      ComputeBudget(DefaultBusProfile(), no_offsets.data(), no_offsets.size());
  EXPECT_NEAR(without.controller_timer_peak_us, 4 * 56.6 + 44.6, 1e-9);
  EXPECT_NEAR(without.peak_period_us, 1027.4, 1e-9);
  EXPECT_GT(without.peak_period_us, DefaultBusProfile().ControlPeriodUs());
  EXPECT_LE(with.peak_period_us, DefaultBusProfile().ControlPeriodUs());
  EXPECT_DOUBLE_EQ(with.total_load, without.total_load);
  // what the fourth telemetry frame costs in the long run: 50 Hz x 56.6 us = 0.283 %
  std::vector<MessageDef> three;
  for (size_t i = 0; i < kMessageCount; ++i) {
    if (kMessages[i].id != kTelemetryJointRefsId) three.push_back(kMessages[i]);
  }
  const BusBudget before = ComputeBudget(DefaultBusProfile(), three.data(), three.size());
  EXPECT_NEAR(with.total_load - before.total_load, 50 * 56.6e-6, 1e-12);
  EXPECT_NEAR(before.peak_period_us, with.peak_period_us, 1e-9);
}

TEST(BusBudget, ControllerTimerOffsetsPlaceFramesInTheFirstPeriodAtOrAfterTheirDueTime) {
  // a made-up controller with four timers at 1 kHz (hand calculation, 8-byte frames 56.6 us,
  // 2-byte 44.6 us): A 20 ms +0, B 20 ms +10 ms, C 100 ms +0 (2 bytes), D 30 ms +offset.
  // Periods (1 ms) of the common 300 ms cycle: A in 0, 20, 40 ..; B in 10, 30, ..; C in 0,
  // 100, 200; D in ceil(offset / 1 ms) + 30 n.
  const MessageDef& model = *FindMessage(kTelemetryStateId);
  auto timer = [&](uint32_t id, uint8_t dlc, uint32_t cycle_us, uint32_t offset_us) {
    MessageDef m = model;
    m.id = id;
    m.dlc = dlc;
    m.cycle_time_us = cycle_us;
    m.cycle_offset_us = offset_us;
    return m;
  };
  auto peak = [&](uint32_t d_offset_us) {
    const MessageDef table[] = {timer(0x600, 8, 20000, 0), timer(0x601, 8, 20000, 10000),
                                timer(0x602, 2, 100000, 0), timer(0x603, 8, 30000, d_offset_us)};
    const BusBudget b = ComputeBudget(DefaultBusProfile(), table, 4);
    EXPECT_EQ(b.timer_hyperperiod_periods, 300U);
    EXPECT_DOUBLE_EQ(b.period_busy_us, 0.0);  // nothing SYNC-driven, no device frames
    EXPECT_DOUBLE_EQ(b.peak_period_us, b.controller_timer_peak_us);
    return b.controller_timer_peak_us;
  };
  // D at +0 joins A and C in period 0
  EXPECT_NEAR(peak(0), 56.6 + 44.6 + 56.6, 1e-9);
  // D at +1.5 ms goes out in period 2, 32, 62 ..: never with A (even multiples of 10 ..
  // 2 + 30 n is never 0 mod 20) nor B (never 10 mod 20): the busiest is A + C
  EXPECT_NEAR(peak(1500), 56.6 + 44.6, 1e-9);
  // D at +9.5 ms is due inside period 9 and goes out in period 10 + 30 n: in period 10 with
  // B, and in period 100 with A and C (had it gone out in period 9 + 30 n, odd periods, it
  // would never meet A, B or C, all in even ones)
  EXPECT_NEAR(peak(9500), 56.6 + 44.6 + 56.6, 1e-9);
}

TEST(BusBudget, RowsFollowTheHandFormula) {
  // a power unit frame: 8 bytes FD+BRS, worst case 34 nominal + 113 data bits
  // = 34 us + 22.6 us = 56.6 us, 1000 times a second: 5.66 %
  const BusBudget budget = ComputeBudget(DefaultBusProfile());
  bool found = false;
  for (const BudgetRow& row : budget.rows) {
    if (row.message->id != PowerUnitStatusId(3)) continue;
    found = true;
    EXPECT_EQ(row.bits.nominal, 34U);
    EXPECT_EQ(row.bits.data, 113U);
    EXPECT_DOUBLE_EQ(row.frame_us, 56.6);
    EXPECT_NEAR(row.load, 0.0566, 1e-12);
  }
  EXPECT_TRUE(found);
  double sum = 0;
  for (const BudgetRow& row : budget.rows) sum += row.load;
  EXPECT_DOUBLE_EQ(sum, budget.total_load);
  EXPECT_EQ(budget.rows.size(), kMessageCount);
}

TEST(BusBudget, ClassicCanCannotCarryTheProtocolAtOneKilohertz) {
  // why the default is CAN FD: 12 classic frames per millisecond alone exceed 100 %
  BusProfile classic = Classic1M();
  EXPECT_GT(ComputeBudget(classic).cycle_load, 1.0);
  classic.control_rate_hz = 250;
  EXPECT_LE(ComputeBudget(classic).total_load, kMaxBusLoad);
}

TEST(BusBudget, DocumentedTableMatchesTheCodec) {
  // docs/protocol.md embeds halemu-bus-budget's output between markers: it must be current
  std::ifstream in(std::string(HALEMU_SOURCE_DIR) + "/docs/protocol.md");
  ASSERT_TRUE(in.good()) << "cannot read docs/protocol.md";
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  for (const char* spec : {"default", "classic:1M:250"}) {
    BusProfile profile;
    std::string error;
    ASSERT_TRUE(ParseBusProfile(spec, &profile, &error)) << error;
    const std::string open = std::string("<!-- budget:") + spec;
    const std::string close = std::string("<!-- /budget:") + spec + " -->";
    const size_t begin = doc.find(open);
    const size_t end = doc.find(close);
    ASSERT_NE(begin, std::string::npos) << open;
    ASSERT_NE(end, std::string::npos) << close;
    const size_t body = doc.find("-->\n", begin) + 4;
    EXPECT_EQ(doc.substr(body, end - body), FormatBudgetMarkdown(ComputeBudget(profile)))
        << "docs/protocol.md budget table for " << spec
        << " is stale: paste build/bridge/timing/halemu-bus-budget " << spec;
  }
}

}  // namespace
}  // namespace halemu::bridge
