// SPDX-License-Identifier: MIT
#include "halemu/bridge/frame.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace halemu::bridge {
namespace {

Frame Make(uint32_t id, uint8_t flags, std::initializer_list<uint8_t> bytes) {
  Frame f;
  f.id = id;
  f.flags = flags;
  for (uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

TEST(FormatCandump, WritesWhatCandumpLogWrites) {
  // formats as can-utils' lib.c sprint_canframe prints them in candump -l / -L
  EXPECT_EQ(FormatCandump(Make(0x123, 0, {0xDE, 0xAD, 0xBE, 0xEF})), "123#DEADBEEF");
  EXPECT_EQ(FormatCandump(Make(0x123, 0, {})), "123#");
  EXPECT_EQ(FormatCandump(Make(0x1ABCDEF0, kFrameExtended, {1, 2})), "1ABCDEF0#0102");
  EXPECT_EQ(FormatCandump(Make(0x123, kFrameFd | kFrameBrs, {0xAA})), "123##1AA");
  EXPECT_EQ(FormatCandump(Make(0x123, kFrameFd | kFrameEsi, {})), "123##2");
  EXPECT_EQ(FormatCandump(Make(0x123, kFrameFd, {0x01})), "123##001");
  EXPECT_EQ(FormatCandump(Make(0x321, kFrameRemote, {})), "321#R");
  EXPECT_EQ(FormatCandump(Make(kErrorBusOff, kFrameError, {0, 0, 0, 0, 0, 0, 0, 0})),
            "20000040#0000000000000000");
  Frame stamped = Make(0x040, 0, {0x12, 0x05});
  stamped.t_us = 1700000000000042ULL;
  EXPECT_EQ(FormatCandumpLine(stamped, "vcan0"), "(1700000000.000042) vcan0 040#1205");
}

TEST(ParseCandump, ReadsBackEveryFormAndItsTimeStamp) {
  for (const char* text : {"123#DEADBEEF", "123#", "1ABCDEF0#0102", "123##1AA", "123##2", "321#R",
                           "20000040#0000000000000000", "7FF##300112233445566778899AABB"}) {
    Frame f;
    std::string error;
    ASSERT_TRUE(ParseCandump(text, &f, &error)) << text << ": " << error;
    EXPECT_EQ(FormatCandump(f), text);
  }
  Frame f;
  std::string error;
  ASSERT_TRUE(ParseCandump("(1700000000.000042) vcan0 040##11205", &f, &error)) << error;
  EXPECT_EQ(f.t_us, 1700000000000042ULL);
  EXPECT_EQ(f.id, 0x040U);
  EXPECT_EQ(f.flags, kFrameFd | kFrameBrs);
  EXPECT_EQ(f.len, 2);
}

TEST(ParseCandump, RejectsMalformedText) {
  Frame f;
  std::string error;
  EXPECT_FALSE(ParseCandump("12#00", &f, &error));
  EXPECT_FALSE(ParseCandump("123#0", &f, &error));
  EXPECT_FALSE(ParseCandump("123#GG", &f, &error));
  EXPECT_FALSE(ParseCandump("123#000000000000000000", &f, &error));         // 9 bytes classic
  EXPECT_FALSE(ParseCandump("123##1" + std::string(26, '0'), &f, &error));  // FD 13 bytes
  EXPECT_FALSE(error.empty());
}

TEST(ValidateFrame, NamesTheFieldAndItsRange) {
  EXPECT_EQ(ValidateFrame(Make(0x7FF, 0, {1})), "");
  EXPECT_NE(ValidateFrame(Make(0x800, 0, {})).find("0..0x7FF"), std::string::npos);
  EXPECT_EQ(ValidateFrame(Make(0x1FFFFFFF, kFrameExtended, {})), "");
  EXPECT_NE(ValidateFrame(Make(0x20000000, kFrameExtended, {})).find("29-bit"), std::string::npos);
  Frame fd20 = Make(0x100, kFrameFd, {});
  fd20.len = 20;
  EXPECT_EQ(ValidateFrame(fd20), "");
  fd20.len = 21;
  EXPECT_NE(ValidateFrame(fd20).find("12, 16, 20"), std::string::npos);
  EXPECT_NE(ValidateFrame(Make(0x100, kFrameFd | kFrameRemote, {})).find("remote"),
            std::string::npos);
}

}  // namespace
}  // namespace halemu::bridge
