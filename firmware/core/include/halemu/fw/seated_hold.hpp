// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/fw/params.hpp"
#include "halemu/fw/types.hpp"

/// Phase 0's seated hold (docs/controller.md, "The seated hold"): once the start-up
/// self-test has passed with no fault, each joint is held gently near the angle it had when
/// the hold began (its reference follows his posture slowly and stays inside the seated
/// window), on top of the knee spring's cancellation. It keeps a wearer seated where the
/// suit's knee spring would straighten his legs, without resisting the deliberate lean that
/// conveys his wish to stand (its torque is bounded per joint). Under a fault in phase 0 it
/// is the seated safe state, its angles frozen (SeatedHoldMode::kFrozen).
namespace halemu::fw {

/// The hold's state (State::seated_hold).
struct SeatedHoldState {
  bool active = false;                         ///< holding (phase 0, self-test passed, no fault)
  std::array<float, kNumJoints> ref_rad{};     ///< the angle each joint is held near, rad
  /// the hold's torque in the last period it was active, N m (phase 1 blends it out)
  std::array<float, kNumJoints> last_tau_Nm{};
};

/// What the hold does this period (UpdateSeatedHold).
enum class SeatedHoldMode : uint8_t {
  kOff = 0,     ///< not holding (not phase 0, self-test not passed, or the hold switched off)
  kFollow = 1,  ///< holding, the held angles following his posture slowly (no fault)
  /// phase 0's protective stop (a fault latched, docs/safety.md "Phase 0's safe state"):
  /// holding with the held angles frozen where they are (a hold not yet begun begins at his
  /// posture, inside the window, and stays there)
  kFrozen = 2,
};

/// Advances the hold by dt_us. kFollow (phase 0, self-test passed, no fault, the hold
/// switched on) starts it at the angles `angle_rad` (clamped into the seated window less
/// seated_hold_window_margin_rad) and then lets each reference follow the angle with the
/// time constant seated_hold_follow_s, inside the same window; kFrozen starts it the same
/// way if it is not active and then keeps the references; kOff ends it.
void UpdateSeatedHold(const Params& p, const std::array<float, kNumJoints>& angle_rad,
                      uint32_t dt_us, SeatedHoldMode mode, SeatedHoldState* hold);

/// The hold's torque on every joint: kp (ref - q) - kd qd per joint type, each bounded by
/// seated_hold_max_Nm; all zero when the hold is not active (last_tau_Nm keeps the last
/// active period's torques). (The knee spring's
/// cancellation is the seated output's own, SeatedTorque.)
std::array<float, kNumJoints> SeatedHoldTorque(const Params& p, SeatedHoldState* hold,
                                               const std::array<float, kNumJoints>& angle_rad,
                                               const std::array<float, kNumJoints>& speed_rad_s);

}  // namespace halemu::fw
