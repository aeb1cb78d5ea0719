// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include "halemu/bridge/frame.hpp"

/// ISO 11898-1 fault confinement of one CAN node: transmit and receive error counters, the
/// error-active / error-passive / bus-off states and bus-off recovery. Pure; the emulator's
/// fault injector drives it (B8: error frames -> error-passive -> bus-off) and turns its
/// state changes into SocketCAN-style error frames.
namespace halemu::bridge {

/// Fault confinement state.
enum class ErrorState : uint8_t {
  kErrorActive = 0,   ///< TEC and REC <= 127: sends active error flags
  kErrorPassive = 1,  ///< TEC or REC >= 128: passive error flags, suspend transmission
  kBusOff = 2,        ///< TEC > 255: takes no part in bus activity until recovered
};

/// Counters and state of one node.
class ErrorConfinement {
 public:
  /// Level at which the counters report a warning (SocketCAN's error-warning, 96).
  static constexpr int kWarningLevel = 96;
  /// Counter level of error passive.
  static constexpr int kPassiveLevel = 128;
  /// TEC above this is bus off.
  static constexpr int kBusOffLevel = 255;
  /// Bus-off recovery: this many sequences of 11 consecutive recessive bits.
  static constexpr int kRecoverySequences = 128;

  /// The node sent an error flag as transmitter: TEC += 8 (no change while bus off).
  void OnTransmitError();
  /// A frame of the node was transmitted without error: TEC -= 1 (floor 0).
  void OnTransmitSuccess();
  /// The node detected an error as receiver: REC += 1, or += 8 when it saw a dominant bit
  /// right after its own error flag.
  void OnReceiveError(bool dominant_after_error_flag = false);
  /// The node received a frame without error: REC -= 1 if 1..127; above 127 it is set to
  /// 119 (the standard allows 119..127).
  void OnReceiveSuccess();
  /// While bus off: the node monitored `sequences` more runs of 11 recessive bits. Returns
  /// true when recovery completes (TEC = REC = 0, error active).
  bool OnRecessiveSequences(int sequences);

  /// Current state.
  ErrorState state() const;
  /// Transmit error counter, 0..256+.
  int tec() const { return tec_; }
  /// Receive error counter, 0..255.
  int rec() const { return rec_; }

  /// The SocketCAN error frame that reports the current state, as the kernel sends on a
  /// state change: bus off -> kErrorBusOff; else kErrorController with data[1] = warning /
  /// passive / active bits; always kErrorCounters with data[6] = TEC, data[7] = REC.
  Frame StateFrame() const;

 private:
  int tec_ = 0;
  int rec_ = 0;
  bool bus_off_ = false;
  int recovery_sequences_ = 0;
};

/// Time the ISO minimum bus-off recovery takes at `bitrate_bps` (128 x 11 bits), ns.
uint64_t BusOffRecoveryNs(uint32_t bitrate_bps);

}  // namespace halemu::bridge
