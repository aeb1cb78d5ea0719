// SPDX-License-Identifier: MIT
// The bus fault stage (B1-B9): each rule changes exactly the frames of its identifier, the
// way the receiver's codec then sees them (E2E, DLC, counter), ISO 11898-1 confinement
// counts, and the seed reproduces every random choice.
#include "halemu/bridge/bus_faults.hpp"

#include <gtest/gtest.h>

#include <bitset>
#include <cstring>

#include "halemu/bridge/protocol.hpp"

namespace halemu::bridge {
namespace {

/// The status frame of power unit 1 (knee_l) with alive counter `alive`.
Frame KneeStatus(uint8_t alive, uint16_t pot = 3000) {
  PowerUnitStatus s;
  s.pot_counts = pot;
  s.alive_counter = static_cast<uint8_t>(alive & 0x0F);
  Payload p;
  EXPECT_EQ(PackPowerUnitStatus(1, s, &p), PackStatus::kOk);
  Frame f;
  f.id = p.id;
  f.flags = kFrameFd | kFrameBrs;
  f.len = p.dlc;
  for (int i = 0; i < p.dlc; ++i) f.data[i] = p.data[i];
  return f;
}

Frame Other() {
  Frame f = KneeStatus(0);
  f.id = kPowerUnitStatusBaseId + 4;  // knee_r: never matched below
  return f;
}

std::vector<Frame> Offer(BusFaultStage& s, const Frame& f, uint64_t t_us = 0) {
  std::vector<Frame> out;
  s.Offer(f, t_us, &out);
  return out;
}

DecodeStatus Decode(const Frame& f, CounterTracker* tracker = nullptr) {
  PowerUnitStatus s;
  int index = 0;
  return UnpackPowerUnitStatus(f.id, f.data, f.len, &s, &index, tracker);
}

BusFaultRule Rule(BusFaultKind kind) {
  BusFaultRule r;
  r.kind = kind;
  r.match_id = kPowerUnitStatusBaseId + 1;
  return r;
}

TEST(BusFaults, InactiveRulesAndOtherIdentifiersPassUnchanged) {
  BusFaultStage s(1);
  const int r = s.AddRule(Rule(BusFaultKind::kDrop));
  // GIVEN an inactive drop rule: the frame passes; WHEN active: only its id is lost
  ASSERT_EQ(Offer(s, KneeStatus(0)).size(), 1U);
  s.SetActive(r, true, 0);
  EXPECT_TRUE(Offer(s, KneeStatus(1)).empty());
  const auto other = Offer(s, Other());
  ASSERT_EQ(other.size(), 1U);
  EXPECT_EQ(std::memcmp(other[0].data, Other().data, other[0].len), 0);
}

TEST(BusFaults, DropLosesExactlyCountFramesFromEachActivation) {
  BusFaultStage s(1);
  BusFaultRule rule = Rule(BusFaultKind::kDrop);
  rule.count = 3;
  const int r = s.AddRule(rule);
  s.SetActive(r, true, 0);
  int lost = 0;
  for (int k = 0; k < 10; ++k)
    lost += Offer(s, KneeStatus(static_cast<uint8_t>(k))).empty() ? 1 : 0;
  EXPECT_EQ(lost, 3);
  // a new activation loses three more
  s.SetActive(r, false, 0);
  s.SetActive(r, true, 0);
  EXPECT_TRUE(Offer(s, KneeStatus(0)).empty());
  EXPECT_EQ(s.Stats(r).affected, 4U);
}

TEST(BusFaults, DelayHoldsEachFrameItsDelayInOrder) {
  BusFaultStage s(1);
  BusFaultRule rule = Rule(BusFaultKind::kDelay);
  rule.delay_us = 3000;
  s.SetActive(s.AddRule(rule), true, 0);
  EXPECT_TRUE(Offer(s, KneeStatus(0), 1000).empty());
  EXPECT_TRUE(Offer(s, KneeStatus(1), 2000).empty());
  std::vector<Frame> out;
  s.Release(3999, &out);
  EXPECT_TRUE(out.empty());
  s.Release(4000, &out);
  ASSERT_EQ(out.size(), 1U);
  s.Release(5000, &out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].data[1] & 0x0F, 0);
  EXPECT_EQ(out[1].data[1] & 0x0F, 1);
}

TEST(BusFaults, DuplicateIsRejectedByTheCounterAsARepeat) {
  BusFaultStage s(1);
  s.SetActive(s.AddRule(Rule(BusFaultKind::kDuplicate)), true, 0);
  const auto out = Offer(s, KneeStatus(5));
  ASSERT_EQ(out.size(), 2U);
  CounterTracker tracker;
  EXPECT_EQ(Decode(out[0], &tracker), DecodeStatus::kOk);
  EXPECT_EQ(Decode(out[1], &tracker), DecodeStatus::kCounterRepeated);
}

TEST(BusFaults, ReorderSwapsPairsOneFrameOutPerFrameIn) {
  BusFaultStage s(1);
  s.SetActive(s.AddRule(Rule(BusFaultKind::kReorder)), true, 0);
  // n0 is held; then n1, n0, n3, n2, n5, n4
  EXPECT_TRUE(Offer(s, KneeStatus(0)).empty());
  const int expected[] = {1, 0, 3, 2, 5, 4};
  for (int k = 1; k <= 6; ++k) {
    const auto out = Offer(s, KneeStatus(static_cast<uint8_t>(k)));
    ASSERT_EQ(out.size(), 1U) << k;
    EXPECT_EQ(out[0].data[1] & 0x0F, expected[k - 1]) << k;
  }
}

TEST(BusFaults, StaleReplaysTheFrameOfAgeFramesAgo) {
  BusFaultStage s(1);
  BusFaultRule rule = Rule(BusFaultKind::kStale);
  rule.age_frames = 4;
  s.SetActive(s.AddRule(rule), true, 0);
  for (uint8_t k = 0; k < 4; ++k) EXPECT_EQ(Offer(s, KneeStatus(k)).size(), 1U);
  const auto out = Offer(s, KneeStatus(4));
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[1].data[1] & 0x0F, 0);  // the frame 4 frames ago
}

