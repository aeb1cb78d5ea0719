// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "halemu/bridge/bus_timing.hpp"
#include "halemu/bridge/port.hpp"
#include "halemu/bridge/shm_bus.hpp"
#include "halemu/bridge/userspace_bus.hpp"
#include "halemu/emu/app/child_process.hpp"
#include "loop_profile.hpp"

/// The firmware link of `halemu run`: the bus between the emulator and the firmware process
/// (SocketCAN, or the userspace hub halemu starts) and the firmware as a child process on it,
/// from choosing the bus to stopping the firmware. The run's loop only sends and receives
/// frames through Port() and asks Alive(); setup failures throw run::SetupError (exit 2).
namespace halemu::emu::run {

/// What the link is built from (RunOptions' bus and firmware fields).
struct FirmwareLinkOptions {
  /// auto[:IFACE] | socketcan:IFACE | IFACE | userspace[:PATH] | shm[:NAME]
  std::string bus = "auto";
  std::string dir;           ///< the run's folder: the default userspace socket goes here
  std::string firmware_path;       ///< the firmware executable
  std::string firmware_config;     ///< its firmware.yaml
  std::string firmware_stderr;     ///< where its stdout and stderr go
  bool lockstep = true;            ///< --sync external (we send SYNC) or internal
  bool classic_frames = false;     ///< the bus profile is classic CAN: --frame-format classic
  bool fd = true;                  ///< the bus profile needs CAN FD frames
  int firmware_sync_timeout_ms = 0;  ///< lockstep: --sync-timeout-ms, 0 = not passed
  std::vector<std::string> firmware_args;  ///< passed through after ours
  int startup_timeout_ms = 5000;   ///< wall time to wait for the firmware's first frame
  /// Shared-memory bus: both sides' receive spin, us (< 0: automatic, PortOptions); the
  /// firmware is told through $HALEMU_SHM_SPIN_US.
  int shm_spin_us = -1;
  /// The hub's time stamps, us (lockstep: simulated time); called on the hub's thread.
  std::function<uint64_t()> clock;
};

/// The longest userspace socket path a Unix socket address holds (sun_path, 108 bytes with
/// its terminating NUL).
inline constexpr size_t kMaxSocketPathChars = bridge::kMaxUnixSocketPathChars;

/// The bus and the firmware process on it.
class FirmwareLink {
 public:
  explicit FirmwareLink(FirmwareLinkOptions options) : opt_(std::move(options)) {}
  ~FirmwareLink();  ///< closes the port, stops the hub, removes a socket folder of ours
  FirmwareLink(const FirmwareLink&) = delete;
  FirmwareLink& operator=(const FirmwareLink&) = delete;

  /// Chooses and opens the bus (auto: vcan0 if it exists, else in lockstep our own
  /// shared-memory bus and in realtime our own userspace hub; an explicit userspace path
  /// longer than kMaxSocketPathChars is refused), opens our port on it. Throws SetupError.
  void OpenBus();
  /// Starts the firmware on the bus (its config must be written). Throws SetupError.
  void StartFirmware();
  /// Waits until the firmware is ready: its first frame (given to on_frame), or on the
  /// userspace bus 500 ms after it connected, or on SocketCAN 1.5 s after it started; throws
  /// SetupError if it ends or (userspace) never connects. Returns early on a signal.
  void WaitReady(const std::function<void(const bridge::Frame&)>& on_frame);
  /// Stops the firmware (SIGTERM, then SIGKILL after grace_ms); the reason the stop was not
  /// clean, "" if it was (or it was not running). Reads its resources first.
  std::string StopFirmware(int grace_ms, bool died_during_run);
  /// Closes the port and the hub, removes our socket folder (idempotent).
  void Close();

  /// Our port on the bus (valid after OpenBus).
  bridge::Port& Port() { return *port_; }
  bool HasPort() const { return port_ != nullptr; }
  /// True while the firmware runs (a syscall: not on every frame).
  bool Alive() { return child_.Running(); }
  /// The child process (its status for summary.json).
  ChildProcess& Child() { return child_; }
  const ChildProcess& Child() const { return child_; }
  bool Started() const { return started_; }

  /// What the firmware and we opened: "userspace:PATH", "socketcan:vcan0".
  const std::string& Interface() const { return interface_; }
  /// The interface name written in can.log ("userspace", "vcan0").
  const std::string& LogInterface() const { return log_iface_; }
  /// Why this bus (for summary.json's bus.description).
  const std::string& Description() const { return description_; }
  /// The firmware's command line after its path.
  const std::string& FirmwareArgs() const { return args_text_; }
  /// "socketcan", "userspace" (summary.json's bus.transport).
  std::string Transport() const;
  /// The firmware's CPU time and peak memory, read just before it was stopped.
  const ProcessResources& Resources() const { return resources_; }

 private:
  FirmwareLinkOptions opt_;
  std::string interface_;
  std::string log_iface_;
  std::string description_;
  std::string socket_dir_;  // a short /tmp folder for the default socket, if used
  std::unique_ptr<bridge::UserspaceBusHub> hub_;
  std::unique_ptr<bridge::ShmBus> shm_;
  /// Members on our own bus now (hub or shared memory), -1 on SocketCAN (unknowable).
  int OwnBusMembers() const;
  std::unique_ptr<bridge::Port> port_;
  ChildProcess child_;
  bool started_ = false;
  std::string args_text_;
  ProcessResources resources_;
};

}  // namespace halemu::emu::run
