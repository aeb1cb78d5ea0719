// SPDX-License-Identifier: MIT
// The platform layer's decode path: every codec verdict becomes the node's comm_error for the
// period (never a crash), fresh / age bookkeeping, the shoes' every-second-SYNC schedule and
// the e-stop panel (button and silence).
#include <gtest/gtest.h>

#include <random>

#include "halemu/bridge/bus_timing.hpp"
#include "halemu/bridge/protocol_frame.hpp"
#include "halemu/fw/platform/input_collector.hpp"

namespace halemu::fw {
namespace {

namespace br = halemu::bridge;

br::Frame ToFrame(const br::Payload& p) { return br::ToFrame(p, br::DefaultBusProfile()); }

br::Frame PuFrame(int index, uint8_t counter, uint16_t pot = 3132, float current_A = 1.25F) {
  br::PowerUnitStatus s;
  s.pot_counts = pot;
  s.current_A = current_A;
  s.enabled = true;
  s.alive_counter = counter;
  br::Payload p;
  EXPECT_EQ(br::PackPowerUnitStatus(index, s, &p), br::PackStatus::kOk);
  return ToFrame(p);
}

br::Frame ShoeFrame(int side, uint8_t counter, float ball_N = 40.0F, uint8_t fault = 0) {
  br::ShoeFrf s;
  s.frf_N[0] = 10.0F;
  s.frf_N[1] = ball_N;
  s.frf_N[2] = 40.0F;
  s.airbag_kg = 9.2F;
  s.fault_code = fault;
  s.alive_counter = counter;
  br::Payload p;
  EXPECT_EQ(br::PackShoeFrf(side, s, &p), br::PackStatus::kOk);
  return ToFrame(p);
}

br::Frame AccelFrame(uint8_t counter) {
  br::Accelerometer a;
  a.specific_force_mps2[0] = -1.0F;
  a.specific_force_mps2[2] = 9.75F;
  a.alive_counter = counter;
  br::Payload p;
  EXPECT_EQ(br::PackAccelerometer(a, &p), br::PackStatus::kOk);
  return ToFrame(p);
}

br::Frame EstopFrame(uint8_t counter, bool pressed, bool restart) {
  br::EstopStatus e;
  e.pressed = pressed;
  e.restart_request = restart;
  e.alive_counter = counter;
  br::Payload p;
  EXPECT_EQ(br::PackEstop(e, &p), br::PackStatus::kOk);
  return ToFrame(p);
}

// GIVEN a first accepted sample of every power unit
class CollectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    c.BeginPeriod(1000, 1);
    for (int j = 0; j < kNumJoints; ++j) ASSERT_TRUE(c.OnFrame(PuFrame(j, 0, 3000), 1000).accepted);
    c.EndPeriod();
    c.BeginPeriod(2000, 2);
  }
  Inputs Filled(uint64_t t_us) {
    Inputs in;
    c.Fill(t_us, &in);
    return in;
  }
  InputCollector c;
};

TEST_F(CollectorTest, ValidFrameIsFreshWithAgeZeroAndItsDecodedValues) {
  const FrameResult r = c.OnFrame(PuFrame(2, 1, 3132, 1.25F), 2000);
  EXPECT_EQ(r.source, FrameSource::kPowerUnit);
  EXPECT_EQ(r.instance, 2);
  EXPECT_EQ(r.status, br::DecodeStatus::kOk);
  const Inputs in = Filled(2000);
  EXPECT_TRUE(in.power_unit[2].fresh);
  EXPECT_FALSE(in.power_unit[2].comm_error);
  EXPECT_EQ(in.power_unit[2].age_us, 0U);
  EXPECT_EQ(in.power_unit[2].pot_counts, 3132);
  EXPECT_NEAR(in.power_unit[2].current_A, 1.25F, 0.005F);  // 0.01 A resolution
  EXPECT_TRUE(in.power_unit[2].status.enabled);
  // the others sent nothing this period: not fresh, one period old, first sample kept
  EXPECT_FALSE(in.power_unit[0].fresh);
  EXPECT_EQ(in.power_unit[0].age_us, 1000U);
  EXPECT_EQ(in.power_unit[0].pot_counts, 3000);
}

