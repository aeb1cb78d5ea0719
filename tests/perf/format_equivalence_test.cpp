// SPDX-License-Identifier: MIT
// The printf-free formatters of the run's outputs write exactly what printf writes: can.log
// lines (candump -l, hex by hand) against a snprintf rendering of the same format, and the
// trace's numbers (std::to_chars general, precision 9) against snprintf "%.9g", over seeded
// random inputs and the edge cases. trace.csv and can.log must not change by a byte.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "halemu/bridge/frame.hpp"
#include "halemu/emu/json_text.hpp"
#include "halemu/emu/recorder.hpp"

namespace halemu::bridge {
namespace {

// candump -l as printf writes it: "(%llu.%06llu) IFACE ", "%03X#" / "%08X#", "#%X", "%02X"...
std::string PrintfCandumpLine(const Frame& f, const std::string& iface) {
  char buf[256];
  int n = std::snprintf(buf, sizeof buf, "(%llu.%06llu) %s ",
                        static_cast<unsigned long long>(f.t_us / 1000000U),
                        static_cast<unsigned long long>(f.t_us % 1000000U), iface.c_str());
  if (f.IsError()) {
    n += std::snprintf(buf + n, sizeof buf - n, "%08X#", f.id | 0x20000000U);
  } else if (f.IsExtended()) {
    n += std::snprintf(buf + n, sizeof buf - n, "%08X#", f.id);
  } else {
    n += std::snprintf(buf + n, sizeof buf - n, "%03X#", f.id);
  }
  if (f.IsFd()) {
    n += std::snprintf(buf + n, sizeof buf - n, "#%X",
                       ((f.flags & kFrameBrs) != 0 ? 1 : 0) | ((f.flags & kFrameEsi) != 0 ? 2 : 0));
  } else if ((f.flags & kFrameRemote) != 0) {
    n += std::snprintf(buf + n, sizeof buf - n, "R");
    return std::string(buf, n);
  }
  for (int i = 0; i < f.len; ++i) n += std::snprintf(buf + n, sizeof buf - n, "%02X", f.data[i]);
  return std::string(buf, n);
}

TEST(FormatEquivalence, CandumpLinesAreWhatPrintfWrites) {
  std::mt19937_64 rng(8);
  const uint8_t fd_lengths[] = {0, 1, 2, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (int k = 0; k < 20000; ++k) {
    Frame f;
    const int kind = static_cast<int>(rng() % 5);
    f.flags = kind == 0   ? 0
              : kind == 1 ? kFrameExtended
              : kind == 2 ? static_cast<uint8_t>(kFrameFd | (rng() % 2 ? kFrameBrs : 0) |
                                                 (rng() % 2 ? kFrameEsi : 0))
              : kind == 3 ? kFrameRemote
                          : kFrameError;
    f.id = static_cast<uint32_t>(rng() & ((f.flags & kFrameExtended) != 0 ? 0x1FFFFFFFU : 0x7FFU));
    f.len = static_cast<uint8_t>(kind == 2 ? fd_lengths[rng() % 12] : rng() % 9);
    for (int i = 0; i < f.len; ++i) f.data[i] = static_cast<uint8_t>(rng());
    f.t_us = k % 3 == 0 ? rng() % 100000000ULL : rng() % 4000000000000000ULL;
    ASSERT_EQ(FormatCandumpLine(f, "userspace"), PrintfCandumpLine(f, "userspace"))
        << "frame " << k;
  }
}

std::string ToChars9(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  return std::string(buf, static_cast<size_t>(r.ptr - buf));
}

std::string Printf9(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string Fast9(double v) {
  char buf[32];
  return std::string(buf, emu::FormatPercent9g(v, buf));
}

// `format` against snprintf "%.9g": zero signs, integers, rounding ties at the 9th digit,
// exponent switches, denormals, the extremes, infinities; then random doubles over every
// exponent, the trace's magnitudes, numbers on a 9-digit grid and halfway between two
// (FormatPercent9g's tie path), and a trace's times (microseconds as seconds)
void ExpectPercentNineG(std::string (*format)(double), uint64_t seed) {
  const double edges[] = {0.0, -0.0, 1.0, -1.0, 0.1, 1e-5, 1e-4, 9.99999999e-5, 9.999999995e-5,
                          123456789.0, 1234567890.0, 999999999.5, 999999999.4, 99999999.95,
                          0.000123456789, 1e-18, 9.9e-19, 1e18, 9.99999999e17, 1.5e-308,
                          5e-324, 1.7976931348623157e308, -2.5e-7, 1e16, 74.0, 0.74, 0.5474,
                          3.14159265358979, 0.0005, 0.00050000000000000001, 2.5, 1.0000000005,
                          std::numeric_limits<double>::infinity(),
                          -std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::quiet_NaN()};
  for (double v : edges) EXPECT_EQ(format(v), Printf9(v)) << v;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> physical(-2000.0, 2000.0);
  for (int k = 0; k < 200000; ++k) {
    uint64_t bits = rng();
    double any;
    std::memcpy(&any, &bits, sizeof any);
    if (!std::isnan(any)) {
      ASSERT_EQ(format(any), Printf9(any)) << k;
    }
    const double v = physical(rng) * std::pow(10.0, static_cast<double>(rng() % 13) - 9.0);
    ASSERT_EQ(format(v), Printf9(v)) << k;
    const double e = std::pow(10.0, static_cast<double>(rng() % 25) - 12.0);
    const auto digits = static_cast<double>(100000000 + rng() % 900000000);
    ASSERT_EQ(format(digits * e), Printf9(digits * e)) << k;
    ASSERT_EQ(format((digits + 0.5) * e), Printf9((digits + 0.5) * e)) << k;
    const double t = static_cast<double>(rng() % 90000000000ULL) * 1e-6;
    ASSERT_EQ(format(t), Printf9(t)) << k;
  }
}

TEST(FormatEquivalence, TraceNumbersAreWhatPrintfPercentNineGWrites) {
  // std::to_chars general, precision 9: FormatPercent9g's path at ties and extremes
  ExpectPercentNineG(ToChars9, 9);
}

TEST(FormatEquivalence, TheTracesOwnFormatterIsPrintfPercentNineG) {
  // halemu::emu::FormatPercent9g: an extended-precision fast path, to_chars at ties
  ExpectPercentNineG(Fast9, 11);
}

TEST(FormatEquivalence, TheReportsJsonNumbersArePrintfPercentStarG) {
  // json::Num(v, digits) (std::to_chars) against snprintf "%.*g" at the precisions the
  // report and summary use, over random doubles and physical magnitudes
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> physical(-2000.0, 2000.0);
  for (int k = 0; k < 60000; ++k) {
    const int digits = 1 + static_cast<int>(rng() % 17);
    uint64_t bits = rng();
    double any;
    std::memcpy(&any, &bits, sizeof any);
    const double v = k % 2 ? any : physical(rng) * std::pow(10.0, static_cast<double>(rng() % 13) - 9.0);
    if (!std::isfinite(v)) {
      EXPECT_EQ(emu::json::Num(v, digits), "null");
      continue;
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    ASSERT_EQ(emu::json::Num(v, digits), std::string(buf)) << k << " digits " << digits;
  }
}

}  // namespace
}  // namespace halemu::bridge
