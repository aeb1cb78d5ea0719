// SPDX-License-Identifier: MIT
#include "halemu/bridge/error_confinement.hpp"

#include <algorithm>

namespace halemu::bridge {

void ErrorConfinement::OnTransmitError() {
  if (bus_off_) return;
  tec_ += 8;
  // bus off when the transmit counter exceeds 255
  if (tec_ > kBusOffLevel) {
    bus_off_ = true;
    recovery_sequences_ = 0;
  }
}

void ErrorConfinement::OnTransmitSuccess() {
  if (!bus_off_ && tec_ > 0) --tec_;
}

void ErrorConfinement::OnReceiveError(bool dominant_after_error_flag) {
  if (bus_off_) return;
  rec_ = std::min(255, rec_ + (dominant_after_error_flag ? 8 : 1));
}

void ErrorConfinement::OnReceiveSuccess() {
  if (bus_off_) return;
  if (rec_ > 127) {
    rec_ = 119;
  } else if (rec_ > 0) {
    --rec_;
  }
}

bool ErrorConfinement::OnRecessiveSequences(int sequences) {
  if (!bus_off_) return false;
  recovery_sequences_ += sequences;
  if (recovery_sequences_ < kRecoverySequences) return false;
  // recovered: counters cleared, error active
  bus_off_ = false;
  tec_ = 0;
  rec_ = 0;
  recovery_sequences_ = 0;
  return true;
}

ErrorState ErrorConfinement::state() const {
  if (bus_off_) return ErrorState::kBusOff;
  if (tec_ >= kPassiveLevel || rec_ >= kPassiveLevel) return ErrorState::kErrorPassive;
  return ErrorState::kErrorActive;
}

Frame ErrorConfinement::StateFrame() const {
  Frame f;
  f.flags = kFrameError;
  f.len = 8;
  f.id = kErrorCounters | (bus_off_ ? kErrorBusOff : kErrorController);
  if (!bus_off_) {
    uint8_t status = 0;
    if (tec_ >= kPassiveLevel) {
      status |= kControllerTxPassive;
    } else if (tec_ >= kWarningLevel) {
      status |= kControllerTxWarning;
    }
    if (rec_ >= kPassiveLevel) {
      status |= kControllerRxPassive;
    } else if (rec_ >= kWarningLevel) {
      status |= kControllerRxWarning;
    }
    f.data[1] = status != 0 ? status : kControllerActive;
  }
  f.data[6] = static_cast<uint8_t>(std::min(tec_, 255));
  f.data[7] = static_cast<uint8_t>(std::min(rec_, 255));
  return f;
}

uint64_t BusOffRecoveryNs(uint32_t bitrate_bps) {
  const uint64_t bits = static_cast<uint64_t>(ErrorConfinement::kRecoverySequences) * 11U;
  return (bits * 1000000000ULL + bitrate_bps - 1) / bitrate_bps;
}

}  // namespace halemu::bridge
