// SPDX-License-Identifier: MIT
#include "halemu/fw/seated_hold.hpp"

namespace halemu::fw {

namespace {

float ClampF(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

/// The angle inside the seated window less the margin (a margin wider than half the
/// window leaves its middle).
float InWindow(const Params& p, int joint, float angle_rad) {
  const int type = joint % kJointsPerLeg;
  float lo = p.seated_min_rad[type] + p.seated_hold_window_margin_rad;
  float hi = p.seated_max_rad[type] - p.seated_hold_window_margin_rad;
  if (lo > hi) lo = hi = 0.5F * (p.seated_min_rad[type] + p.seated_max_rad[type]);
  return ClampF(angle_rad, lo, hi);
}

}  // namespace

void UpdateSeatedHold(const Params& p, const std::array<float, kNumJoints>& angle_rad,
                      uint32_t dt_us, SeatedHoldMode mode, SeatedHoldState* hold) {
  if (mode == SeatedHoldMode::kOff) {
    hold->active = false;
    return;
  }
  if (!hold->active) {
    hold->active = true;
    for (int j = 0; j < kNumJoints; ++j) hold->ref_rad[j] = InWindow(p, j, angle_rad[j]);
    return;
  }
  // (a protective stop: the references stand)
  if (mode == SeatedHoldMode::kFrozen) return;
  // first order towards where he is (exact for a constant angle over the period)
  const float dt_s = static_cast<float>(dt_us) * 1.0e-6F;
  const float alpha = dt_s / (p.seated_hold_follow_s + dt_s);
  for (int j = 0; j < kNumJoints; ++j) {
    const float target = InWindow(p, j, angle_rad[j]);
    hold->ref_rad[j] += alpha * (target - hold->ref_rad[j]);
  }
}

std::array<float, kNumJoints> SeatedHoldTorque(const Params& p, SeatedHoldState* hold,
                                               const std::array<float, kNumJoints>& angle_rad,
                                               const std::array<float, kNumJoints>& speed_rad_s) {
  std::array<float, kNumJoints> tau{};
  if (!hold->active) return tau;
  for (int j = 0; j < kNumJoints; ++j) {
    const int type = j % kJointsPerLeg;
    const float pd = p.seated_hold_kp_Nm_per_rad[type] * (hold->ref_rad[j] - angle_rad[j]) -
                     p.seated_hold_kd_Nms_per_rad[type] * speed_rad_s[j];
    tau[j] = ClampF(pd, -p.seated_hold_max_Nm[type], p.seated_hold_max_Nm[type]);
  }
  hold->last_tau_Nm = tau;
  return tau;
}

}  // namespace halemu::fw
