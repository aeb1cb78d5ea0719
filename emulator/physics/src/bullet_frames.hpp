// SPDX-License-Identifier: MIT
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <LinearMath/btTransform.h>

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <vector>

#include "halemu/emu/physics_backend.hpp"

#ifndef BT_USE_DOUBLE_PRECISION
#error "halemu requires Bullet in double precision (pkg-config bullet-float64)"
#endif

/// What the Bullet backend's two builders share (internal to the physics library): the turn
/// between the model's world and Bullet's, and the floating-root multibody of the 3-D body
/// (bullet_floating.cpp; the planar one is built in bullet_backend.cpp).
namespace halemu::emu::bullet {

inline btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d Eg(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

/// A rotation matrix as Bullet's (row by row).
inline btMatrix3x3 BtBasis(const Eigen::Matrix3d& m) {
  return btMatrix3x3(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1),
                     m(2, 2));
}

inline Eigen::Isometry3d Eg(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = b[r][c];
  }
  out.translation() = Eg(t.getOrigin());
  return out;
}

/// Bullet's world is the model's world turned so that its up is +y (x forward, y up, z
/// right): v_bullet = (x, z, -y). Bullet takes a contact's friction directions from
/// btPlaneSpace1 of the normal, which for an up +z normal gives y (out of the sagittal plane)
/// first and x second, so a planar body needed both directions, the out-of-plane one a row
/// with a zero Jacobian that the cone-friction solver still ran. For an up +y normal (and any
/// normal in the x-y plane, all the planar model's contacts) the first direction is x, in the
/// plane, and one friction row per contact is the whole planar friction law (|f_x| <= mu N):
/// a third fewer rows, no cone coupling (docs/model.md, "Bullet backend"). The floating root
/// solves both directions (the cone). Link-local frames are the model's (or, with a floating
/// root, their principal axes); only world quantities are turned, here and nowhere else.
inline const btMatrix3x3& ModelToBullet() {
  static const btMatrix3x3 kTurn(1, 0, 0,    // x -> x
                                 0, 0, 1,    // z -> y (up)
                                 0, -1, 0);  // -y -> z
  return kTurn;
}
inline btVector3 ToBulletWorld(const Eigen::Vector3d& v_model) { return ModelToBullet() * Bt(v_model); }
inline Eigen::Vector3d FromBulletWorld(const btVector3& v_bullet) {
  return Eg(v_bullet * ModelToBullet());  // row vector times M: M^T v
}
inline btTransform ToBulletWorld(const btTransform& t_model) {
  return btTransform(ModelToBullet()) * t_model;
}
inline btTransform FromBulletWorld(const btTransform& t_bullet) {
  return btTransform(ModelToBullet().transpose()) * t_bullet;
}

/// The floating-root body as a btMultiBody: the root link is the base (6 DOF in Bullet's own
/// state, or fixed for a pinned root), every other model link i is Bullet link i - 1, a
/// revolute joint about the model's axis. btMultiBody takes a diagonal inertia in its link
/// frame, so each Bullet link frame is the model link's principal frame at its CoM:
/// `principal[i]` turns vectors from it into the model link frame (identity for a diagonal
/// tensor), and the joint axes, offsets and rest rotations are expressed in those frames, so
/// a joint angle in Bullet is the model's.
struct FloatingTree {
  std::unique_ptr<btMultiBody> multibody;
  std::vector<Eigen::Matrix3d> principal;  ///< per model link: Bullet link axes -> link axes
};

/// Builds the tree for a model that passed ValidateBackendInput with RootJoint::kFloating
/// (finalized; not yet added to a world).
FloatingTree BuildFloatingTree(const BodyModel& model, bool fixed_base);

/// Puts the tree in a floating state: the base at the root pose (a fixed base: at rest),
/// every joint, actuated and passive, at its angle and rate. Does not run the kinematics.
void WriteFloatingState(const BodyModel& model, const std::vector<Eigen::Matrix3d>& principal,
                        const FloatingState& s, bool fixed_base, btMultiBody* multibody);

/// This step's joint moments: an actuated joint's torque from tau, a passive joint's own law
/// (PassiveJointMoment) on the angle and rate at the start of the step (explicit, as the
/// other engines).
void AddFloatingJointTorques(const BodyModel& model, btMultiBody* multibody,
                             const std::array<double, kNumJoints>& tau_Nm);

}  // namespace halemu::emu::bullet
