// SPDX-License-Identifier: MIT
#pragma once

#include "halemu/bridge/bus_timing.hpp"
#include "halemu/bridge/frame.hpp"
#include "halemu/bridge/protocol.hpp"

/// Glue between the codec's Payload and the transports' Frame, so the firmware's host
/// platform layer and the emulator's devices put protocol frames on the bus the same way.
namespace halemu::bridge {

/// The frame that carries `payload` under `profile`: a classic data frame, or in the FD
/// profile an FD frame with bit-rate switch. t_us is left 0.
inline Frame ToFrame(const Payload& payload, const BusProfile& profile) {
  Frame f;
  f.id = payload.id;
  f.flags = profile.fd ? static_cast<uint8_t>(kFrameFd | kFrameBrs) : uint8_t{0};
  f.len = payload.dlc;
  for (uint8_t i = 0; i < payload.dlc && i < kClassicMaxLen; ++i) f.data[i] = payload.data[i];
  return f;
}

/// True if `frame` can be a protocol frame at all: an 11-bit data frame (classic or FD), not
/// an error or remote frame. Pass frame.id, frame.data, frame.len to the Unpack functions,
/// which then check identifier, length, E2E, ranges and counters.
inline bool IsProtocolCandidate(const Frame& frame) {
  return (frame.flags & (kFrameError | kFrameRemote | kFrameExtended)) == 0;
}

}  // namespace halemu::bridge
