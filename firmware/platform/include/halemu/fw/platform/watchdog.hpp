// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

/// The host stand-in for the board's independent watchdog (fault F1: controller overrun /
/// hang). The period loop calls Kick() at least every few milliseconds; if it does not for
/// `timeout_us`, the watchdog thread writes the reason to stderr and ends the process with
/// _exit(1) at once, as a hardware watchdog resets the MCU: the controller falls silent and
/// the power units drop their torque after their own command timeout (50 ms).
namespace halemu::fw {

/// A software watchdog on its own thread.
class Watchdog {
 public:
  /// Starts watching (timeout_us > 0) or does nothing (0).
  explicit Watchdog(uint64_t timeout_us);
  /// Stops the thread (a clean exit is not a hang).
  ~Watchdog();
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  /// Signals that the loop is alive (async-signal-safe, lock-free).
  void Kick();

 private:
  void Run();

  uint64_t timeout_us_;
  std::atomic<uint64_t> last_kick_us_;
  std::mutex mutex_;
  std::condition_variable stop_cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace halemu::fw
