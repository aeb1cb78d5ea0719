// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "halemu/emu/body.hpp"
#include "halemu/emu/physics_backend.hpp"

/// The 3-D wearer of issue 18 (first slice, behind a switch): the planar body's segments
/// (de Leva 1996) and suit parts on a floating pelvis, with per leg the suit's three
/// actuated sagittal joints and the passive hip ab/adduction, hip rotation and subtalar
/// inversion/eversion, and two arms (passive shoulder and elbow) ending in hands. Written as
/// URDF (with <visual> geometry), loaded into the same engine-neutral BodyModel as the planar
/// body (passive joints: joint_index -1 with a PassiveJointLaw), built by the Bullet, ODE and
/// MuJoCo backends with RootJoint::kFloating. Model, figures and sources: docs/model.md, "The 3-D
/// body".
namespace halemu::emu {

/// A passive joint's law and its end stops (the link's lower_rad / upper_rad), radians.
struct PassiveJointSpec {
  PassiveJointLaw law;
  double lower_rad = 0.0;
  double upper_rad = 0.0;
};

/// Everything that defines the 3-D wearer. Angles: abduction, internal rotation, inversion,
/// shoulder and elbow flexion positive (docs/model.md, "The 3-D body", conventions).
struct Body3dParams {
  /// The planar body's wearer, legs, feet, pads along the foot, seat spheres, suit parts,
  /// sagittal end stops (WearerBodyParams).
  BodyParams base;
  /// Lateral position of each FRF pad (toe 0, ball 1, heel 2) from the foot's long axis
  /// under the ankle, positive to the lateral side (left foot +y, right foot -y), metres.
  std::array<double, 3> pad_lateral_m{-0.02, 0.02, 0.0};
  PassiveJointSpec hip_abduction;   ///< hip ab/adduction (suit frame + cuffs + tissue)
  PassiveJointSpec hip_rotation;    ///< hip internal/external rotation
  PassiveJointSpec subtalar;        ///< subtalar inversion/eversion
  PassiveJointSpec shoulder;        ///< shoulder flexion (arms hang: no grip in this slice)
  PassiveJointSpec elbow;           ///< elbow flexion
  double shoulder_half_width_m = 0.17;  ///< shoulder joint centres from the midline
  /// Mass of the hinge hardware between the hip's ab/adduction and rotation axes (the cuff
  /// hinge), kg: the intermediate link of a 3-axis hip needs one.
  double hip_hinge_mass_kg = 0.1;
  /// An asymmetric wearer: per side (left 0, right 1) a factor on the leg's de Leva
  /// segment masses (thigh, shank, foot; not the suit's parts), [0.5, 2].
  std::array<double, 2> leg_mass_scale{1.0, 1.0};
};

/// The 3-D parameters for a wearer of this stature and mass: base = WearerBodyParams, the
/// passive figures of docs/model.md. Throws std::invalid_argument naming the field.
Body3dParams WearerBody3dParams(double height_m, double mass_kg);

/// URDF text of the 3-D body. Links: pelvis (trunk and head lumped, the root), per side
/// hip_flex_<s> (carries the hip power unit), hip_abd_<s> (the cuff hinge), thigh_<s>,
/// shank_<s>, talus_<s> (carries the ankle power unit), foot_<s>, upper_arm_<s>, forearm_<s>
/// (with the hand); suit parts on fixed joints. Revolute joints hip_<s>, knee_<s>, ankle_<s>
/// (actuated, as the planar body's), hip_abd_<s>, hip_rot_<s>, subtalar_<s>, shoulder_<s>,
/// elbow_<s> (passive: a <dynamics damping> and a <halemu_passive stiffness rest
/// stop_stiffness stop_damping> element). Collisions named as the planar body's
/// (pad_*, seat_*, others) plus hand_<s>. Deterministic text. Throws std::invalid_argument
/// naming the field for an invalid parameter.
std::string BuildBody3dUrdf(const Body3dParams& params);

/// Parses the 3-D URDF into a BodyModel: fixed children lumped into their parent, every
/// revolute joint a model link (depth-first, parent before child); hip/knee/ankle_<l|r>
/// get joint_index 0..5, every other revolute joint is passive (joint_index -1) with its law
/// from <halemu_passive> and <dynamics damping>, its end stops from <limit>. Colliders as
/// LoadBodyModel (pads must sit on the child of subtalar_<l|r>). Throws std::runtime_error
/// naming source_name and the element on malformed input.
BodyModel LoadBody3dModel(const std::string& urdf_text, const std::string& source_name);

/// The moment a passive joint's law gives at angle q and rate qd (N m, about its axis).
double PassiveJointMoment(const Link& link, double q_rad, double qd_radps);

/// Pose of every link frame in the world for a floating state (root pose, then each joint,
/// actuated from q_rad, passive from passive_q_rad).
std::vector<Eigen::Isometry3d> FloatingKinematics(const BodyModel& model, const FloatingState& state);

/// Upright standing of the 3-D body: every joint 0, pelvis level, the lowest pad sphere on
/// the floor, the ankle axes at ankle_x_m; at rest.
FloatingState Body3dStandingState(const BodyModel& model, const Environment& env,
                                  double ankle_x_m = 0.0);

/// World position of each FRF pad's contact point (sphere bottom) for a state, index
/// side * 3 + pad.
std::array<Eigen::Vector3d, kNumPads> PadContactPoints(const BodyModel& model,
                                                      const FloatingState& state);

/// Centre of pressure on the floor from the pad forces as the firmware forms it: the vertical
/// force of each pad weighting its contact point, Σ Fz_i p_i / Σ Fz_i (x: A-P, y: M-L, positive
/// to his left), over the pads of `side` (0 left, 1 right) or both feet (-1). (0, 0) with no
/// load (Σ Fz <= 1 N).
Eigen::Vector2d PadCop(const ContactReport& report,
                       const std::array<Eigen::Vector3d, kNumPads>& pad_points, int side = -1);

}  // namespace halemu::emu
