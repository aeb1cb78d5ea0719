// SPDX-License-Identifier: MIT
// The 3-D wearer's hands (issue 18, "a grip that can push, pull and let go"): each hand is
// held on a bar, released, or reaching for one; the horizontal front bar for an emergency
// grip. The scenario's `bars` section (docs/scenarios.md) schedules what each hand does; the
// plant realises it (plant_hands.cpp, docs/model.md "Hands: hold, let go, reach").
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace halemu::emu {

/// What a hand does.
enum class GripState : uint8_t {
  kHeld,      ///< closed on its bar: carries the patient's share (parallel bar) or the bar's force
  kReleased,  ///< open, off any bar: carries nothing, the arm hangs on its passive joints
  kReaching,  ///< his arm moving the open hand to a bar; it closes there (kHeld)
};

/// Which bar a hand holds or reaches for.
enum class GripBar : uint8_t {
  kParallel,  ///< its own parallel bar (along x, one each side)
  kFront,     ///< the horizontal front bar (along y, in front of him)
};

/// "held", "released", "reaching".
const char* GripStateName(GripState state);

/// One scheduled change of grip: at `at_s` the hand(s) let go (`release`) or reach for a bar.
struct GripStep {
  double at_s = 0.0;
  bool left = true, right = true;  ///< which hands (`hand: left | right | both`)
  bool release = false;            ///< true: let go; false: reach for `bar`
  GripBar bar = GripBar::kParallel;
  int line = 0;  ///< scenario line (1-based), for messages
};

/// The scenario's `bars` section.
struct BarsSpec {
  /// The horizontal front bar: along y, at height_m, x_m ahead of the ankles (world x).
  bool front_present = false;
  double front_height_m = 0.90;  ///< issue 18: "the horizontal front bar at 90 cm"
  double front_x_m = 0.30;       ///< ahead of the ankle axes, m
  /// Every hand starts held on its parallel bar; then these, in time order.
  std::vector<GripStep> grips;
  /// His arm moving an open hand: spring toward the target, N/m, bounded at reach_force_N.
  double reach_stiffness_N_per_m = 600.0;
  double reach_damping_Ns_per_m = 30.0;
  double reach_force_N = 40.0;
  /// An open hand within this of its target closes on the bar, m.
  double capture_distance_m = 0.02;
};

/// Per hand (left 0, right 1): its grip state and bar.
struct HandGrip {
  GripState state = GripState::kHeld;
  GripBar bar = GripBar::kParallel;
};

/// The schedule of a run: which grip steps have fired by time t. Pure, never throws.
class GripSchedule {
 public:
  explicit GripSchedule(const BarsSpec& spec) : spec_(spec) {}
  /// Both hands held on their parallel bars, no step fired.
  void Reset();
  /// Fires every step with at_s <= t_s not fired yet; returns true for a hand whose
  /// commanded grip changed (`changed[side]`).
  void Update(double t_s, std::array<bool, 2>* changed);
  /// The hand closed on the bar it reached for.
  void Capture(int side) { hands_[static_cast<std::size_t>(side)].state = GripState::kHeld; }
  const HandGrip& Hand(int side) const { return hands_[static_cast<std::size_t>(side)]; }

 private:
  BarsSpec spec_;
  std::size_t next_ = 0;
  std::array<HandGrip, 2> hands_{};
};

}  // namespace halemu::emu
