// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "halemu/fw/controller.hpp"

/// What the stages of one Step share: the period's derived sensor data, the reaction plan,
/// and the small helpers every stage uses. Internal to the core (namespace step); the
/// stages are split one idea per file (sensor_stage, supervisor, intention,
/// transfer_reference, control_law), and Step (controller.cpp) calls them in order.
namespace halemu::fw::step {

inline constexpr float kPi = 3.14159265359F;
inline constexpr float kUsToS = 1.0e-6F;

/// Faults that only forbid the next start: the signals are not used by the control law of
/// phases 1-4 (accelerometer) or the check only concerns the seated start (self-test).
inline constexpr uint32_t kStartOnlyFaults =
    kFaultAccelTimeout | kFaultAccelMagnitude | kFaultTrunkConsistency | kFaultSelfTest;
/// Faults that make the COP unusable.
inline constexpr uint32_t kCopFaults =
    kFaultShoeTimeout | kFaultFrfRange | kFaultFrfPlausibility;
/// Faults that in phase 4 stop the decay and hold (everything else lets the decay finish).
inline constexpr uint32_t kSeatingHoldFaults = kFaultDescentOverrun;

/// `x` limited to [lo, hi].
inline float Clamp(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
/// |x|.
inline float Abs(float x) { return x < 0.0F ? -x : x; }
/// x is neither NaN nor infinite.
inline bool Finite(float x) { return std::isfinite(x); }
/// The mask bit of joint or side `i`.
inline uint8_t Bit(int i) { return static_cast<uint8_t>(1U << static_cast<unsigned>(i)); }

/// Moves `x` towards `target` by at most `step`.
inline float Slew(float x, float target, float step) {
  return x + Clamp(target - x, -step, step);
}

/// Model hip height above the ankle axis, mean of the legs: l1 cos(phi1) + l2 cos(phi2), m.
float HipHeight(const Params& p, const std::array<float, kNumJoints>& angle_rad);

/// Sign of each joint type in the pot chain's trunk angle, ankle - knee + hip (hip, knee, ankle).
inline constexpr std::array<float, kJointsPerLeg> kChainSign{1.0F, -1.0F, 1.0F};

/// One leg's pot chain, ankle - knee + hip: the trunk angle with that foot flat (kChainSign's
/// sum, written out in this order wherever it is taken).
inline float PotChainRad(const std::array<float, kNumJoints>& angle_rad, int side) {
  return angle_rad[JointIndex(side, kAnkle)] - angle_rad[JointIndex(side, kKnee)] +
         angle_rad[JointIndex(side, kHip)];
}

/// What the sensor stage derives for the rest of the period.
struct Derived {
  std::array<float, kNumJoints> angle_rad{};    // substituted where a pot is lost
  std::array<bool, kNumJoints> angle_ok{};      // own or substituted angle available
  std::array<bool, kNumJoints> own_angle{};     // own pot valid
  std::array<float, kNumJoints> speed_rad_s{};
  CopEstimate cop{};
  bool cop_ok = false;                          // both shoes healthy and enough load
  float x_cop_speed_mps = 0.0F;
  std::array<float, kNumSides> com_x_m{};        // model CoM (13) in each leg's posture, m
  std::array<float, kNumSides> com_speed_mps{};  // its filtered rate, m/s
  float pots_trunk_rad = 0.0F;
  uint32_t active_bits = 0;                     // conditions present this period (unlatched)
  uint8_t active_joint_mask = 0;
  uint8_t active_unit_mask = 0;                 // of those, faults of the unit itself
  uint8_t active_shoe_mask = 0;
};

/// The reactions implied by the latched faults in the current phase.
struct ReactionPlan {
  Reaction reaction = Reaction::kNone;
  bool hold = false;
  bool torque_off = false;
  bool inhibit_start = false;
  bool lower = false;  ///< the hold lowers him onto the seat (phases 1 and 3)
  uint8_t joint_off_mask = 0;
};

/// (6) the mean knee at the descent target's seated angle, or (6') the model hip height back
/// within seat_height_margin_m of its height when the seat was learnt: where the seat should be.
bool NearSeat(const Params& p, const Derived& d, const State& s);

/// Both shoes give a load this period.
bool ShoesHealthy(const Derived& d, const State& s);

/// The seat carries him: both shoes healthy and their pads' sum seat_frf_drop_fraction of his
/// weight below `most_N`, the most they carried since the seat was looked for. A posture alone
/// is no evidence: without a chair the descent reaches the seat's height too.
bool SeatCarries(const Params& p, const Derived& d, const State& s, float most_N);

/// The model CoM (13) of the current posture (mean of the legs), from the ankle axis, m.
float MeanModelCom(const Params& p, const Derived& d);

/// Where his weight is along the feet during a rise, from the ankle axis, m: the measured COP
/// once the feet carry rise_cop_min_load_fraction of m g (then it is his CoM's ground
/// projection, quasi-statically), the model CoM (13) before that or with the COP lost.
float ArrivalX(const Params& p, const Derived& d);

}  // namespace halemu::fw::step
