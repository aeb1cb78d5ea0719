// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>

/// The one CAN frame type of the bridge: classic and FD data frames, remote frames and error
/// frames, with a time stamp. Used by every transport (SocketCAN, userspace bus, loopback) and
/// by the bus timing model. Pure C++ (no <linux/can.h>; the SocketCAN adapter converts).
namespace halemu::bridge {

/// Frame::flags bits.
inline constexpr uint8_t kFrameExtended = 1U << 0;  ///< 29-bit identifier
inline constexpr uint8_t kFrameRemote = 1U << 1;    ///< remote transmission request (classic)
inline constexpr uint8_t kFrameFd = 1U << 2;        ///< CAN FD frame
inline constexpr uint8_t kFrameBrs = 1U << 3;       ///< FD: bit-rate switch (data phase fast)
inline constexpr uint8_t kFrameEsi = 1U << 4;       ///< FD: error state indicator of the sender
inline constexpr uint8_t kFrameError = 1U << 5;     ///< error frame: id = error class bits

/// Error classes (Frame::id of an error frame); the values are SocketCAN's CAN_ERR_* of
/// <linux/can/error.h>, and data[] follows its layout (data[1] controller status, data[2..3]
/// protocol violation, data[6..7] TX/RX error counters).
inline constexpr uint32_t kErrorTxTimeout = 0x001;        ///< TX timeout
inline constexpr uint32_t kErrorLostArbitration = 0x002;  ///< lost arbitration
inline constexpr uint32_t kErrorController = 0x004;       ///< controller problems (data[1])
inline constexpr uint32_t kErrorProtocol = 0x008;         ///< protocol violation (data[2], data[3])
inline constexpr uint32_t kErrorTransceiver = 0x010;      ///< transceiver status (data[4])
inline constexpr uint32_t kErrorNoAck = 0x020;            ///< no ACK on transmission
inline constexpr uint32_t kErrorBusOff = 0x040;           ///< bus off
inline constexpr uint32_t kErrorBusError = 0x080;         ///< bus error
inline constexpr uint32_t kErrorRestarted = 0x100;        ///< controller restarted
inline constexpr uint32_t kErrorCounters = 0x200;         ///< TX/RX error counters in data[6..7]
/// Controller status in data[1] of a kErrorController error frame (SocketCAN's
/// CAN_ERR_CRTL_*).
inline constexpr uint8_t kControllerRxWarning = 0x04;  ///< REC reached the warning level (96)
inline constexpr uint8_t kControllerTxWarning = 0x08;  ///< TEC reached the warning level (96)
inline constexpr uint8_t kControllerRxPassive = 0x10;  ///< REC >= 128: error passive
inline constexpr uint8_t kControllerTxPassive = 0x20;  ///< TEC >= 128: error passive
inline constexpr uint8_t kControllerActive = 0x40;     ///< back to error active
/// All error classes.
inline constexpr uint32_t kErrorAll = 0x1FFFFFFF;

/// Largest payload: 8 bytes classic, 64 bytes FD.
inline constexpr uint8_t kClassicMaxLen = 8;
inline constexpr uint8_t kFdMaxLen = 64;

/// One CAN frame.
struct Frame {
  uint32_t id = 0;    ///< identifier (11 or 29 bits, no flag bits); error frames: class bits
  uint8_t flags = 0;  ///< kFrame* bits
  uint8_t len = 0;    ///< payload bytes: classic 0..8; FD 0..8, 12, 16, 20, 24, 32, 48, 64
  uint8_t data[kFdMaxLen] = {};  ///< payload
  uint64_t t_us = 0;  ///< time stamp, us: reception (from the transport) or time of sending

  /// True for an FD frame.
  bool IsFd() const { return (flags & kFrameFd) != 0; }
  /// True for an error frame.
  bool IsError() const { return (flags & kFrameError) != 0; }
  /// True for a 29-bit identifier.
  bool IsExtended() const { return (flags & kFrameExtended) != 0; }
};

/// True if `len` is a valid payload length for the frame kind (FD lengths: 0..8, 12, 16, 20,
/// 24, 32, 48, 64).
bool IsValidLength(bool fd, uint8_t len);

/// Checks a frame for sending: identifier width, length, flag combinations. Returns "" or
/// a message naming the offending field and its allowed range.
std::string ValidateFrame(const Frame& frame);

/// The frame as candump -l writes it after the interface name: "123#DEADBEEF",
/// "1ABCDEF0#..." (extended), "123##1DEADBEEF" (FD, flags nibble: 1 BRS, 2 ESI),
/// "123#R" (remote), "20000004#00..." (error frame: CAN_ERR_FLAG | class).
std::string FormatCandump(const Frame& frame);

/// One candump -l line: "(seconds.micros) IFACE FRAME".
std::string FormatCandumpLine(const Frame& frame, const std::string& iface);

/// Parses FormatCandump's FRAME field (and candump -l lines, when `line` starts with '(').
/// Returns false with *error naming the problem.
bool ParseCandump(const std::string& text, Frame* frame, std::string* error);

}  // namespace halemu::bridge