TEST_F(CollectorTest, WrongDlcIsACommErrorAndKeepsTheLastSample) {
  br::Frame f = PuFrame(1, 1, 100);
  f.len = 7;
  EXPECT_EQ(c.OnFrame(f, 2000).status, br::DecodeStatus::kWrongDlc);
  const Inputs in = Filled(2000);
  EXPECT_TRUE(in.power_unit[1].comm_error);
  EXPECT_FALSE(in.power_unit[1].fresh);
  EXPECT_EQ(in.power_unit[1].pot_counts, 3000);
  EXPECT_EQ(in.power_unit[1].age_us, 1000U);
}

TEST_F(CollectorTest, EveryLengthFrom0To64NeverCrashesAndOnly8IsAccepted) {
  for (uint8_t len = 0; len <= 64; ++len) {
    br::Frame f = PuFrame(4, static_cast<uint8_t>((len + 1) & 0xF));
    f.len = len;
    const FrameResult r = c.OnFrame(f, 2000);
    EXPECT_EQ(r.status == br::DecodeStatus::kOk || r.status == br::DecodeStatus::kCounterJump ||
                  r.status == br::DecodeStatus::kCounterRepeated,
              len == 8)
        << int(len);
  }
}

TEST_F(CollectorTest, CorruptedPayloadFailsE2eAndIsACommError) {
  br::Frame f = PuFrame(3, 1);
  f.data[4] ^= 0x10;  // one bit behind a valid CAN CRC
  EXPECT_EQ(c.OnFrame(f, 2000).status, br::DecodeStatus::kE2eFailed);
  EXPECT_TRUE(Filled(2000).power_unit[3].comm_error);
}

TEST_F(CollectorTest, MasqueradeUnderAnotherNodesIdentifierFailsE2e) {
  // a shoe's payload (DLC 8, valid CRC for 0x110) sent as power unit 0's 0x100
  br::Frame f = ShoeFrame(0, 0);
  f.id = br::PowerUnitStatusId(0);
  EXPECT_EQ(c.OnFrame(f, 2000).status, br::DecodeStatus::kE2eFailed);
  const Inputs in = Filled(2000);
  EXPECT_TRUE(in.power_unit[0].comm_error);
  EXPECT_FALSE(in.shoe[0].comm_error);
  EXPECT_FALSE(in.shoe[0].fresh);
}

TEST_F(CollectorTest, RepeatedCounterIsRejectedAndTheFirstCopyStands) {
  ASSERT_TRUE(c.OnFrame(PuFrame(5, 1, 3100), 2000).accepted);
  EXPECT_EQ(c.OnFrame(PuFrame(5, 1, 3500), 2000).status, br::DecodeStatus::kCounterRepeated);
  const Inputs in = Filled(2000);
  EXPECT_TRUE(in.power_unit[5].comm_error);
  EXPECT_EQ(in.power_unit[5].pot_counts, 3100);
}

TEST_F(CollectorTest, CounterJumpIsRejectedThenTheStreamResynchronises) {
  // last accepted 0; +5 is more than two lost frames
  EXPECT_EQ(c.OnFrame(PuFrame(0, 5, 3400), 2000).status, br::DecodeStatus::kCounterJump);
  EXPECT_TRUE(Filled(2000).power_unit[0].comm_error);
  c.EndPeriod();
  c.BeginPeriod(3000, 3);
  EXPECT_TRUE(c.OnFrame(PuFrame(0, 6, 3401), 3000).accepted);
  const Inputs in = Filled(3000);
  EXPECT_FALSE(in.power_unit[0].comm_error);
  EXPECT_TRUE(in.power_unit[0].fresh);
  EXPECT_EQ(in.power_unit[0].pot_counts, 3401);
}

TEST_F(CollectorTest, SignalOutsideItsDbcRangeIsRejected) {
  // FRF_TOE raw 2047 = 1023.5 N > 1000 N, with a correct CRC
  br::Frame f = ShoeFrame(1, 0);
  const br::MessageDef* def = br::FindMessage(f.id);
  ASSERT_NE(def, nullptr);
  br::InsertRaw(f.data, def->signals[2], 2047);
  ASSERT_STREQ(def->signals[2].name, "FRF_TOE");
  f.data[0] = br::E2eCrc(*def, f.data);
  EXPECT_EQ(c.OnFrame(f, 2000).status, br::DecodeStatus::kOutOfRange);
  const Inputs in = Filled(2000);
  EXPECT_TRUE(in.shoe[1].comm_error);
  EXPECT_FALSE(in.shoe[1].fresh);
}

