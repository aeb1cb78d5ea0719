// SPDX-License-Identifier: MIT
#include "halemu/bridge/protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <set>
#include <vector>

namespace halemu::bridge {
namespace {

// ---- the table itself ----

TEST(ProtocolTable, IsSortedWithUniqueStandardIdentifiers) {
  for (size_t i = 0; i < kMessageCount; ++i) {
    EXPECT_LE(kMessages[i].id, 0x7FFU) << kMessages[i].name;
    if (i > 0) {
      EXPECT_LT(kMessages[i - 1].id, kMessages[i].id) << kMessages[i].name;
    }
    EXPECT_EQ(FindMessage(kMessages[i].id), &kMessages[i]);
  }
  EXPECT_EQ(FindMessage(0x7FF), nullptr);
  EXPECT_EQ(FindMessage(0x100 | 0x80000000U), nullptr);
}

TEST(ProtocolTable, SignalsFitTheirFrameAndDoNotOverlap) {
  for (size_t m = 0; m < kMessageCount; ++m) {
    const MessageDef& def = kMessages[m];
    ASSERT_LE(def.dlc, 8) << def.name;
    std::vector<bool> used(64, false);
    for (uint8_t i = 0; i < def.signal_count; ++i) {
      const SignalDef& sig = def.signals[i];
      ASSERT_GE(sig.length, 1) << def.name << "." << sig.name;
      ASSERT_LE(sig.start_bit + sig.length, def.dlc * 8) << def.name << "." << sig.name;
      for (int b = sig.start_bit; b < sig.start_bit + sig.length; ++b) {
        EXPECT_FALSE(used[b]) << def.name << "." << sig.name << " overlaps at bit " << b;
        used[b] = true;
      }
    }
  }
}

TEST(ProtocolTable, RangesAreRepresentableInTheRawField) {
  for (size_t m = 0; m < kMessageCount; ++m) {
    for (uint8_t i = 0; i < kMessages[m].signal_count; ++i) {
      const SignalDef& sig = kMessages[m].signals[i];
      const double n = std::ldexp(1.0, sig.length);
      const double raw_min = sig.is_signed ? -n / 2 : 0.0;
      const double raw_max = sig.is_signed ? n / 2 - 1 : n - 1;
      const double lo = (static_cast<double>(sig.minimum) - sig.offset) / sig.factor;
      const double hi = (static_cast<double>(sig.maximum) - sig.offset) / sig.factor;
      // half a count, plus the float rounding of a 32-bit maximum (2^32 - 1 -> 2^32)
      const double slack = 0.5 + std::abs(hi) * 0x1p-24;
      EXPECT_GE(lo, raw_min - slack) << kMessages[m].name << "." << sig.name;
      EXPECT_LE(hi, raw_max + slack) << kMessages[m].name << "." << sig.name;
    }
  }
}

TEST(ProtocolTable, SafetyFramesCarryCrcAndCounterUpFront) {
  // every message a device or the controller acts on is E2E protected; telemetry is display-only
  for (size_t m = 0; m < kMessageCount; ++m) {
    const MessageDef& def = kMessages[m];
    const bool display_only = def.receivers == NodeBit(Node::kMonitor);
    EXPECT_EQ(def.e2e, !display_only) << def.name;
    if (!def.e2e) continue;
    EXPECT_STREQ(def.signals[0].name, "E2E_CRC");
    EXPECT_EQ(def.signals[0].start_bit, 0);
    EXPECT_EQ(def.signals[0].length, 8);
    EXPECT_EQ(def.signals[1].start_bit, 8);
    EXPECT_EQ(def.signals[1].length, def.kind == MessageKind::kSync ? 8 : 4) << def.name;
  }
}

TEST(ProtocolTable, DataIdsAreUnique) {
  std::set<uint16_t> ids;
  for (size_t m = 0; m < kMessageCount; ++m) {
    if (kMessages[m].e2e) {
      EXPECT_TRUE(ids.insert(kMessages[m].e2e_data_id).second);
    }
  }
}

// ---- CRC ----

TEST(Crc8SaeJ1850, MatchesTheCatalogueCheckValue) {
  // CRC-8/SAE-J1850 check value from the CRC catalogue (reveng): "123456789" -> 0x4B
  const char* text = "123456789";
  EXPECT_EQ(Crc8SaeJ1850(reinterpret_cast<const uint8_t*>(text), 9), 0x4B);
  // and of nothing: init 0xFF xor 0xFF
  EXPECT_EQ(Crc8SaeJ1850(nullptr, 0), 0x00);
}

// ---- pack: exact bits ----

TEST(PackPowerUnitStatus, PutsEachFieldAtItsDbcBitsLittleEndian) {
  // GIVEN known values WHEN packed THEN each field's raw bits sit where the DBC says
  PowerUnitStatus pu;
  pu.enabled = true;
  pu.pot_counts = 0xABC;
  pu.fault_code = 0x5A;
  pu.current_A = -1.5F;            // raw -150
  pu.torque_estimate_Nm = 12.34F;  // raw 1234
  pu.alive_counter = 9;
  Payload p;
  ASSERT_EQ(PackPowerUnitStatus(1, pu, &p), PackStatus::kOk);
  EXPECT_EQ(p.id, 0x101U);
  EXPECT_EQ(p.dlc, 8);
  uint64_t w = 0;
  for (int i = 7; i >= 0; --i) w = (w << 8) | p.data[i];
  EXPECT_EQ((w >> 8) & 0xF, 9U);
  EXPECT_EQ((w >> 12) & 0x1, 1U);
  EXPECT_EQ((w >> 13) & 0xFFF, 0xABCU);
  EXPECT_EQ((w >> 25) & 0xFF, 0x5AU);
  EXPECT_EQ((w >> 33) & 0xFFFF, static_cast<uint64_t>(65536 - 150));
  EXPECT_EQ((w >> 49) & 0x7FFF, 1234U);
  // CRC by hand: data ID 0x4101 (low, high), then bytes 1..7
  uint8_t buf[9] = {0x01, 0x41};
  std::memcpy(buf + 2, p.data + 1, 7);
  EXPECT_EQ(p.data[0], Crc8SaeJ1850(buf, 9));
}

TEST(PackTorqueCommand, SaturatesOutOfRangeTorqueAndSaysSo) {
  TorqueCommand cmd;
  cmd.torque_Nm[0] = 150.0F;
  cmd.torque_Nm[1] = -3.0F;
  cmd.enable[1] = true;
  Payload p;
  EXPECT_EQ(PackTorqueCommand(0, cmd, &p), PackStatus::kClamped);
  TorqueCommand back;
  int side = -1;
  ASSERT_EQ(UnpackTorqueCommand(p.id, p.data, p.dlc, &back, &side), DecodeStatus::kOk);
  EXPECT_EQ(side, 0);
  EXPECT_FLOAT_EQ(back.torque_Nm[0], 100.0F);
  EXPECT_NEAR(back.torque_Nm[1], -3.0F, 0.005F);
  EXPECT_FALSE(back.enable[0]);
  EXPECT_TRUE(back.enable[1]);
}

TEST(PackTorqueCommand, RefusesNonFiniteValuesWithAnEmptyPayload) {
  TorqueCommand cmd;
  cmd.torque_Nm[2] = std::nanf("");
  Payload p;
  EXPECT_EQ(PackTorqueCommand(1, cmd, &p), PackStatus::kNonFinite);
  EXPECT_EQ(p.dlc, 0);
  cmd.torque_Nm[2] = INFINITY;
  EXPECT_EQ(PackTorqueCommand(1, cmd, &p), PackStatus::kNonFinite);
}

TEST(Pack, RejectsInstancesOutsideTheBus) {
  Payload p;
  EXPECT_EQ(PackPowerUnitStatus(6, {}, &p), PackStatus::kBadIndex);
  EXPECT_EQ(p.dlc, 0);
  EXPECT_EQ(PackShoeFrf(2, {}, &p), PackStatus::kBadIndex);
  EXPECT_EQ(PackTorqueCommand(-1, {}, &p), PackStatus::kBadIndex);
  EXPECT_EQ(PackNodeEmergency(Node::kController, {}, &p), PackStatus::kBadIndex);
  EXPECT_EQ(PackHeartbeat(Node::kMonitor, {}, &p), PackStatus::kBadIndex);
}

// ---- round trips within half a count ----

TEST(RoundTrip, EveryMessageReturnsItsValuesWithinHalfACount) {
  Payload p;
  // power units
  for (int u = 0; u < kPowerUnitCount; ++u) {
    PowerUnitStatus in{static_cast<uint16_t>(100 * u + 7),
                       -12.345F + static_cast<float>(u),
                       33.333F - static_cast<float>(u),
                       u % 2 == 0,
                       static_cast<uint8_t>(u),
                       static_cast<uint8_t>(u + 3)};
    ASSERT_EQ(PackPowerUnitStatus(u, in, &p), PackStatus::kOk);
    PowerUnitStatus out;
    int index = -1;
    ASSERT_EQ(UnpackPowerUnitStatus(p.id, p.data, p.dlc, &out, &index), DecodeStatus::kOk);
    EXPECT_EQ(index, u);
    EXPECT_EQ(out.pot_counts, in.pot_counts);
    EXPECT_NEAR(out.current_A, in.current_A, 0.005F);
    EXPECT_NEAR(out.torque_estimate_Nm, in.torque_estimate_Nm, 0.005F);
    EXPECT_EQ(out.enabled, in.enabled);
    EXPECT_EQ(out.fault_code, in.fault_code);
    EXPECT_EQ(out.alive_counter, in.alive_counter);
  }
  // shoes
  for (int s = 0; s < kShoeCount; ++s) {
    ShoeFrf in{{12.3F, 456.7F, 1000.0F}, 71.26F, 3, 15};
    ASSERT_EQ(PackShoeFrf(s, in, &p), PackStatus::kOk);
    ShoeFrf out;
    int side = -1;
    ASSERT_EQ(UnpackShoeFrf(p.id, p.data, p.dlc, &out, &side), DecodeStatus::kOk);
    EXPECT_EQ(side, s);
    for (int pad = 0; pad < kPadsPerShoe; ++pad) EXPECT_NEAR(out.frf_N[pad], in.frf_N[pad], 0.25F);
    EXPECT_NEAR(out.airbag_kg, in.airbag_kg, 0.05F);
    EXPECT_EQ(out.fault_code, 3);
  }
  // accelerometer: trunk pitched 30 deg forward at rest
  const float g = 9.81F;
  Accelerometer acc{{-g * 0.5F, 0.01F, g * 0.8660254F}, 2, 4};
  ASSERT_EQ(PackAccelerometer(acc, &p), PackStatus::kOk);
  Accelerometer acc_out;
  ASSERT_EQ(UnpackAccelerometer(p.id, p.data, p.dlc, &acc_out), DecodeStatus::kOk);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(acc_out.specific_force_mps2[a], acc.specific_force_mps2[a], 0.000625F);
  }
  EXPECT_EQ(acc_out.fault_code, 2);
  // SYNC
  Sync sync{201};
  ASSERT_EQ(PackSync(sync, &p), PackStatus::kOk);
  Sync sync_out;
  ASSERT_EQ(UnpackSync(p.id, p.data, p.dlc, &sync_out), DecodeStatus::kOk);
  EXPECT_EQ(sync_out.counter, 201);
  // e-stop, emergencies, heartbeat
  ASSERT_EQ(PackEstop({true, false, 5}, &p), PackStatus::kOk);
  EstopStatus estop;
  ASSERT_EQ(UnpackEstop(p.id, p.data, p.dlc, &estop), DecodeStatus::kOk);
  EXPECT_TRUE(estop.pressed);
  EXPECT_FALSE(estop.restart_request);
  ASSERT_EQ(PackNodeEmergency(Node::kShoeR, {true, 0x42, 1}, &p), PackStatus::kOk);
  EXPECT_EQ(p.id, 0x028U);
  NodeEmergency emcy;
  Node node = Node::kController;
  ASSERT_EQ(UnpackNodeEmergency(p.id, p.data, p.dlc, &emcy, &node), DecodeStatus::kOk);
  EXPECT_EQ(node, Node::kShoeR);
  EXPECT_EQ(emcy.fault_code, 0x42);
  ASSERT_EQ(PackControllerEmergency({0x80000001U, 2}, &p), PackStatus::kOk);
  ControllerEmergency cemcy;
  ASSERT_EQ(UnpackControllerEmergency(p.id, p.data, p.dlc, &cemcy), DecodeStatus::kOk);
  EXPECT_EQ(cemcy.fault_bits, 0x80000001U);
  ASSERT_EQ(PackHeartbeat(Node::kAccel, {NodeState::kOperational, 7}, &p), PackStatus::kOk);
  Heartbeat hb;
  ASSERT_EQ(UnpackHeartbeat(p.id, p.data, p.dlc, &hb, &node), DecodeStatus::kOk);
  EXPECT_EQ(node, Node::kAccel);
  EXPECT_EQ(hb.state, NodeState::kOperational);
  // telemetry
  ASSERT_EQ(PackTelemetryState({2, 1, 0xDEADBEEFU, 0.1234F, 56.7F}, &p), PackStatus::kOk);
  TelemetryState ts;
  ASSERT_EQ(UnpackTelemetryState(p.id, p.data, p.dlc, &ts), DecodeStatus::kOk);
  EXPECT_EQ(ts.phase, 2);
  EXPECT_EQ(ts.reaction, 1);
  EXPECT_EQ(ts.fault_bits, 0xDEADBEEFU);
  EXPECT_NEAR(ts.cop_x_m, 0.1234F, 0.00025F);
  EXPECT_NEAR(ts.cop_pct, 56.7F, 0.05F);
  ASSERT_EQ(PackTelemetryJointsLeft({{1.5708F, -0.01F, 0.2F}, 0.35F}, &p), PackStatus::kOk);
  TelemetryJointsLeft tl;
  ASSERT_EQ(UnpackTelemetryJointsLeft(p.id, p.data, p.dlc, &tl), DecodeStatus::kOk);
  EXPECT_NEAR(tl.joint_angle_rad[0], 1.5708F, 0.0005F);
  EXPECT_NEAR(tl.trunk_angle_rad, 0.35F, 0.0005F);
  ASSERT_EQ(PackTelemetryJointsRight({{0.1F, 1.6F, -0.2F}, 0.15F}, &p), PackStatus::kOk);
  TelemetryJointsRight tr;
  ASSERT_EQ(UnpackTelemetryJointsRight(p.id, p.data, p.dlc, &tr), DecodeStatus::kOk);
  EXPECT_NEAR(tr.joint_angle_rad[1], 1.6F, 0.0005F);
  EXPECT_NEAR(tr.cop_ref_x_m, 0.15F, 0.00005F);
  // the joint references: both legs, one ankle without a reference
  TelemetryJointRefs refs;
  const float want[6] = {1.4021F, 1.7177F, -0.2139F, -0.3F, 0.0501F, 0.3F};
  for (int i = 0; i < 6; ++i) refs.ref_rad[i] = want[i];
  refs.ankle_valid[0] = true;
  refs.ankle_valid[1] = false;
  ASSERT_EQ(PackTelemetryJointRefs(refs, &p), PackStatus::kOk);
  EXPECT_EQ(p.id, 0x603U);
  EXPECT_EQ(p.dlc, 8);
  TelemetryJointRefs back;
  ASSERT_EQ(UnpackTelemetryJointRefs(p.id, p.data, p.dlc, &back), DecodeStatus::kOk);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(back.ref_rad[i], want[i], 0.001F + 1e-6F) << i;
  EXPECT_TRUE(back.ankle_valid[0]);
  EXPECT_FALSE(back.ankle_valid[1]);
  EXPECT_TRUE(std::isnan(back.ref_rad[5]));
}

TEST(PackTelemetryJointRefs, PutsEachReferenceAtItsDbcBitsWithTheOffset) {
  // hip / knee: raw = (ref + 1 rad) / 2 mrad, 11 bits unsigned; ankle: ref / 2 mrad, 9 bits
  // two's complement; hand-computed raw values
  TelemetryJointRefs refs;
  refs.ref_rad[0] = 1.5F;    // hip_l   raw 1250
  refs.ref_rad[1] = -1.0F;   // knee_l  raw 0 (the lowest)
  refs.ref_rad[2] = -0.1F;   // ankle_l raw -50 = 512 - 50 = 462
  refs.ref_rad[3] = 3.094F;  // hip_r   raw 2047 (the highest)
  refs.ref_rad[4] = 0.0F;    // knee_r  raw 500
  refs.ref_rad[5] = 0.51F;   // ankle_r raw 255
  refs.ankle_valid[0] = true;
  refs.ankle_valid[1] = true;
  Payload p;
  ASSERT_EQ(PackTelemetryJointRefs(refs, &p), PackStatus::kOk);
  uint64_t w = 0;
  for (int i = 7; i >= 0; --i) w = (w << 8) | p.data[i];
  EXPECT_EQ(w & 0x7FF, 1250U);
  EXPECT_EQ((w >> 11) & 0x7FF, 0U);
  EXPECT_EQ((w >> 22) & 0x1FF, 462U);
  EXPECT_EQ((w >> 31) & 1, 1U);
  EXPECT_EQ((w >> 32) & 0x7FF, 2047U);
  EXPECT_EQ((w >> 43) & 0x7FF, 500U);
  EXPECT_EQ((w >> 54) & 0x1FF, 255U);
  EXPECT_EQ((w >> 63) & 1, 1U);
  // beyond the range: saturated and said so; an invalid ankle's NaN is not looked at
  refs.ref_rad[4] = 3.5F;
  refs.ref_rad[5] = std::nanf("");
  refs.ankle_valid[1] = false;
  ASSERT_EQ(PackTelemetryJointRefs(refs, &p), PackStatus::kClamped);
  w = 0;
  for (int i = 7; i >= 0; --i) w = (w << 8) | p.data[i];
  EXPECT_EQ((w >> 43) & 0x7FF, 2047U);
  EXPECT_EQ((w >> 54) & 0x1FF, 0U);
  EXPECT_EQ((w >> 63) & 1, 0U);
  // a NaN hip or knee packs nothing
  refs.ref_rad[0] = std::nanf("");
  EXPECT_EQ(PackTelemetryJointRefs(refs, &p), PackStatus::kNonFinite);
  EXPECT_EQ(p.dlc, 0);
}

TEST(ProtocolTable, TimerOffsetsLieInsideTheirCycle) {
  // an offset is a phase within the cycle; only timer messages have one
  for (size_t m = 0; m < kMessageCount; ++m) {
    const MessageDef& def = kMessages[m];
    if (def.cycle_time_us == 0) {
      EXPECT_EQ(def.cycle_offset_us, 0U) << def.name;
    } else {
      EXPECT_LT(def.cycle_offset_us, def.cycle_time_us) << def.name;
    }
  }
  EXPECT_EQ(FindMessage(kTelemetryJointRefsId)->cycle_offset_us, 10000U);
}

// ---- unpack rejects ----

TEST(Unpack, RejectsEveryWrongLengthWithoutReadingBeyondIt) {
  // each wrong length gets a heap buffer of exactly that length: ASan flags any over-read
  Payload p;
  ASSERT_EQ(PackPowerUnitStatus(0, {}, &p), PackStatus::kOk);
  for (int dlc = 0; dlc <= 64; ++dlc) {
    if (dlc == 8) continue;
    std::unique_ptr<uint8_t[]> buf(new uint8_t[dlc > 0 ? dlc : 1]);
    std::memcpy(buf.get(), p.data, dlc < 8 ? dlc : 8);
    PowerUnitStatus out;
    EXPECT_EQ(UnpackPowerUnitStatus(p.id, buf.get(), static_cast<uint8_t>(dlc), &out, nullptr),
              DecodeStatus::kWrongDlc)
        << "dlc " << dlc;
  }
  PowerUnitStatus out;
  EXPECT_EQ(UnpackPowerUnitStatus(p.id, nullptr, 8, &out, nullptr), DecodeStatus::kWrongDlc);
}

TEST(Unpack, RejectsUnknownIdentifiersAndOtherLayouts) {
  Payload p;
  ASSERT_EQ(PackPowerUnitStatus(0, {}, &p), PackStatus::kOk);
  PowerUnitStatus out;
  EXPECT_EQ(UnpackPowerUnitStatus(0x106, p.data, 8, &out, nullptr), DecodeStatus::kUnknownId);
  EXPECT_EQ(UnpackPowerUnitStatus(0x100 | 0x80000000U, p.data, 8, &out, nullptr),
            DecodeStatus::kUnknownId);
  // a shoe identifier is not a power unit frame, whatever its payload
  EXPECT_EQ(UnpackPowerUnitStatus(ShoeFrfId(0), p.data, 8, &out, nullptr),
            DecodeStatus::kUnknownId);
  EXPECT_EQ(CheckFrame(0x7FF, p.data, 8, nullptr), DecodeStatus::kUnknownId);
}

TEST(Unpack, DetectsEverySingleBitFlipInEveryProtectedMessage) {
  // B5: payload corrupted behind a valid CAN CRC. A CRC-8 detects all single-bit errors.
  for (size_t m = 0; m < kMessageCount; ++m) {
    const MessageDef& def = kMessages[m];
    if (!def.e2e) continue;
    uint8_t data[8] = {};
    data[0] = E2eCrc(def, data);
    ASSERT_NE(CheckFrame(def.id, data, def.dlc, nullptr), DecodeStatus::kE2eFailed) << def.name;
    for (int bit = 0; bit < def.dlc * 8; ++bit) {
      uint8_t bad[8];
      std::memcpy(bad, data, 8);
      bad[bit / 8] = static_cast<uint8_t>(bad[bit / 8] ^ (1U << (bit % 8)));
      EXPECT_EQ(CheckFrame(def.id, bad, def.dlc, nullptr), DecodeStatus::kE2eFailed)
          << def.name << " bit " << bit;
    }
  }
}

TEST(Unpack, DetectsAtLeast99PercentOfRandomMultiBitCorruptions) {
  // B5 requires >= 99 % of multi-bit errors; an 8-bit CRC misses about 1 in 256 random ones
  std::mt19937 rng(2024);
  int detected = 0;
  constexpr int kTrials = 20000;
  for (int trial = 0; trial < kTrials; ++trial) {
    PowerUnitStatus pu;
    pu.pot_counts = static_cast<uint16_t>(rng() % 4096);
    pu.alive_counter = static_cast<uint8_t>(trial);
    Payload p;
    ASSERT_EQ(PackPowerUnitStatus(trial % 6, pu, &p), PackStatus::kOk);
    // flip 2..8 distinct random bits
    const int flips = 2 + static_cast<int>(rng() % 7);
    std::set<int> bits;
    while (static_cast<int>(bits.size()) < flips) bits.insert(static_cast<int>(rng() % 64));
    for (int b : bits) p.data[b / 8] = static_cast<uint8_t>(p.data[b / 8] ^ (1U << (b % 8)));
    if (CheckFrame(p.id, p.data, p.dlc, nullptr) == DecodeStatus::kE2eFailed) ++detected;
  }
  EXPECT_GE(detected, kTrials * 99 / 100);
}

TEST(Unpack, DetectsMasqueradeUnderAnotherNodesIdentifier) {
  // B6: knee-left frame replayed under the hip-left identifier: same layout, other data ID
  Payload p;
  ASSERT_EQ(PackPowerUnitStatus(1, {}, &p), PackStatus::kOk);
  PowerUnitStatus out;
  EXPECT_EQ(UnpackPowerUnitStatus(PowerUnitStatusId(0), p.data, p.dlc, &out, nullptr),
            DecodeStatus::kE2eFailed);
}

TEST(Unpack, RejectsRawValuesOutsideTheDbcRange) {
  // an FRF raw value of 2047 counts is 1023.5 N: beyond the 1000 N the sensor can read
  const MessageDef* def = FindMessage(ShoeFrfId(0));
  ASSERT_NE(def, nullptr);
  uint8_t data[8] = {};
  InsertRaw(data, def->signals[2], 2047);
  data[0] = E2eCrc(*def, data);
  ShoeFrf out;
  EXPECT_EQ(UnpackShoeFrf(def->id, data, 8, &out, nullptr), DecodeStatus::kOutOfRange);
  EXPECT_FLOAT_EQ(out.frf_N[0], 1023.5F);
  // a heartbeat state beyond kFault
  const MessageDef* hb = FindMessage(HeartbeatId(Node::kPuHipL));
  uint8_t hbdata[2] = {};
  InsertRaw(hbdata, hb->signals[2], 9);
  hbdata[0] = E2eCrc(*hb, hbdata);
  Heartbeat hbout;
  EXPECT_EQ(UnpackHeartbeat(hb->id, hbdata, 2, &hbout, nullptr), DecodeStatus::kOutOfRange);
}

// ---- alive counters ----

TEST(CounterTracker, AcceptsConsecutiveFramesAcrossTheWrap) {
  CounterTracker t;
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(CheckCounter(&t, static_cast<uint8_t>(i % 16), 16), DecodeStatus::kOk) << i;
  }
}

