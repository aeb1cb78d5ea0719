// SPDX-License-Identifier: MIT
// Shared pieces of the transports (not installed, not part of the public API).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "halemu/bridge/port.hpp"

namespace halemu::bridge::detail {

/// SocketCAN CAN_RAW port on `iface`; null with *error on failure.
std::unique_ptr<Port> OpenSocketCan(const std::string& iface, const PortOptions& options,
                                    std::string* error);
/// Member of the userspace bus whose hub listens on `path`; null with *error on failure.
std::unique_ptr<Port> OpenUserspace(const std::string& path, const PortOptions& options,
                                    std::string* error);
/// Port on the in-process bus `name`.
std::unique_ptr<Port> OpenLoopback(const std::string& name, const PortOptions& options);

/// SocketCAN's receive rule for the software buses: error frames only when asked for, FD
/// frames only on FD ports, data frames through the filters (none = all).
bool Accepts(const PortOptions& options, const std::vector<Filter>& filters, const Frame& frame);

/// CLOCK_REALTIME, us.
uint64_t RealtimeUs();

/// Waits until `fd` is readable: 1 readable, 0 timeout, -1 error (errno). timeout_us < 0:
/// forever.
int WaitReadable(int fd, int64_t timeout_us);

/// Monotonic deadline helper: remaining us of a timeout started at construction.
class Deadline {
 public:
  explicit Deadline(int64_t timeout_us);
  /// Remaining time, us (0 when passed; -1 = forever).
  int64_t RemainingUs() const;

 private:
  int64_t timeout_us_;
  uint64_t start_ns_;
};

}  // namespace halemu::bridge::detail
