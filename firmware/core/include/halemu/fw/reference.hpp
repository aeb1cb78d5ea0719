// SPDX-License-Identifier: MIT
#pragma once

/// Knee reference trajectories from a centre-of-gravity height profile (docs/controller.md,
/// "Knee reference"). The hip height above the ankle, l1 + l2 cos(theta_knee) with the shank
/// upright, follows a minimum-jerk (quintic) profile between its start and end values; the
/// knee angle is its inverse. The duration is stretched in advance so the knee speed never
/// exceeds the limit.
namespace halemu::fw {

/// A planned knee trajectory (one transfer).
struct KneeTrajectory {
  float start_rad = 0.0F;    ///< knee angle at t = 0
  float end_rad = 0.0F;      ///< knee angle at t >= duration
  float duration_s = 1.0F;   ///< time from start to end, s (> 0)
};

/// Knee reference at one instant.
struct KneeSample {
  float angle_rad = 0.0F;    ///< reference angle
  float speed_rad_s = 0.0F;  ///< its time derivative
};

/// Normalised COG height h(u) in [0, 1] for progress u in [0, 1]: 10u^3 - 15u^4 + 6u^5.
float CogHeightProfile(float u);

/// Knee angle at progress u (0..1) of a trajectory from start to end (both in [0, pi)).
float KneeAtProgress(float start_rad, float end_rad, float u);

/// Plans a transfer from `start_rad` to `end_rad` lasting `nominal_period_s`, or longer if
/// needed so that the peak knee speed stays at or below `speed_max_rad_s` (> 0).
KneeTrajectory PlanKneeTrajectory(float start_rad, float end_rad, float nominal_period_s,
                                  float speed_max_rad_s);

/// Reference at time `t_s` since the start (clamped to [0, duration]).
KneeSample SampleKneeTrajectory(const KneeTrajectory& trajectory, float t_s);

}  // namespace halemu::fw