TEST(CounterTracker, RejectsDuplicatesReorderingAndLongGaps) {
  CounterTracker t;  // max_step 3: two lost frames tolerated
  ASSERT_EQ(CheckCounter(&t, 14, 16), DecodeStatus::kOk);
  EXPECT_EQ(CheckCounter(&t, 14, 16), DecodeStatus::kCounterRepeated);  // duplicate
  EXPECT_EQ(CheckCounter(&t, 1, 16), DecodeStatus::kOk);                // 15, 0 lost
  EXPECT_EQ(CheckCounter(&t, 0, 16), DecodeStatus::kCounterJump);       // reordered: 15 back
  EXPECT_EQ(CheckCounter(&t, 1, 16), DecodeStatus::kOk);                // resynchronised
  EXPECT_EQ(CheckCounter(&t, 6, 16), DecodeStatus::kCounterJump);       // 4 lost
  EXPECT_EQ(CheckCounter(&t, 7, 16), DecodeStatus::kOk);
}

TEST(CounterTracker, UnpackChecksTheCounterOnlyOnOtherwiseValidFrames) {
  CounterTracker t;
  Payload p;
  PowerUnitStatus pu;
  PowerUnitStatus out;
  pu.alive_counter = 4;
  ASSERT_EQ(PackPowerUnitStatus(2, pu, &p), PackStatus::kOk);
  EXPECT_EQ(UnpackPowerUnitStatus(p.id, p.data, p.dlc, &out, nullptr, &t), DecodeStatus::kOk);
  EXPECT_EQ(UnpackPowerUnitStatus(p.id, p.data, p.dlc, &out, nullptr, &t),
            DecodeStatus::kCounterRepeated);
  // a corrupted frame with the next counter does not advance the tracker
  pu.alive_counter = 5;
  ASSERT_EQ(PackPowerUnitStatus(2, pu, &p), PackStatus::kOk);
  uint8_t bad[8];
  std::memcpy(bad, p.data, 8);
  bad[3] ^= 0x10;
  EXPECT_EQ(UnpackPowerUnitStatus(p.id, bad, 8, &out, nullptr, &t), DecodeStatus::kE2eFailed);
  EXPECT_EQ(UnpackPowerUnitStatus(p.id, p.data, p.dlc, &out, nullptr, &t), DecodeStatus::kOk);
  // SYNC counts modulo 256
  CounterTracker st;
  ASSERT_EQ(PackSync({255}, &p), PackStatus::kOk);
  Sync s;
  EXPECT_EQ(UnpackSync(p.id, p.data, p.dlc, &s, &st), DecodeStatus::kOk);
  ASSERT_EQ(PackSync({0}, &p), PackStatus::kOk);
  EXPECT_EQ(UnpackSync(p.id, p.data, p.dlc, &s, &st), DecodeStatus::kOk);
  ASSERT_EQ(PackSync({16}, &p), PackStatus::kOk);
  EXPECT_EQ(UnpackSync(p.id, p.data, p.dlc, &s, &st), DecodeStatus::kCounterJump);
}

}  // namespace
}  // namespace halemu::bridge
