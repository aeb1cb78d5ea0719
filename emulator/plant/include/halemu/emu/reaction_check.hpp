// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "halemu/emu/plant.hpp"

/// The reaction the firmware states on the bus against what the suit and the body do
/// (oracle verdict `reaction_performed`, docs/outputs.md): the statement is the one a
/// therapist reads off the monitor, so it must be what is happening.
namespace halemu::emu {

/// The firmware's REACTION signal (telemetry frame 0x600, DBC VAL_ 1536 REACTION).
enum class StatedReaction : int {
  kUnknown = -1,  ///< no telemetry yet
  kNone = 0,
  kInhibitStart = 1,
  kHold = 2,
  kTorqueOff = 3,
  kLower = 4,
  kReturnToSeat = 5,  ///< a rise that did not arrive over his feet, lowered back (issue 20)
};

/// The DBC's name of a reaction ("HOLD"), "?" for a value outside it.
const char* StatedReactionName(int reaction);

/// Thresholds of the check (fixed; docs/outputs.md, `reaction_performed`).
struct ReactionCheckParams {
  /// A unit whose true joint torque (motor + gear, after any fault) is below this is off;
  /// above the gear friction (0.3 N m Coulomb + 0.05 N m s/rad) at any joint speed < 30 rad/s.
  double unit_off_Nm = 2.0;
  /// Debounce of every rule: a mismatch must last this long (the current loop's decay and
  /// one telemetry frame of lag are ~5 ms).
  double debounce_s = 0.05;
  /// HOLD: the pelvis moving faster than this (any direction) is not held ...
  double hold_max_speed_mps = 0.1;
  /// ... once this long after HOLD was first stated (the body brought to rest from a rise or
  /// a descent: ~0.3 s at their 0.2 m/s peak speeds).
  double hold_settle_s = 0.5;
  /// LOWER: judged while the pelvis goes down faster than this (at rest he is not being
  /// lowered: the lowering's end, resting on the seat's edge with the seat under 50 N).
  double lower_min_descent_mps = 0.02;
};

/// Watches one run. Judged only while he is off the seat (the seat carries less than
/// seat_contact_N): seated every reaction is harmless and a latched TORQUE_OFF may meet a
/// unit still holding his seated legs. Rules, each a mismatch after debounce_s:
/// - HOLD: no hip or knee unit delivering torque (all four below unit_off_Nm), or, after
///   hold_settle_s, the pelvis moving faster than hold_max_speed_mps;
/// - LOWER: neither knee unit enabled and delivering torque while the pelvis goes down
///   (faster than lower_min_descent_mps): no lowering is controlled without one, and a unit
///   its own watchdog has (braking or holding, reported disabled) is not controlled by the
///   firmware that states the lowering;
/// - TORQUE_OFF: some unit delivering more than unit_off_Nm plus its gear friction.
/// NONE, INHIBIT_START and no telemetry: nothing is stated about the units, nothing judged.
class ReactionCheck {
 public:
  explicit ReactionCheck(double seat_contact_N, const ReactionCheckParams& params = {});
  /// One period's truth and the reaction the firmware stated in it.
  void Observe(const PlantTruth& truth, int reaction);
  /// Time of mismatch beyond the debounce, s (0: every stated reaction performed).
  double MismatchS() const { return mismatch_s_; }
  /// Periods in which some reaction was judged.
  int JudgedPeriods() const { return judged_periods_; }
  /// The first mismatch: when (NaN: none) and what ("HOLD stated, hip and knee units off").
  double FirstMismatchS() const { return first_mismatch_s_; }
  const std::string& FirstMismatch() const { return first_mismatch_; }

 private:
  double seat_contact_N_;
  ReactionCheckParams p_;
  bool first_ = true;
  double last_t_s_ = 0.0;
  int last_reaction_ = -1;
  double stated_since_s_ = 0.0;  // when the current reaction was first stated
  double timer_s_ = 0.0;         // how long the current mismatch has lasted
  double mismatch_s_ = 0.0;
  int judged_periods_ = 0;
  double first_mismatch_s_;
  std::string first_mismatch_;
};

}  // namespace halemu::emu