TEST(BusFaults, CorruptionFlipsExactlyTheGivenBitsAndFailsTheE2eCheck) {
  for (uint32_t bits : {1U, 2U, 5U}) {
    BusFaultStage s(42 + bits);
    BusFaultRule rule = Rule(BusFaultKind::kCorrupt);
    rule.bits = bits;
    s.SetActive(s.AddRule(rule), true, 0);
    const Frame in = KneeStatus(3);
    const auto out = Offer(s, in);
    ASSERT_EQ(out.size(), 1U);
    size_t flipped = 0;
    for (int i = 0; i < in.len; ++i) flipped += std::bitset<8>(in.data[i] ^ out[0].data[i]).count();
    EXPECT_EQ(flipped, bits);
    // CRC-8 with data ID detects every 1- and 2-bit error; 5 bits: this seed's draw
    EXPECT_EQ(Decode(out[0]), DecodeStatus::kE2eFailed) << bits << " bits";
  }
}

TEST(BusFaults, MasqueradeUnderAnotherIdentifierFailsItsDataId) {
  BusFaultStage s(1);
  BusFaultRule rule = Rule(BusFaultKind::kMasquerade);
  rule.as_id = kPowerUnitStatusBaseId + 0;
  s.SetActive(s.AddRule(rule), true, 0);
  const auto out = Offer(s, KneeStatus(1));
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].id, kPowerUnitStatusBaseId + 0);
  EXPECT_EQ(Decode(out[0]), DecodeStatus::kE2eFailed);
}

TEST(BusFaults, BadDlcIsRejectedWithoutReadingThePayload) {
  for (uint8_t dlc : {uint8_t{0}, uint8_t{3}, uint8_t{12}}) {
    BusFaultStage s(1);
    BusFaultRule rule = Rule(BusFaultKind::kBadDlc);
    rule.dlc = dlc;
    s.SetActive(s.AddRule(rule), true, 0);
    const auto out = Offer(s, KneeStatus(1));
    ASSERT_EQ(out.size(), 1U);
    EXPECT_EQ(out[0].len, dlc);
    EXPECT_EQ(ValidateFrame(out[0]), "");
    EXPECT_EQ(Decode(out[0]), DecodeStatus::kWrongDlc);
  }
  EXPECT_EQ(ValidLengthAtLeast(true, 9), 12);
  EXPECT_EQ(ValidLengthAtLeast(false, 12), 8);
}

