// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include "halemu/bridge/error_confinement.hpp"
#include "halemu/bridge/frame.hpp"

/// Bus faults (docs/faults.md, rows B1-B9): a pure stage between a node and the bus that
/// loses, holds, repeats, reorders, corrupts, re-labels or re-sizes the frames of one
/// identifier, destroys transmission attempts with error frames (ISO 11898-1 fault
/// confinement up to bus off) or starves every frame behind a babbling node. No I/O, no
/// clock (the caller passes time in), every random choice from the seed it is given.
namespace halemu::bridge {

/// What a rule does to the frames it matches.
enum class BusFaultKind : uint8_t {
  kDrop,         ///< lose `count` consecutive frames from the activation (0: every frame)
  kDelay,        ///< hold every frame `delay_us`, then release it
  kDuplicate,    ///< each frame twice
  kReorder,      ///< frames swapped in pairs, one out per one in: n1 n0 n3 n2 ...
  kStale,        ///< after each frame, the one of `age_frames` frames ago again
  kCorrupt,      ///< `bits` random payload bits flipped, with `probability` per frame
  kMasquerade,   ///< sent under identifier `as_id` instead
  kBadDlc,       ///< sent with `dlc` bytes (cut, or zero-padded to a valid length)
  kErrorFrames,  ///< each transmission attempt destroyed with `probability` (B8)
  kBabble,       ///< a node floods with `flood_id`: every frame with a higher id starves
};

/// One fault on one identifier.
struct BusFaultRule {
  BusFaultKind kind = BusFaultKind::kDrop;
  uint32_t match_id = 0;           ///< identifier of the frames it acts on (kBabble: unused)
  uint32_t count = 0;              ///< kDrop: frames to lose, 0 = all while active
  uint64_t delay_us = 0;           ///< kDelay
  uint32_t age_frames = 4;         ///< kStale: 1..15
  uint32_t bits = 1;               ///< kCorrupt: bits to flip, 1..16
  double probability = 1.0;        ///< kCorrupt, kErrorFrames: per frame / per attempt, 0..1
  uint32_t as_id = 0;              ///< kMasquerade
  uint8_t dlc = 0;                 ///< kBadDlc: 0..64
  uint32_t flood_id = 1;           ///< kBabble: the babbler's identifier
  uint32_t bitrate_bps = 1000000;  ///< kErrorFrames: nominal rate (bus-off recovery time)
  /// kErrorFrames: the controller's automatic restart after bus off, us (SocketCAN
  /// restart-ms); never shorter than the ISO minimum of 128 x 11 recessive bits.
  uint64_t restart_us = 0;
};

/// A fault-confinement state change of a rule's node (kErrorFrames), for the run summary.
struct BusStateChange {
  uint64_t t_us = 0;
  int rule = 0;
  ErrorState state = ErrorState::kErrorActive;
  int tec = 0;
};

/// Counters of one rule.
struct BusFaultStats {
  uint64_t matched = 0;       ///< frames of its identifier offered while active
  uint64_t affected = 0;      ///< frames it lost, changed, held or repeated
  uint64_t error_frames = 0;  ///< kErrorFrames: destroyed attempts
};

/// The stage. Rules are added before the run and switched on and off by the injector.
class BusFaultStage {
 public:
  /// seed: every random choice (which frame, which bit) comes from it.
  explicit BusFaultStage(uint64_t seed = 0);
  /// Adds a rule (inactive); returns its index.
  int AddRule(const BusFaultRule& rule);
  /// Switches rule `index` on or off at t_us (a drop count restarts at each activation;
  /// frames still held by a delay or reorder are released when they are due / at once).
  void SetActive(int index, bool active, uint64_t t_us);
  bool Active(int index) const { return rules_[static_cast<size_t>(index)].active; }
  /// True when any rule is active.
  bool AnyActive() const;
  /// A frame handed to the bus at t_us: appends to *out what goes on the bus now, in order
  /// (nothing, the frame, a changed frame, two frames, error frames before it).
  void Offer(const Frame& frame, uint64_t t_us, std::vector<Frame>* out);
  /// Held frames due at t_us or earlier (delay), appended to *out in the order held.
  void Release(uint64_t t_us, std::vector<Frame>* out);
  /// True while an active babbler starves a frame of identifier `id` (its id is higher).
  bool Starved(uint32_t id) const;
  const BusFaultStats& Stats(int index) const { return rules_[static_cast<size_t>(index)].stats; }
  /// Every fault-confinement state change so far (kErrorFrames rules).
  const std::vector<BusStateChange>& StateChanges() const { return state_changes_; }
  /// Rules added.
  int RuleCount() const { return static_cast<int>(rules_.size()); }

 private:
  struct Held {
    uint64_t due_us;
    Frame frame;
  };
  struct State {
    BusFaultRule rule;
    bool active = false;
    uint32_t dropped = 0;
    bool have_held = false;  // kReorder
    Frame held{};
    int reorder_phase = 0;
    std::array<Frame, 16> history{};  // kStale
    uint32_t history_count = 0;
    ErrorConfinement confinement;  // kErrorFrames
    uint64_t bus_off_until_us = 0;
    BusFaultStats stats;
  };
  uint64_t Next();
  double Uniform();
  void ApplyRule(State& s, int index, const Frame& frame, uint64_t t_us, std::vector<Frame>* out);

  uint64_t rng_;
  std::vector<State> rules_;
  std::deque<Held> held_;
  std::vector<BusStateChange> state_changes_;
};

/// The smallest valid payload length >= len for the frame kind (classic: at most 8).
uint8_t ValidLengthAtLeast(bool fd, uint8_t len);

}  // namespace halemu::bridge
