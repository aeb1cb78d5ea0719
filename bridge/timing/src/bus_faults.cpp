// SPDX-License-Identifier: MIT
#include "halemu/bridge/bus_faults.hpp"

#include <algorithm>
#include <cstring>

namespace halemu::bridge {

namespace {
/// Attempts per frame before the stage gives up on it (a node in bus off stops earlier).
constexpr int kMaxAttempts = 64;
/// The error flag on the wire as receivers report it (SocketCAN: protocol violation, bus
/// error).
Frame BusErrorFrame(uint64_t t_us) {
  Frame e;
  e.id = kErrorProtocol | kErrorBusError;
  e.flags = kFrameError;
  e.len = 8;
  e.t_us = t_us;
  return e;
}
}  // namespace

uint8_t ValidLengthAtLeast(bool fd, uint8_t len) {
  if (!fd) return std::min<uint8_t>(len, kClassicMaxLen);
  static const uint8_t kFd[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (uint8_t l : kFd) {
    if (l >= len) return l;
  }
  return kFdMaxLen;
}

BusFaultStage::BusFaultStage(uint64_t seed) : rng_(seed ^ 0x6A09E667F3BCC909ULL) {}

uint64_t BusFaultStage::Next() {
  // SplitMix64: portable, one 64-bit word per call
  uint64_t z = (rng_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

double BusFaultStage::Uniform() { return static_cast<double>(Next() >> 11U) * 0x1.0p-53; }

int BusFaultStage::AddRule(const BusFaultRule& rule) {
  State s;
  s.rule = rule;
  rules_.push_back(s);
  return static_cast<int>(rules_.size()) - 1;
}

void BusFaultStage::SetActive(int index, bool active, uint64_t t_us) {
  State& s = rules_[static_cast<size_t>(index)];
  if (active == s.active) return;
  s.active = active;
  if (active) {
    s.dropped = 0;
    s.history_count = 0;
    return;
  }
  // a frame held for a swap goes out now; a node in bus off recovers on its own time
  if (s.have_held) {
    held_.push_back(Held{t_us, s.held});
    s.have_held = false;
  }
}

bool BusFaultStage::AnyActive() const {
  return std::any_of(rules_.begin(), rules_.end(), [](const State& s) { return s.active; });
}

bool BusFaultStage::Starved(uint32_t id) const {
  for (const State& s : rules_) {
    if (s.active && s.rule.kind == BusFaultKind::kBabble && id > s.rule.flood_id) return true;
  }
  return false;
}

void BusFaultStage::Offer(const Frame& frame, uint64_t t_us, std::vector<Frame>* out) {
  // a frame behind a babbler never wins arbitration
  if (!frame.IsError() && Starved(frame.id)) {
    for (State& s : rules_) {
      if (s.active && s.rule.kind == BusFaultKind::kBabble) ++s.stats.affected;
    }
    return;
  }
  // every active rule in turn, on what the previous ones made of the frame
  std::vector<Frame> current{frame};
  for (size_t i = 0; i < rules_.size(); ++i) {
    State& s = rules_[i];
    if (!s.active || s.rule.kind == BusFaultKind::kBabble) continue;
    std::vector<Frame> next;
    for (const Frame& f : current) {
      if (f.IsError() || f.id != s.rule.match_id) {
        next.push_back(f);
        continue;
      }
      ++s.stats.matched;
      ApplyRule(s, static_cast<int>(i), f, t_us, &next);
    }
    current.swap(next);
  }
  out->insert(out->end(), current.begin(), current.end());
}

void BusFaultStage::ApplyRule(State& s, int index, const Frame& frame, uint64_t t_us,
                              std::vector<Frame>* out) {
  const BusFaultRule& r = s.rule;
  switch (r.kind) {
    case BusFaultKind::kDrop:
      // lose the first `count` frames after the activation (0: all)
      if (r.count == 0 || s.dropped < r.count) {
        ++s.dropped;
        ++s.stats.affected;
        return;
      }
      out->push_back(frame);
      return;
    case BusFaultKind::kDelay:
      held_.push_back(Held{t_us + r.delay_us, frame});
      ++s.stats.affected;
      return;
    case BusFaultKind::kDuplicate:
      out->push_back(frame);
      out->push_back(frame);
      ++s.stats.affected;
      return;
    case BusFaultKind::kReorder:
      // pairs swapped, one frame out per frame in: n0 is held, then n1, n0, n3, n2, ...
      // (only the very first frame leaves a gap)
      if (!s.have_held) {
        s.held = frame;
        s.have_held = true;
        s.reorder_phase = 1;
      } else if (s.reorder_phase == 1) {
        out->push_back(frame);
        s.reorder_phase = 2;
      } else {
        out->push_back(s.held);
        s.held = frame;
        s.reorder_phase = 1;
      }
      ++s.stats.affected;
      return;
    case BusFaultKind::kStale: {
      out->push_back(frame);
      const uint32_t age = std::min<uint32_t>(std::max<uint32_t>(r.age_frames, 1U), 15U);
      if (s.history_count >= age) {
        out->push_back(s.history[(s.history_count - age) % s.history.size()]);
        ++s.stats.affected;
      }
      s.history[s.history_count % s.history.size()] = frame;
      ++s.history_count;
      return;
    }
    case BusFaultKind::kCorrupt: {
      Frame f = frame;
      if (f.len > 0 && Uniform() < r.probability) {
        // distinct bits of the payload, the E2E CRC byte included; the CAN CRC is computed
        // by the sending controller over what it sends, so the frame is delivered
        const uint32_t nbits = static_cast<uint32_t>(f.len) * 8U;
        const uint32_t flips = std::min(r.bits, nbits);
        uint8_t flipped[kFdMaxLen] = {};
        for (uint32_t k = 0; k < flips;) {
          const uint32_t bit = static_cast<uint32_t>(Next() % nbits);
          if ((flipped[bit / 8U] & (1U << (bit % 8U))) != 0) continue;
          flipped[bit / 8U] = static_cast<uint8_t>(flipped[bit / 8U] | (1U << (bit % 8U)));
          ++k;
        }
        for (uint32_t b = 0; b < f.len; ++b)
          f.data[b] = static_cast<uint8_t>(f.data[b] ^ flipped[b]);
        ++s.stats.affected;
      }
      out->push_back(f);
      return;
    }
    case BusFaultKind::kMasquerade: {
      Frame f = frame;
      f.id = r.as_id;
      out->push_back(f);
      ++s.stats.affected;
      return;
    }
    case BusFaultKind::kBadDlc: {
      Frame f = frame;
      const uint8_t len = ValidLengthAtLeast(f.IsFd(), r.dlc);
      for (uint8_t b = f.len; b < len; ++b) f.data[b] = 0;
      f.len = len;
      out->push_back(f);
      ++s.stats.affected;
      return;
    }
    case BusFaultKind::kErrorFrames: {
      // bus off: silent until the recovery (128 x 11 recessive bits) has passed
      ErrorConfinement& c = s.confinement;
      if (c.state() == ErrorState::kBusOff) {
        if (t_us < s.bus_off_until_us) {
          ++s.stats.affected;
          return;
        }
        c.OnRecessiveSequences(ErrorConfinement::kRecoverySequences);
        state_changes_.push_back(BusStateChange{t_us, index, c.state(), c.tec()});
      }
      // each attempt destroyed with the probability: an error flag, TEC + 8, a retry
      for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
        if (Uniform() >= r.probability) {
          c.OnTransmitSuccess();
          out->push_back(frame);
          return;
        }
        const ErrorState before = c.state();
        c.OnTransmitError();
        out->push_back(BusErrorFrame(t_us));
        ++s.stats.error_frames;
        if (c.state() != before) {
          state_changes_.push_back(BusStateChange{t_us, index, c.state(), c.tec()});
          if (c.state() == ErrorState::kBusOff) {
            const uint64_t iso_us = (BusOffRecoveryNs(r.bitrate_bps) + 999U) / 1000U;
            s.bus_off_until_us = t_us + std::max(iso_us, r.restart_us);
            ++s.stats.affected;
            return;
          }
        }
      }
      ++s.stats.affected;  // given up after kMaxAttempts
      return;
    }
    case BusFaultKind::kBabble:
      out->push_back(frame);
      return;
  }
}

void BusFaultStage::Release(uint64_t t_us, std::vector<Frame>* out) {
  // in the order they were held (a constant delay keeps each node's order)
  for (auto it = held_.begin(); it != held_.end();) {
    if (it->due_us <= t_us) {
      out->push_back(it->frame);
      it = held_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace halemu::bridge
