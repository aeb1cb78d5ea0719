// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>

#include "halemu/bridge/port.hpp"

/// The shared-memory CAN bus for processes on one host (the lockstep link between halemu and
/// the firmware, docs/firmware-process.md): one memory segment (a memfd) holding a receive
/// ring per member, a robust process-shared lock that gives every frame one bus order, and a
/// futex per member for the wake. A sender writes a batch into every other member's ring
/// under the lock and wakes each receiver once per batch, and only if it sleeps; a receiver
/// spins for a while where a core is free (PortOptions::shm_spin_us), then sleeps on its
/// futex. The process boundary stays: the members are separate processes that can be killed;
/// a receiver sees the bus closed when its creator ends or closes it (checked every 20 ms
/// while waiting), never waits on a dead creator forever. Same semantics as the other
/// transports (port.hpp): not its own frames, filters, FD, error frames, receive overflow
/// counted; at most kShmMaxMembers members.
namespace halemu::bridge {

/// Members a shared-memory bus holds at once.
inline constexpr int kShmMaxMembers = 4;
/// Frames a member's receive ring holds before the next frame to it is lost (counted).
inline constexpr int kShmRingFrames = 1024;

/// A shared-memory bus created by this process.
class ShmBus {
 public:
  /// Creates a bus segment named `name` (the memfd's name, for diagnosis). Null with *error
  /// if it cannot.
  static std::unique_ptr<ShmBus> Create(const std::string& name, std::string* error);
  /// Marks the bus closed (every member's receive then reports kClosed) and unmaps it.
  ~ShmBus();
  ShmBus(const ShmBus&) = delete;
  ShmBus& operator=(const ShmBus&) = delete;

  /// What another process opens it by: "shm:/proc/PID/fd/N" (OpenPort).
  std::string Interface() const;
  /// The segment's file descriptor (inherited by a child only if its close-on-exec flag is
  /// cleared; the /proc path works without).
  int fd() const { return fd_; }
  /// Members joined now (ports open on the bus, in any process).
  int Members() const;

 private:
  ShmBus(int fd, void* base);
  int fd_ = -1;
  void* base_ = nullptr;
};

}  // namespace halemu::bridge