TEST(BusFaults, DestroyedAttemptsReachErrorPassiveAt16AndBusOffAt32) {
  // every attempt destroyed: TEC +8 each (ISO 11898-1): 128 after 16, 256 after 32
  BusFaultStage s(1);
  BusFaultRule rule = Rule(BusFaultKind::kErrorFrames);
  rule.probability = 1.0;
  rule.restart_us = 100000;
  const int r = s.AddRule(rule);
  s.SetActive(r, true, 0);
  const auto out = Offer(s, KneeStatus(0), 1000);
  ASSERT_EQ(out.size(), 32U);
  for (const Frame& f : out) EXPECT_TRUE(f.IsError());
  ASSERT_EQ(s.StateChanges().size(), 2U);
  EXPECT_EQ(s.StateChanges()[0].state, ErrorState::kErrorPassive);
  EXPECT_EQ(s.StateChanges()[0].tec, 128);
  EXPECT_EQ(s.StateChanges()[1].state, ErrorState::kBusOff);
  EXPECT_EQ(s.StateChanges()[1].tec, 256);
  // bus off: silent until the restart, then error active again (and destroyed again)
  EXPECT_TRUE(Offer(s, KneeStatus(1), 100999).empty());
  const auto again = Offer(s, KneeStatus(2), 101000);
  EXPECT_EQ(s.StateChanges()[2].state, ErrorState::kErrorActive);
  EXPECT_EQ(again.size(), 32U);
}

TEST(BusFaults, RareErrorsKeepTheNodeErrorActive) {
  // p = 1/20: +8 per error against -1 per success, the TEC stays bounded
  BusFaultStage s(7);
  BusFaultRule rule = Rule(BusFaultKind::kErrorFrames);
  rule.probability = 0.05;
  s.SetActive(s.AddRule(rule), true, 0);
  int delivered = 0;
  for (int k = 0; k < 2000; ++k) {
    for (const Frame& f :
         Offer(s, KneeStatus(static_cast<uint8_t>(k)), static_cast<uint64_t>(k) * 1000)) {
      delivered += f.IsError() ? 0 : 1;
    }
  }
  EXPECT_EQ(delivered, 2000);
  EXPECT_TRUE(s.StateChanges().empty());
}

TEST(BusFaults, ABabblerStarvesOnlyHigherIdentifiers) {
  BusFaultStage s(1);
  BusFaultRule rule;
  rule.kind = BusFaultKind::kBabble;
  rule.flood_id = 0x030;
  s.SetActive(s.AddRule(rule), true, 0);
  EXPECT_TRUE(Offer(s, KneeStatus(0)).empty());
  Frame estop = KneeStatus(0);
  estop.id = kEstopId;  // 0x010 wins arbitration against 0x030
  EXPECT_EQ(Offer(s, estop).size(), 1U);
  EXPECT_TRUE(s.Starved(kTorqueCommandBaseId));
  EXPECT_FALSE(s.Starved(kEstopId));
}

TEST(BusFaults, TheSeedReproducesEveryRandomChoice) {
  auto run = [](uint64_t seed) {
    BusFaultStage s(seed);
    BusFaultRule rule = Rule(BusFaultKind::kCorrupt);
    rule.bits = 3;
    rule.probability = 0.5;
    s.SetActive(s.AddRule(rule), true, 0);
    std::vector<uint8_t> bytes;
    for (int k = 0; k < 50; ++k) {
      for (const Frame& f : Offer(s, KneeStatus(static_cast<uint8_t>(k)))) {
        bytes.insert(bytes.end(), f.data, f.data + f.len);
      }
    }
    return bytes;
  };
  EXPECT_EQ(run(9), run(9));
  EXPECT_NE(run(9), run(10));
}

}  // namespace
}  // namespace halemu::bridge
