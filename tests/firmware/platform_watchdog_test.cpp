// SPDX-License-Identifier: MIT
// The host watchdog: a loop that stops kicking ends the process with exit 1 and a reason; one
// that keeps kicking is left alone; the absolute sleep of the internal tick.
#include "halemu/fw/platform/watchdog.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "halemu/fw/platform/clock.hpp"

namespace halemu::fw {
namespace {

TEST(WatchdogDeathTest, StalledLoopEndsTheProcessWithExitOneAndAReason) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        Watchdog dog(50000);
        std::this_thread::sleep_for(std::chrono::seconds(10));
        std::exit(0);
      },
      ::testing::ExitedWithCode(1), "watchdog: the control loop did not run for [0-9]+ ms");
}

TEST(WatchdogDeathTest, KickedWatchdogDoesNotFire) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        Watchdog dog(500000);
        const uint64_t end = MonotonicUs() + 300000;
        while (MonotonicUs() < end) {
          dog.Kick();
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(Clock, SleepUntilReachesItsAbsoluteTime) {
  // clock_nanosleep(TIMER_ABSTIME) never returns early unless interrupted
  const uint64_t target = MonotonicUs() + 3000;
  EXPECT_TRUE(SleepUntilUs(target));
  EXPECT_GE(MonotonicUs(), target);
}

}  // namespace
}  // namespace halemu::fw