TEST_F(CollectorTest, UnknownExtendedRemoteAndErrorFramesFlagNoNode) {
  br::Frame unknown;
  unknown.id = 0x300;
  unknown.len = 8;
  EXPECT_EQ(c.OnFrame(unknown, 2000).source, FrameSource::kUnknown);
  br::Frame ext = PuFrame(0, 1);
  ext.flags |= br::kFrameExtended;
  EXPECT_EQ(c.OnFrame(ext, 2000).source, FrameSource::kUnknown);
  br::Frame remote = PuFrame(0, 1);
  remote.flags = br::kFrameRemote;
  EXPECT_EQ(c.OnFrame(remote, 2000).source, FrameSource::kUnknown);
  br::Frame err;
  err.flags = br::kFrameError;
  err.id = br::kErrorBusOff;
  EXPECT_EQ(c.OnFrame(err, 2000).source, FrameSource::kErrorFrame);
  EXPECT_EQ(c.UnknownFrames(), 3U);
  const Inputs in = Filled(2000);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_FALSE(in.power_unit[j].comm_error) << j;
  for (int s = 0; s < kNumSides; ++s) EXPECT_FALSE(in.shoe[s].comm_error) << s;
  EXPECT_FALSE(in.accel.comm_error);
}

TEST_F(CollectorTest, ACommandFromAnotherControllerIsForeignNotAMeasurement) {
  br::TorqueCommand cmd;
  br::Payload p;
  ASSERT_EQ(br::PackTorqueCommand(0, cmd, &p), br::PackStatus::kOk);
  EXPECT_EQ(c.OnFrame(ToFrame(p), 2000).source, FrameSource::kForeign);
  EXPECT_EQ(c.ForeignFrames(), 1U);
}

TEST_F(CollectorTest, CommErrorAndFreshLastOnePeriod) {
  br::Frame f = PuFrame(1, 1);
  f.data[2] ^= 1;
  (void)c.OnFrame(f, 2000);
  ASSERT_TRUE(c.OnFrame(PuFrame(2, 1), 2000).accepted);
  c.EndPeriod();
  c.BeginPeriod(3000, 3);
  const Inputs in = Filled(3000);
  EXPECT_FALSE(in.power_unit[1].comm_error);
  EXPECT_FALSE(in.power_unit[2].fresh);
  EXPECT_EQ(in.power_unit[2].age_us, 1000U);
}

TEST(Collector, NeverHeardNodeAgesFromTheFirstPeriodNotFromZero) {
  InputCollector c;
  c.BeginPeriod(50000, 7);
  Inputs in;
  c.Fill(50000, &in);
  EXPECT_EQ(in.shoe[0].age_us, 0U);
  EXPECT_FALSE(in.shoe[0].fresh);
  c.EndPeriod();
  c.BeginPeriod(62000, 8);
  c.Fill(62000, &in);
  EXPECT_EQ(in.shoe[0].age_us, 12000U);
  EXPECT_EQ(in.power_unit[3].age_us, 12000U);
  EXPECT_EQ(in.accel.age_us, 12000U);
}

