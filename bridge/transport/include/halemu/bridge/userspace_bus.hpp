// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "halemu/bridge/frame.hpp"
#include "halemu/bridge/port.hpp"

/// The userspace CAN bus for machines whose kernel has no CAN: a hub listening on a Unix
/// SOCK_SEQPACKET socket (in the run's folder), one connection per member, one frame per
/// packet. Every frame a member sends is time-stamped by the hub and forwarded to every other
/// member, in the order the hub received them (one bus order for all). A member that does not
/// read loses frames (counted), as a CAN controller's receive buffer overflows; the hub never
/// blocks on a slow member. The emulator owns the hub; every process connects with
/// OpenPort("userspace:PATH").
///
/// Frames travel in batches: what a member sends with one SendBatch is read by the hub with
/// one recvmmsg and forwarded to each other member with one sendmmsg, so a receiver wakes
/// once per batch, not once per frame. The hub's owner may also be a member without a
/// socket of its own (OpenLocalPort): its frames go from its own thread straight into the
/// other members' sockets, and its receive calls read the members' sockets and relay what
/// they sent, so a lockstep exchange (emulator -> firmware -> emulator) costs two wakeups per
/// period and none of the hub's thread.
namespace halemu::bridge {

/// Options of a hub.
struct HubOptions {
  std::string log_path;  ///< if set, every frame is appended here in candump -l format
  std::string log_interface = "userspace";  ///< interface name written in the log
  /// Time stamp source, us (default: CLOCK_REALTIME, like SocketCAN's SO_TIMESTAMP). The
  /// emulator in lockstep may pass its simulated clock. Called on the hub's thread.
  std::function<uint64_t()> clock;
  int socket_buffer_bytes = 1 << 20;  ///< send buffer per member (frames queued before loss)
};

/// Counters of a running hub.
struct HubStats {
  uint64_t frames = 0;   ///< frames received from members
  uint64_t dropped = 0;  ///< deliveries lost because a member's queue was full
  int members = 0;       ///< connected members now (a local port counts as one)
};

namespace detail {
struct HubCore;
}  // namespace detail

/// The hub. Start() binds and runs it on its own thread until Stop() or destruction.
class UserspaceBusHub {
 public:
  /// A hub for socket `path` (not yet listening).
  explicit UserspaceBusHub(std::string path, HubOptions options = {});
  ~UserspaceBusHub();
  UserspaceBusHub(const UserspaceBusHub&) = delete;
  UserspaceBusHub& operator=(const UserspaceBusHub&) = delete;

  /// Binds the socket (replacing a stale one nobody listens on) and starts the thread.
  /// Returns false with *error naming the path and the reason (e.g. another hub is live).
  bool Start(std::string* error);

  /// Stops the thread, disconnects members and removes the socket file.
  void Stop();

  /// Counters (safe from any thread).
  HubStats Stats() const;

  /// A member of this bus in the hub's own process, without a socket (the emulator's port):
  /// Send / SendBatch put the frames into every other member's socket from the calling
  /// thread (one sendmmsg per member and batch); Receive / ReceiveBatch wait on the members'
  /// sockets and relay what arrives (to the other members, in the same bus order) while
  /// taking it in. While a local port is open the hub's thread accepts members and only
  /// sweeps the members' sockets every 2 ms (frames between two socket members while the
  /// local port is not receiving wait up to that long). Same semantics as OpenPort's ports
  /// otherwise (filters, FD, error frames; not its own frames). At most one at a time: null with
  /// *error if the hub is not started or a local port is open. May outlive the hub (then
  /// it reports kClosed).
  std::unique_ptr<Port> OpenLocalPort(const PortOptions& options, std::string* error);

  /// The socket path.
  const std::string& path() const { return path_; }

 private:
  void Run();

  std::string path_;
  HubOptions options_;
  int listen_fd_ = -1;
  std::thread thread_;
  std::shared_ptr<detail::HubCore> core_;  ///< members and counters, shared with a local port
};

}  // namespace halemu::bridge
