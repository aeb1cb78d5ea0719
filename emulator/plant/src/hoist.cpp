// SPDX-License-Identifier: MIT
#include "halemu/emu/hoist.hpp"

#include <algorithm>

namespace halemu::emu {

HoistForce HoistSling(const HoistParams& params, const Eigen::Vector3d& p_W,
                      const Eigen::Vector3d& v_W) {
  HoistForce out;
  if (!params.present) return out;
  // rope geometry in the sagittal plane (the anchor has y = p's y: one sling per side pair)
  const Eigen::Vector3d anchor(params.anchor_x_m, p_W.y(), params.anchor_z_m);
  const Eigen::Vector3d d = anchor - p_W;
  const double length = d.norm();
  const double rest = params.anchor_z_m - params.engage_height_m;
  out.stretch_m = length - rest;
  if (out.stretch_m <= 0.0 || length <= 0.0) return out;
  // tension-only spring-damper along the rope
  const Eigen::Vector3d u = d / length;  // toward the anchor
  const double lengthening_rate = -u.dot(v_W);
  out.tension_N = std::max(0.0, params.stiffness_N_per_m * out.stretch_m +
                                    params.damping_Ns_per_m * lengthening_rate);
  out.force_W = out.tension_N * u;
  return out;
}

}  // namespace halemu::emu