TEST(Collector, ShoesAndAccelerometerAreExpectedOnEvenSyncOnly) {
  InputCollector c;
  // odd SYNC: the six power units complete the period
  c.BeginPeriod(1000, 1);
  EXPECT_FALSE(c.SlowNodesExpected());
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_FALSE(c.AllExpectedArrived()) << j;
    (void)c.OnFrame(PuFrame(j, 0), 1000);
  }
  EXPECT_TRUE(c.AllExpectedArrived());
  c.EndPeriod();
  // even SYNC: also both shoes and the accelerometer
  c.BeginPeriod(2000, 2);
  EXPECT_TRUE(c.SlowNodesExpected());
  for (int j = 0; j < kNumJoints; ++j) (void)c.OnFrame(PuFrame(j, 1), 2000);
  EXPECT_FALSE(c.AllExpectedArrived());
  (void)c.OnFrame(ShoeFrame(0, 0), 2000);
  (void)c.OnFrame(AccelFrame(0), 2000);
  EXPECT_FALSE(c.AllExpectedArrived());
  // a rejected frame still counts as arrived: it will not come again this period
  br::Frame bad = ShoeFrame(1, 0);
  bad.data[5] ^= 0x80;
  EXPECT_EQ(c.OnFrame(bad, 2000).status, br::DecodeStatus::kE2eFailed);
  EXPECT_TRUE(c.AllExpectedArrived());
  Inputs in;
  c.Fill(2000, &in);
  EXPECT_TRUE(in.shoe[0].fresh);
  EXPECT_FLOAT_EQ(in.shoe[0].frf_N[1], 40.0F);
  EXPECT_NEAR(in.shoe[0].airbag_kg, 9.2F, 0.05F);
  EXPECT_TRUE(in.shoe[1].comm_error);
  EXPECT_TRUE(in.accel.fresh);
  EXPECT_NEAR(in.accel.specific_force_mps2[0], -1.0F, 0.00125F);
  EXPECT_NEAR(in.accel.specific_force_mps2[2], 9.75F, 0.00125F);
  // SYNC 255 -> 0 wraps: 0 is even
  c.EndPeriod();
  c.BeginPeriod(3000, 0);
  EXPECT_TRUE(c.SlowNodesExpected());
}

TEST(Collector, ASilentNodeIsWaitedForOnceThenNotUntilItSpeaksAgain) {
  InputCollector c;
  auto all_but_knee = [&c](uint8_t counter) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (j != 1) (void)c.OnFrame(PuFrame(j, counter), 0);
    }
  };
  // period 1: unit 1 silent -> the period is incomplete (the loop waits for its deadline)
  c.BeginPeriod(1000, 1);
  all_but_knee(0);
  EXPECT_FALSE(c.AllExpectedArrived());
  EXPECT_EQ(c.MissingExpected(), br::NodeBit(br::PowerUnitNode(1)));
  c.EndPeriod();
  // period 3: it missed its last period, so it is no longer waited for
  c.BeginPeriod(3000, 3);
  all_but_knee(1);
  EXPECT_TRUE(c.AllExpectedArrived());
  // it speaks again (not waited for, but taken)
  ASSERT_TRUE(c.OnFrame(PuFrame(1, 0), 3000).accepted);
  c.EndPeriod();
  // period 5: expected again
  c.BeginPeriod(5000, 5);
  all_but_knee(2);
  EXPECT_FALSE(c.AllExpectedArrived());
}

TEST(Collector, ANodeSpeakingAgainBetweenPeriodsIsExpectedFromTheNextPeriod) {
  // the emulator's devices do not answer SYNC 0; from SYNC 1 on they answer, but period 1
  // expects nobody and closes at once, so their frames come between periods
  InputCollector c;
  c.BeginPeriod(0, 0);
  c.EndPeriod();
  c.BeginPeriod(1000, 1);
  EXPECT_TRUE(c.AllExpectedArrived());
  c.EndPeriod();
  for (int j = 0; j < kNumJoints; ++j) ASSERT_TRUE(c.OnFrame(PuFrame(j, 0), 1000).accepted);
  // period 2 waits for them again (not one period behind for ever)
  c.BeginPeriod(2000, 3);
  EXPECT_FALSE(c.AllExpectedArrived());
  for (int j = 0; j < kNumJoints; ++j) (void)c.OnFrame(PuFrame(j, 1), 2000);
  EXPECT_TRUE(c.AllExpectedArrived());
}

TEST(Collector, AFrameBetweenPeriodsIsASampleButNotTheAnswerToTheNextSync) {
  InputCollector c;
  c.BeginPeriod(1000, 1);
  for (int j = 0; j < kNumJoints; ++j) (void)c.OnFrame(PuFrame(j, 0), 1000);
  c.EndPeriod();
  // late frame of unit 0, after the Step of period 1
  ASSERT_TRUE(c.OnFrame(PuFrame(0, 1, 3333), 1000).accepted);
  c.BeginPeriod(2000, 3);
  for (int j = 1; j < kNumJoints; ++j) (void)c.OnFrame(PuFrame(j, 1), 2000);
  EXPECT_FALSE(c.AllExpectedArrived());
  Inputs in;
  c.Fill(2000, &in);
  EXPECT_TRUE(in.power_unit[0].fresh);
  EXPECT_EQ(in.power_unit[0].pot_counts, 3333);
  EXPECT_EQ(in.power_unit[0].age_us, 1000U);
}

