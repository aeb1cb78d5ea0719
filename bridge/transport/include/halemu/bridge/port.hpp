// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "halemu/bridge/frame.hpp"

/// One port API for every CAN transport, used by both the firmware's host platform layer and
/// the emulator: SocketCAN (CAN_RAW), the userspace bus (a hub on a Unix SOCK_SEQPACKET
/// socket) and an in-process loopback. Semantics are those of a CAN bus seen through
/// SocketCAN: a frame sent on one port reaches every *other* port on the bus (not its
/// sender), in one bus order; receive filters select data frames; error frames go to ports
/// that asked for them; each received frame carries a time stamp.
namespace halemu::bridge {

/// Result of a port call.
enum class [[nodiscard]] PortStatus : uint8_t{
    kOk = 0,
    kTimeout = 1,       ///< nothing received within the timeout
    kInvalidFrame = 2,  ///< ValidateFrame failed (see LastError), nothing sent
    kUnsupported = 3,   ///< e.g. an FD frame on a classic-only interface, or sending an error
                        ///< frame where the transport cannot
    kClosed = 4,        ///< the bus is gone (userspace hub stopped; SocketCAN interface down or
                        ///< removed: a port on an interface that comes back up works again)
    kIoError = 5,       ///< any other system error (see LastError)
};

/// Human-readable PortStatus.
const char* ToString(PortStatus status);

/// Receive filter for data and remote frames, as SocketCAN's can_filter: a frame passes when
/// its kind (standard / extended) is `extended` and (frame.id & mask) == (id & mask).
struct Filter {
  uint32_t id = 0;        ///< identifier to match
  uint32_t mask = 0x7FF;  ///< identifier bits that must match
  bool extended = false;  ///< match 29-bit (true) or 11-bit (false) frames
};

/// Options of a port.
struct PortOptions {
  bool fd = true;                 ///< accept and send CAN FD frames (SocketCAN: CAN_RAW_FD_FRAMES,
                                  ///< only when the interface's MTU allows; see SupportsFd)
  bool receive_errors = true;     ///< deliver error frames (SocketCAN: CAN_RAW_ERR_FILTER, all)
  std::string userspace_path;     ///< hub socket for "userspace" / "auto" without a path
  int connect_timeout_ms = 5000;  ///< userspace: how long to wait for the hub to listen
  std::string default_interface = "vcan0";  ///< SocketCAN interface "auto" tries
  int receive_buffer_bytes = 1 << 20;       ///< SocketCAN: socket receive buffer (burst room)
  /// SocketCAN: how long a send waits on a full transmit queue (ENOBUFS) before it reports
  /// kIoError, ms (>= 0)
  int send_full_timeout_ms = 100;
  /// Shared-memory bus: how long a receive spins on its ring before it sleeps on its futex,
  /// us (0: never spin; < 0: automatic: $HALEMU_SHM_SPIN_US if set, else kShmDefaultSpinUs
  /// where this process may use two CPUs and the load average leaves one free, else 0).
  /// Spinning saves the wake-up (~4-10 us) where a core is free; on a busy host it only
  /// takes CPU from the peer.
  int shm_spin_us = -1;
};

/// PortOptions::shm_spin_us's automatic value where a second CPU is free, us.
inline constexpr int kShmDefaultSpinUs = 50;

/// The spin a shared-memory port opened with PortOptions::shm_spin_us = `requested` uses, us:
/// `requested` if >= 0; else $HALEMU_SHM_SPIN_US if set (>= 0); else kShmDefaultSpinUs where
/// this process may use two CPUs and the 1-minute load average + 1 <= their count; else 0.
int ResolveShmSpinUs(int requested);

/// A connection to a CAN bus. Not thread-safe: one thread sends and receives (a port may be
/// used by one sending and one receiving thread at once).
class Port {
 public:
  virtual ~Port() = default;

  /// Sends one frame. kInvalidFrame / kUnsupported leave the bus untouched. (By default a
  /// batch of one.)
  virtual PortStatus Send(const Frame& frame);

  /// Sends frames[0..count) in order; *sent = how many went out (all of them on kOk; on an
  /// error the frames before the failing one were sent).
  virtual PortStatus SendBatch(const Frame* frames, size_t count, size_t* sent) = 0;

  /// Receives one frame: waits up to timeout_us (0: do not wait; < 0: forever). (By default
  /// a batch of at most one.)
  virtual PortStatus Receive(Frame* frame, int64_t timeout_us);

  /// Receives up to `max` frames: waits up to timeout_us for the first, then takes what is
  /// already queued without waiting. *received = count (>= 1 on kOk).
  virtual PortStatus ReceiveBatch(Frame* frames, size_t max, size_t* received,
                                  int64_t timeout_us) = 0;

  /// Replaces the receive filters (empty: receive every data frame).
  virtual PortStatus SetFilters(const std::vector<Filter>& filters) = 0;

  /// Transport and endpoint: "socketcan:vcan0", "userspace:/run/bus.sock", "loopback:x".
  virtual std::string Name() const = 0;

  /// True if FD frames can be sent and received.
  virtual bool SupportsFd() const = 0;

  /// True if this transport can send error frames (the fault injector's error frames):
  /// loopback, userspace, and SocketCAN on virtual interfaces (vcan).
  virtual bool CanSendErrorFrames() const = 0;

  /// Frames this port lost because it did not read fast enough (receive overflow), if known.
  virtual uint64_t DroppedCount() const = 0;

  /// Text of the last error (errno text, which field was wrong), "" if none.
  const std::string& LastError() const { return last_error_; }

 protected:
  std::string last_error_;
};

/// The longest path a Unix socket address holds (sun_path: 108 bytes with the NUL).
inline constexpr size_t kMaxUnixSocketPathChars = 107;

/// Result of OpenPort.
struct OpenResult {
  std::unique_ptr<Port> port;  ///< the port, or null on failure
  std::string description;     ///< what was opened and, for "auto", why (for summaries)
  std::string error;           ///< why it failed (names the interface / path)
  /// The interface string itself is wrong (an unknown kind, a userspace path missing or
  /// longer than a socket address holds): a usage error, not a bus that failed.
  bool bad_interface = false;
};

/// Opens a port from an interface string:
///   "socketcan:IFACE" or a bare interface name ("vcan0", "can0"): SocketCAN CAN_RAW;
///   "userspace:PATH" ("userspace" alone: options.userspace_path): the userspace bus hub;
///   "loopback:NAME": the in-process bus NAME (created on first use);
///   "shm:PATH": the shared-memory bus whose segment is the file PATH (ShmBus::Interface());
///   "auto" / "auto:IFACE": SocketCAN if IFACE (default options.default_interface) exists
///   and is a CAN interface, else the userspace bus at options.userspace_path; the
///   description says which and why.
OpenResult OpenPort(const std::string& interface, const PortOptions& options = {});

/// True if a network interface `name` exists and is a CAN device (ARPHRD_CAN).
bool SocketCanInterfaceExists(const std::string& name);

}  // namespace halemu::bridge
