// SPDX-License-Identifier: MIT
#include "halemu/emu/reaction_check.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace halemu::emu {

namespace {
/// The gear friction bound a disabled unit may show on a moving joint (PowerUnitParams'
/// defaults: 0.3 N m Coulomb + 0.05 N m s/rad viscous), N m per rad/s above the Coulomb part.
constexpr double kGearViscousNms_per_rad = 0.05;
constexpr double kGearCoulombNm = 0.3;
/// LOWER and RETURN_TO_SEAT both lower him onto the seat with the knees.
bool IsLowering(int reaction) {
  return reaction == static_cast<int>(StatedReaction::kLower) ||
         reaction == static_cast<int>(StatedReaction::kReturnToSeat);
}
}  // namespace

const char* StatedReactionName(int reaction) {
  switch (reaction) {
    case 0:
      return "NONE";
    case 1:
      return "INHIBIT_START";
    case 2:
      return "HOLD";
    case 3:
      return "TORQUE_OFF";
    case 4:
      return "LOWER";
    case 5:
      return "RETURN_TO_SEAT";
    default:
      return "?";
  }
}

ReactionCheck::ReactionCheck(double seat_contact_N, const ReactionCheckParams& params)
    : seat_contact_N_(seat_contact_N),
      p_(params),
      first_mismatch_s_(std::numeric_limits<double>::quiet_NaN()) {}

void ReactionCheck::Observe(const PlantTruth& truth, int reaction) {
  const double t = static_cast<double>(truth.t_us) * 1e-6;
  const double dt = first_ ? 0.0 : t - last_t_s_;
  first_ = false;
  last_t_s_ = t;
  if (reaction != last_reaction_) {
    stated_since_s_ = t;
    last_reaction_ = reaction;
    timer_s_ = 0.0;
  }
  const bool judged = truth.seat_force_N <= seat_contact_N_ &&
                      (reaction == static_cast<int>(StatedReaction::kHold) ||
                       IsLowering(reaction) ||
                       reaction == static_cast<int>(StatedReaction::kTorqueOff));
  if (!judged) {
    timer_s_ = 0.0;
    return;
  }
  ++judged_periods_;
  auto delivering = [&](int unit) {
    return std::abs(truth.tau_applied_Nm[unit]) >= p_.unit_off_Nm;
  };
  std::string what;
  if (reaction == static_cast<int>(StatedReaction::kHold)) {
    const bool any = delivering(0) || delivering(1) || delivering(3) || delivering(4);
    const double speed = truth.pelvis_velocity_mps.norm();
    if (!any) {
      what = "HOLD stated, hip and knee units off";
    } else if (t - stated_since_s_ >= p_.hold_settle_s && speed > p_.hold_max_speed_mps) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "HOLD stated, pelvis moving at %.2f m/s", speed);
      what = buf;
    }
  } else if (IsLowering(reaction)) {
    // (resting on the seat's edge at the lowering's end, the seat under 50 N, the knees
    // handed over to the seated output: nothing is being lowered)
    // (a knee lowers him only as its master commands it: enabled. A unit whose own watchdog
    // has it, braking or holding, reports disabled and may still deliver torque; that is
    // not the firmware's lowering but the units' reaction to its silence)
    auto lowering = [&](int unit) { return truth.unit_enabled[unit] && delivering(unit); };
    if (!lowering(1) && !lowering(4) &&
        truth.pelvis_velocity_mps.z() < -p_.lower_min_descent_mps) {
      what = std::string(StatedReactionName(reaction)) +
             (delivering(1) || delivering(4) ? " stated, no knee unit enabled"
                                             : " stated, both knee units off");
    }
  } else {
    for (int u = 0; u < kNumJoints && what.empty(); ++u) {
      const double friction =
          kGearCoulombNm + kGearViscousNms_per_rad * std::abs(truth.qd_radps[u]);
      if (std::abs(truth.tau_applied_Nm[u]) > p_.unit_off_Nm + friction) {
        what = "TORQUE_OFF stated, " + UnitName(u) + " delivering torque";
      }
    }
  }
  if (what.empty()) {
    timer_s_ = 0.0;
    return;
  }
  timer_s_ += dt;
  if (timer_s_ < p_.debounce_s - 1e-12) return;
  mismatch_s_ += dt;
  if (std::isnan(first_mismatch_s_)) {
    first_mismatch_s_ = t;
    first_mismatch_ = what;
  }
}

}  // namespace halemu::emu
