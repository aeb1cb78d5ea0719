// SPDX-License-Identifier: MIT
#include "halemu/fw/platform/clock.hpp"

#include <cerrno>
#include <ctime>

namespace halemu::fw {

uint64_t MonotonicUs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000U + static_cast<uint64_t>(ts.tv_nsec) / 1000U;
}

bool SleepUntilUs(uint64_t t_us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_us / 1000000U);
  ts.tv_nsec = static_cast<long>((t_us % 1000000U) * 1000U);
  // clock_nanosleep returns the error number instead of setting errno
  const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  return rc == 0;
}

}  // namespace halemu::fw
