// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

/// The safety hoist: a slack sling from an overhead anchor to the pelvis.
namespace halemu::emu {

/// Parameters of the sling. The rope's rest length is anchor_z - engage_height: it goes taut
/// only when the attachment point is farther from the anchor than a point at engage_height
/// straight below it, i.e. when the pelvis has fallen below the seat (or far out of place).
struct HoistParams {
  bool present = true;
  double anchor_x_m = -0.20;       ///< anchor x, world (ankle axis at x = 0 at reset)
  double anchor_z_m = 2.20;        ///< anchor height, m
  double engage_height_m = 0.40;   ///< attachment height below the anchor where it goes taut
  double stiffness_N_per_m = 2.0e4;  ///< sling stiffness once taut, > 0
  double damping_Ns_per_m = 1.0e3;   ///< sling damping once taut, >= 0
  /// Attachment point in the root link frame, m.
  Eigen::Vector3d attach_in_root_m{0.0, 0.0, 0.10};
};

/// The sling's pull on the body.
struct HoistForce {
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();  ///< on the body, world, N
  double tension_N = 0.0;  ///< >= 0
  double stretch_m = 0.0;  ///< length beyond rest, m (<= 0 slack)
};

/// Tension-only spring-damper: with L = |anchor - p|, L0 = anchor_z - engage_height,
/// T = max(0, k (L - L0) + c dL/dt) when L > L0, else 0; the force pulls p toward the anchor.
/// p_W, v_W: attachment point position and velocity, world.
HoistForce HoistSling(const HoistParams& params, const Eigen::Vector3d& p_W,
                      const Eigen::Vector3d& v_W);

}  // namespace halemu::emu
