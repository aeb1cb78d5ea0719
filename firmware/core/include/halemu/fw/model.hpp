// SPDX-License-Identifier: MIT
#pragma once

#include <array>

#include "halemu/fw/params.hpp"

/// The controller's sagittal three-link model (shank, thigh, head-arms-trunk on a flat foot)
/// and the equations derived from it in our sign convention (docs/conventions.md):
/// absolute angles phi1 = theta_ankle, phi2 = theta_ankle - theta_knee,
/// phi3 = theta_ankle - theta_knee + theta_hip; link i's CoM at distance s_i along the link
/// from its lower joint; x forward, z up. Derivations in docs/controller.md.
namespace halemu::fw {

/// Mass properties of a three-link chain (body + suit lumped per link).
struct LinkModel {
  float m1_kg = 0.0F;  ///< link 1 (shank) mass, kg
  float m2_kg = 0.0F;  ///< link 2 (thigh) mass, kg
  float m3_kg = 0.0F;  ///< link 3 (HAT) mass, kg
  float s1_m = 0.0F;   ///< ankle to link-1 CoM, m
  float s2_m = 0.0F;   ///< knee to link-2 CoM, m
  float s3_m = 0.0F;   ///< hip to link-3 CoM, m
  float l1_m = 0.0F;   ///< ankle to knee, m
  float l2_m = 0.0F;   ///< knee to hip, m
};

/// Joint angles of one leg, rad (flexion positive).
struct LegAngles {
  float hip_rad = 0.0F;
  float knee_rad = 0.0F;
  float ankle_rad = 0.0F;
};

/// Whole-body model for the COP (13)-(14): both legs' links summed, the whole HAT, suit
/// included (both legs assumed in the same posture).
LinkModel WholeBodyModel(const Params& params);

/// One leg's model for gravity compensation (15)-(17): that leg's shank and thigh (body +
/// suit) and `hat_share` (0..1) of the HAT + waist mass.
LinkModel LegModel(const Params& params, float hat_share);

/// (13), corrected: horizontal CoM position of the chain from the ankle axis, m, which the
/// quasi-static COP equals.
float ModelCop(const LinkModel& model, const LegAngles& angles);

/// Result of the COP model's inverse.
struct HipFromCop {
  float hip_rad = 0.0F;    ///< hip angle that puts the model CoM at the request (or nearest)
  bool saturated = false;  ///< no exact solution: the sine was clamped to [-1, 1] or the
                           ///< trunk angle to [trunk_min, trunk_max]
};

/// (14), corrected: the hip angle that puts ModelCop at `x_cop_m` given ankle and knee,
/// with the trunk angle phi3 limited to [trunk_min_rad, trunk_max_rad] (|phi3| < pi/2).
HipFromCop HipForCop(const LinkModel& model, float ankle_rad, float knee_rad, float x_cop_m,
                     float trunk_min_rad, float trunk_max_rad);

/// Gravity compensation (15)-(17), corrected: the joint torques (flexion positive, N m) that
/// hold the chain still against gravity with the foot on the floor; equal to the gradient of
/// the potential energy with respect to (hip, knee, ankle).
struct GravityTorque {
  float hip_Nm = 0.0F;
  float knee_Nm = 0.0F;
  float ankle_Nm = 0.0F;
};
GravityTorque GravityCompensation(const LinkModel& model, const LegAngles& angles,
                                  float gravity_mps2);

/// The suit's knee spring torque on the knee, N m (extension negative):
/// -r (F0 + k r theta) for theta > 0, else 0 (docs/conventions.md).
float KneeSpringTorque(const Params& params, float knee_rad);

}  // namespace halemu::fw
