// SPDX-License-Identifier: MIT
// Shared pieces of the transports (not installed, not part of the public API).
#pragma once

#include <cerrno>
#include <cstddef>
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
/// Member of the shared-memory bus whose segment is the file `path` (shm_bus.hpp); null with
/// *error on failure.
std::unique_ptr<Port> OpenShm(const std::string& path, const PortOptions& options,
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

/// The batch send every port shares: frames[0..count) go out in chunks of at most `chunk`
/// frames, each through put(first, n, &done), which converts and sends frames first[0..n)
/// (*done = how many went out; a status other than kOk ends the batch). A chunk ends before
/// the first frame that fails ValidateFrame (kInvalidFrame, its text in *error) or is FD where
/// fd_ok is false (kUnsupported, "<port name>: <fd_refusal>"): the frames before it are sent,
/// it and the rest are not. *sent = how many were sent. Allocates only to describe a refusal.
template <typename Put>
PortStatus SendInChunks(const Port& port, const Frame* frames, size_t count, size_t chunk,
                        bool fd_ok, const char* fd_refusal, std::string* error, size_t* sent,
                        Put&& put) {
  *sent = 0;
  while (*sent < count) {
    // the chunk: up to `chunk` frames, stopping before a refused one
    size_t n = 0;
    PortStatus stop = PortStatus::kOk;
    for (; n < chunk && *sent + n < count; ++n) {
      const Frame& f = frames[*sent + n];
      std::string problem = ValidateFrame(f);
      if (!problem.empty()) {
        *error = std::move(problem);
        stop = PortStatus::kInvalidFrame;
        break;
      }
      if (f.IsFd() && !fd_ok) {
        *error = port.Name() + ": " + fd_refusal;
        stop = PortStatus::kUnsupported;
        break;
      }
    }
    // out with it; a failure counts what went out before it
    if (n > 0) {
      size_t done = 0;
      const PortStatus st = put(frames + *sent, n, &done);
      *sent += done;
      if (st != PortStatus::kOk) return st;
    }
    if (stop != PortStatus::kOk) return stop;
  }
  return PortStatus::kOk;
}

/// What a failed send or receive system call means for the caller: the interface down
/// (ENETDOWN) or gone (ENODEV, ENXIO) or the peer gone (EPIPE, ECONNRESET) is kClosed (a
/// SocketCAN port stays bound: once the interface is up again it works again); any other
/// errno is kIoError.
PortStatus StatusOfErrno(int err);

/// Sends n frames with call(done) (a system call sending from frame `done` on: how many went
/// out, or -1 with errno) until all are out. EINTR is retried at once; a full transmit queue
/// (ENOBUFS, EAGAIN) is waited on with wait_writable() and retried for at most
/// full_timeout_us in all, then reported (a queue that stays full: the bus is off, or no node
/// acknowledges). *done = frames sent; on failure *err = the errno and the status is
/// StatusOfErrno's.
template <typename Call, typename Wait>
PortStatus SendRetrying(size_t n, size_t* done, int64_t full_timeout_us, int* err, Call&& call,
                        Wait&& wait_writable);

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

template <typename Call, typename Wait>
PortStatus SendRetrying(size_t n, size_t* done, int64_t full_timeout_us, int* err, Call&& call,
                        Wait&& wait_writable) {
  *done = 0;
  *err = 0;
  // the full-queue budget runs from the first ENOBUFS / EAGAIN since the last progress
  bool waiting = false;
  Deadline full_since(full_timeout_us);
  while (*done < n) {
    const long r = call(*done);
    if (r >= 0) {
      *done += static_cast<size_t>(r);
      waiting = false;
      continue;
    }
    const int e = errno;
    if (e == EINTR) continue;
    if (e == ENOBUFS || e == EAGAIN) {
      if (!waiting) {
        full_since = Deadline(full_timeout_us);
        waiting = true;
      }
      if (full_since.RemainingUs() > 0) {
        wait_writable();
        continue;
      }
    }
    *err = e;
    return StatusOfErrno(e);
  }
  return PortStatus::kOk;
}

}  // namespace halemu::bridge::detail
