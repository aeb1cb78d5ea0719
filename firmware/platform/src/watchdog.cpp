// SPDX-License-Identifier: MIT
#include "halemu/fw/platform/watchdog.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "halemu/fw/platform/clock.hpp"

namespace halemu::fw {

Watchdog::Watchdog(uint64_t timeout_us) : timeout_us_(timeout_us), last_kick_us_(MonotonicUs()) {
  if (timeout_us_ > 0) thread_ = std::thread([this] { Run(); });
}

Watchdog::~Watchdog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Watchdog::Kick() { last_kick_us_.store(MonotonicUs(), std::memory_order_relaxed); }

void Watchdog::Run() {
  // check ten times per timeout; fire once the loop has been quiet for the whole timeout
  const auto check = std::chrono::microseconds(timeout_us_ / 10 + 1);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (stop_cv_.wait_for(lock, check, [this] { return stop_; })) break;
    const uint64_t now = MonotonicUs();
    const uint64_t last = last_kick_us_.load(std::memory_order_relaxed);
    if (now > last && now - last > timeout_us_) {
      char msg[160];
      const int len = std::snprintf(msg, sizeof msg,
                                    "hal-firmware: watchdog: the control loop did not run for "
                                    "%llu ms (limit %llu ms); stopping (exit 1)\n",
                                    static_cast<unsigned long long>((now - last) / 1000U),
                                    static_cast<unsigned long long>(timeout_us_ / 1000U));
      if (len > 0) (void)!write(2, msg, static_cast<size_t>(len));
      _exit(1);
    }
  }
}

}  // namespace halemu::fw
