// SPDX-License-Identifier: MIT
#include <poll.h>
#include <time.h>

#include <cerrno>
#include <fstream>

#include "internal.hpp"

namespace halemu::bridge {

namespace detail {

bool Accepts(const PortOptions& options, const std::vector<Filter>& filters, const Frame& frame) {
  if (frame.IsError()) return options.receive_errors;
  if (frame.IsFd() && !options.fd) return false;
  if (filters.empty()) return true;
  for (const Filter& f : filters) {
    if (f.extended == frame.IsExtended() && (frame.id & f.mask) == (f.id & f.mask)) return true;
  }
  return false;
}

uint64_t RealtimeUs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000ULL + static_cast<uint64_t>(ts.tv_nsec) / 1000U;
}

PortStatus StatusOfErrno(int err) {
  switch (err) {
    case ENETDOWN:
    case ENODEV:
    case ENXIO:
    case EPIPE:
    case ECONNRESET:
      return PortStatus::kClosed;
    default:
      return PortStatus::kIoError;
  }
}

namespace {
uint64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}
}  // namespace

Deadline::Deadline(int64_t timeout_us) : timeout_us_(timeout_us), start_ns_(MonotonicNs()) {}

int64_t Deadline::RemainingUs() const {
  if (timeout_us_ < 0) return -1;
  const auto elapsed_us = static_cast<int64_t>((MonotonicNs() - start_ns_) / 1000U);
  return elapsed_us >= timeout_us_ ? 0 : timeout_us_ - elapsed_us;
}

int WaitReadable(int fd, int64_t timeout_us) {
  pollfd p{fd, POLLIN, 0};
  const Deadline deadline(timeout_us);
  while (true) {
    const int64_t left = deadline.RemainingUs();
    // poll() takes ms: round up so a short timeout still waits
    const int ms = left < 0 ? -1 : static_cast<int>((left + 999) / 1000);
    const int r = poll(&p, 1, ms);
    if (r > 0) return 1;
    if (r == 0) {
      if (deadline.RemainingUs() == 0) return 0;
      continue;
    }
    if (errno != EINTR) return -1;
  }
}

}  // namespace detail

PortStatus Port::Send(const Frame& frame) {
  size_t sent = 0;
  return SendBatch(&frame, 1, &sent);
}

PortStatus Port::Receive(Frame* frame, int64_t timeout_us) {
  size_t got = 0;
  return ReceiveBatch(frame, 1, &got, timeout_us);
}

const char* ToString(PortStatus status) {
  switch (status) {
    case PortStatus::kOk:
      return "ok";
    case PortStatus::kTimeout:
      return "timeout";
    case PortStatus::kInvalidFrame:
      return "invalid frame";
    case PortStatus::kUnsupported:
      return "unsupported by this transport";
    case PortStatus::kClosed:
      return "bus closed";
    case PortStatus::kIoError:
      return "I/O error";
  }
  return "invalid status";
}

bool SocketCanInterfaceExists(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos) return false;
  // ARPHRD_CAN = 280 (<linux/if_arp.h>): the link type sysfs reports for CAN devices
  std::ifstream type("/sys/class/net/" + name + "/type");
  int link_type = 0;
  return static_cast<bool>(type >> link_type) && link_type == 280;
}

OpenResult OpenPort(const std::string& interface, const PortOptions& options) {
  OpenResult result;
  const size_t colon = interface.find(':');
  const std::string kind = interface.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : interface.substr(colon + 1);

  // userspace bus
  auto open_userspace = [&](const std::string& path, const std::string& why) {
    if (path.empty()) {
      result.error =
          "interface '" + interface + "': the userspace bus needs a socket path (userspace:PATH)";
      result.bad_interface = true;
      return;
    }
    if (path.size() > kMaxUnixSocketPathChars) {
      result.error = "interface '" + interface + "': the socket path is " +
                     std::to_string(path.size()) +
                     " characters; a Unix socket address (sun_path) holds at most " +
                     std::to_string(kMaxUnixSocketPathChars);
      result.bad_interface = true;
      return;
    }
    result.port = detail::OpenUserspace(path, options, &result.error);
    if (result.port) result.description = why + "userspace:" + path;
  };

  if (kind == "auto") {
    const std::string iface = arg.empty() ? options.default_interface : arg;
    if (SocketCanInterfaceExists(iface)) {
      result.port = detail::OpenSocketCan(iface, options, &result.error);
      if (result.port) {
        result.description = "auto: SocketCAN interface " + iface + " exists: socketcan:" + iface;
      }
    } else {
      open_userspace(options.userspace_path,
                     "auto: no SocketCAN interface '" + iface +
                         "' on this machine (no kernel CAN support or not created): ");
    }
  } else if (kind == "socketcan") {
    result.port = detail::OpenSocketCan(arg, options, &result.error);
    if (result.port) result.description = "socketcan:" + arg;
  } else if (kind == "userspace") {
    open_userspace(arg.empty() ? options.userspace_path : arg, "");
  } else if (kind == "shm") {
    if (arg.empty()) {
      result.error = "interface '" + interface + "': the shared-memory bus needs its segment "
                     "(shm:PATH, e.g. shm:/proc/PID/fd/N as halemu passes it)";
      result.bad_interface = true;
    } else {
      result.port = detail::OpenShm(arg, options, &result.error);
      if (result.port) result.description = "shm:" + arg;
    }
  } else if (kind == "loopback") {
    result.port = detail::OpenLoopback(arg, options);
    result.description = "loopback:" + arg;
  } else if (colon == std::string::npos && !interface.empty()) {
    // a bare interface name
    result.port = detail::OpenSocketCan(interface, options, &result.error);
    if (result.port) result.description = "socketcan:" + interface;
  } else {
    result.error = "interface '" + interface +
                   "': expected socketcan:IFACE, userspace:PATH, shm:PATH, loopback:NAME, auto[:IFACE] "
                   "or an interface name";
    result.bad_interface = true;
  }
  if (!result.port && result.error.empty()) result.error = "interface '" + interface + "': failed";
  return result;
}

}  // namespace halemu::bridge
