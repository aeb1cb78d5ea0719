// SPDX-License-Identifier: MIT
#include "halemu/bridge/error_confinement.hpp"

#include <gtest/gtest.h>

namespace halemu::bridge {
namespace {

TEST(ErrorConfinement, TransmitErrorsCrossPassiveAt128AndBusOffAbove255) {
  // ISO 11898-1: +8 per transmit error; 16 errors = 128 (passive), 32 = 256 (> 255: bus off)
  ErrorConfinement node;
  for (int i = 0; i < 15; ++i) node.OnTransmitError();
  EXPECT_EQ(node.tec(), 120);
  EXPECT_EQ(node.state(), ErrorState::kErrorActive);
  node.OnTransmitError();
  EXPECT_EQ(node.tec(), 128);
  EXPECT_EQ(node.state(), ErrorState::kErrorPassive);
  for (int i = 0; i < 15; ++i) node.OnTransmitError();
  EXPECT_EQ(node.tec(), 248);
  EXPECT_EQ(node.state(), ErrorState::kErrorPassive);
  node.OnTransmitError();
  EXPECT_EQ(node.state(), ErrorState::kBusOff);
  // bus off: no further counting, successes do not help
  node.OnTransmitSuccess();
  EXPECT_EQ(node.state(), ErrorState::kBusOff);
}

TEST(ErrorConfinement, SuccessfulFramesWalkTheCountersBack) {
  ErrorConfinement node;
  for (int i = 0; i < 16; ++i) node.OnTransmitError();  // TEC 128, passive
  node.OnTransmitSuccess();
  EXPECT_EQ(node.tec(), 127);
  EXPECT_EQ(node.state(), ErrorState::kErrorActive);
  // receive side: +1 per error, +8 for a dominant bit after the error flag
  for (int i = 0; i < 120; ++i) node.OnReceiveError();
  node.OnReceiveError(true);
  EXPECT_EQ(node.rec(), 128);
  EXPECT_EQ(node.state(), ErrorState::kErrorPassive);
  node.OnReceiveSuccess();  // above 127: back to 119..127 (we use 119)
  EXPECT_EQ(node.rec(), 119);
  node.OnReceiveSuccess();
  EXPECT_EQ(node.rec(), 118);
}

TEST(ErrorConfinement, BusOffRecoversAfter128SequencesOf11RecessiveBits) {
  ErrorConfinement node;
  for (int i = 0; i < 32; ++i) node.OnTransmitError();
  ASSERT_EQ(node.state(), ErrorState::kBusOff);
  EXPECT_FALSE(node.OnRecessiveSequences(100));
  EXPECT_FALSE(node.OnRecessiveSequences(27));
  EXPECT_TRUE(node.OnRecessiveSequences(1));
  EXPECT_EQ(node.state(), ErrorState::kErrorActive);
  EXPECT_EQ(node.tec(), 0);
  EXPECT_EQ(node.rec(), 0);
  // 128 x 11 bits at 1 Mbit/s = 1.408 ms
  EXPECT_EQ(BusOffRecoveryNs(1000000), 1408000U);
}

TEST(ErrorConfinement, StateFramesLookLikeTheKernels) {
  ErrorConfinement node;
  Frame f = node.StateFrame();
  EXPECT_TRUE(f.IsError());
  EXPECT_EQ(f.id, kErrorController | kErrorCounters);
  EXPECT_EQ(f.data[1], kControllerActive);
  for (int i = 0; i < 12; ++i) node.OnTransmitError();  // 96: warning
  EXPECT_EQ(node.StateFrame().data[1], kControllerTxWarning);
  for (int i = 0; i < 4; ++i) node.OnTransmitError();  // 128: passive
  f = node.StateFrame();
  EXPECT_EQ(f.data[1], kControllerTxPassive);
  EXPECT_EQ(f.data[6], 128);
  for (int i = 0; i < 16; ++i) node.OnTransmitError();
  f = node.StateFrame();
  EXPECT_EQ(f.id, kErrorBusOff | kErrorCounters);
  EXPECT_EQ(ValidateFrame(f), "");
}

}  // namespace
}  // namespace halemu::bridge