TEST(Collector, ShoeReportingItsOwnFaultGivesNoValidSample) {
  InputCollector c;
  c.BeginPeriod(2000, 2);
  const FrameResult r = c.OnFrame(ShoeFrame(0, 0, 40.0F, 3), 2000);
  EXPECT_EQ(r.status, br::DecodeStatus::kOk);
  EXPECT_FALSE(r.accepted);
  Inputs in;
  c.Fill(2000, &in);
  EXPECT_FALSE(in.shoe[0].fresh);
  EXPECT_FALSE(in.shoe[0].comm_error);
  EXPECT_EQ(c.Shoe(0).fault_code, 3);
}

TEST(Collector, EstopButtonAndRestartRequestPassThrough) {
  InputCollector c;
  c.BeginPeriod(1000, 1);
  ASSERT_TRUE(c.OnFrame(EstopFrame(0, false, true), 1000).accepted);
  Inputs in;
  c.Fill(1000, &in);
  EXPECT_FALSE(in.estop);
  EXPECT_TRUE(in.restart_request);
  ASSERT_TRUE(c.OnFrame(EstopFrame(1, true, false), 1000).accepted);
  c.Fill(1000, &in);
  EXPECT_TRUE(in.estop);
  EXPECT_FALSE(in.restart_request);
}

TEST(Collector, EstopPanelSilenceBeyondItsTimeoutReadsAsPressed) {
  InputCollector c(CollectorOptions{50000});
  Inputs in;
  // never heard: silent from the first period on
  c.BeginPeriod(0, 0);
  c.Fill(50000, &in);
  EXPECT_FALSE(in.estop);
  c.Fill(50001, &in);
  EXPECT_TRUE(in.estop);
  // heard, released: silence counts from that frame; a rejected frame does not refresh it
  ASSERT_TRUE(c.OnFrame(EstopFrame(0, false, true), 60000).accepted);
  c.Fill(110000, &in);
  EXPECT_FALSE(in.estop);
  EXPECT_TRUE(in.restart_request);
  br::Frame bad = EstopFrame(1, false, false);
  bad.data[1] ^= 0x40;
  EXPECT_EQ(c.OnFrame(bad, 100000).status, br::DecodeStatus::kE2eFailed);
  c.Fill(110001, &in);
  EXPECT_TRUE(in.estop);
  EXPECT_FALSE(in.restart_request);  // a silent panel cannot request a restart
}

TEST(Collector, EstopTimeoutZeroMeansNoPanelFitted) {
  InputCollector c(CollectorOptions{0});
  c.BeginPeriod(0, 0);
  Inputs in;
  c.Fill(10000000, &in);
  EXPECT_FALSE(in.estop);
}

TEST(Collector, RandomFramesNeverCrashAndNeverCountAsValidUnlessTheyAre) {
  // seeded garbage on protocol identifiers: CRC-8 lets ~1/256 through, ranges and counters
  // catch some of those; nothing may crash or over-read (run under ASan in CI)
  std::mt19937 rng(12345);
  InputCollector c;
  c.BeginPeriod(1000, 2);
  const uint32_t ids[] = {0x010, 0x021, 0x040, 0x050, 0x100, 0x105, 0x110,
                          0x111, 0x120, 0x600, 0x701, 0x7FF, 0x000};
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    br::Frame f;
    f.id = ids[rng() % (sizeof ids / sizeof ids[0])];
    f.len = static_cast<uint8_t>(rng() % 9);
    for (uint8_t& b : f.data) b = static_cast<uint8_t>(rng());
    if (c.OnFrame(f, 1000).accepted) ++accepted;
  }
  // at most the CRC's pass rate (1/256 of the ~1/9 frames with the right DLC), with margin
  EXPECT_LT(accepted, 20000 / 9 / 256 * 3 + 10);
  Inputs in;
  c.Fill(1000, &in);
}

}  // namespace
}  // namespace halemu::fw
