// SPDX-License-Identifier: MIT
// The floating-root btMultiBody of the 3-D body (issue 18): the root link as the
// floating base, every revolute model link a Bullet revolute link in the link's principal
// frame, the passive joints' laws as per-step joint torques (docs/engines.md, "Floating root
// on Bullet").
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>

#include "bullet_frames.hpp"
#include "halemu/emu/body3d.hpp"

namespace halemu::emu::bullet {
namespace {

// A floor for a principal moment (a massless-looking axis of a tiny link keeps the
// articulated-body recursion regular), as the planar builder's.
constexpr double kInertiaFloor_kgm2 = 1e-6;
// Off-diagonal terms this small against the diagonal: the link axes are principal already.
constexpr double kDiagonalTolerance = 1e-12;

// The principal frame of an inertia tensor (columns: principal axes in the link frame, a
// proper rotation) and the moments about them. A diagonal tensor keeps the link axes.
Eigen::Matrix3d PrincipalFrame(const Eigen::Matrix3d& inertia, Eigen::Vector3d* moments) {
  const double off = std::max({std::fabs(inertia(0, 1)), std::fabs(inertia(0, 2)),
                               std::fabs(inertia(1, 2))});
  if (off <= kDiagonalTolerance * inertia.diagonal().cwiseAbs().maxCoeff()) {
    *moments = inertia.diagonal();
    return Eigen::Matrix3d::Identity();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (inertia + inertia.transpose()));
  Eigen::Matrix3d axes = eig.eigenvectors();
  Eigen::Vector3d values = eig.eigenvalues();
  // keep each principal axis near the link axis it is closest to (no needless turn by 90 deg)
  Eigen::Matrix3d ordered = Eigen::Matrix3d::Zero();
  Eigen::Vector3d ordered_values = Eigen::Vector3d::Zero();
  std::array<bool, 3> used{};
  for (int link_axis = 0; link_axis < 3; ++link_axis) {
    int best = -1;
    for (int k = 0; k < 3; ++k) {
      if (!used[k] && (best < 0 || std::fabs(axes(link_axis, k)) > std::fabs(axes(link_axis, best)))) {
        best = k;
      }
    }
    used[best] = true;
    const double sign = axes(link_axis, best) < 0.0 ? -1.0 : 1.0;
    ordered.col(link_axis) = sign * axes.col(best);
    ordered_values[link_axis] = values[best];
  }
  if (ordered.determinant() < 0.0) ordered.col(2) = -ordered.col(2);
  *moments = ordered_values;
  return ordered;
}

btVector3 Moments(const Eigen::Vector3d& m) {
  return btVector3(std::max(m.x(), kInertiaFloor_kgm2), std::max(m.y(), kInertiaFloor_kgm2),
                   std::max(m.z(), kInertiaFloor_kgm2));
}

btQuaternion BtQuaternion(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

}  // namespace

FloatingTree BuildFloatingTree(const BodyModel& model, bool fixed_base) {
  FloatingTree tree;
  const size_t n = model.links.size();
  std::vector<Eigen::Vector3d> moments(n);
  for (size_t i = 0; i < n; ++i) {
    tree.principal.push_back(PrincipalFrame(model.links[i].inertia_kgm2, &moments[i]));
  }
  const Link& root = model.links[0];
  tree.multibody = std::make_unique<btMultiBody>(static_cast<int>(n) - 1, root.mass_kg,
                                                 Moments(moments[0]), fixed_base, false);
  for (size_t i = 1; i < n; ++i) {
    const Link& l = model.links[i];
    const Link& parent = model.links[l.parent];
    const Eigen::Matrix3d& p_this = tree.principal[i];
    const Eigen::Matrix3d& p_parent = tree.principal[l.parent];
    // Bullet's frame of this link in its parent's at q = 0: P_parent^T R_joint P_this; Bullet
    // takes the rotation from the parent's frame to this one (its transpose)
    const Eigen::Matrix3d parent_to_this =
        (p_parent.transpose() * l.joint_origin.linear() * p_this).transpose();
    tree.multibody->setupRevolute(
        static_cast<int>(i) - 1, l.mass_kg, Moments(moments[i]), l.parent - 1,
        BtQuaternion(parent_to_this), Bt(p_this.transpose() * l.axis),
        Bt(p_parent.transpose() * (l.joint_origin.translation() - parent.com_m)),
        Bt(p_this.transpose() * l.com_m), true);
  }
  tree.multibody->finalizeMultiDof();
  return tree;
}

void WriteFloatingState(const BodyModel& model, const std::vector<Eigen::Matrix3d>& principal,
                        const FloatingState& s, bool fixed_base, btMultiBody* mb) {
  const Eigen::Matrix3d r = s.root_orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d com_offset_W = r * model.links[0].com_m;
  btTransform base;
  base.setBasis(BtBasis(Eigen::Matrix3d(r * principal[0])));
  base.setOrigin(Bt(Eigen::Vector3d(s.root_position_m + com_offset_W)));
  mb->setBaseWorldTransform(ToBulletWorld(base));
  const Eigen::Vector3d omega = fixed_base ? Eigen::Vector3d::Zero() : s.root_angular_velocity_radps;
  const Eigen::Vector3d v_com =
      fixed_base ? Eigen::Vector3d::Zero() : Eigen::Vector3d(s.root_velocity_mps + omega.cross(com_offset_W));
  mb->setBaseVel(ToBulletWorld(v_com));
  mb->setBaseOmega(ToBulletWorld(omega));
  size_t k = 0;
  for (size_t i = 1; i < model.links.size(); ++i) {
    const Link& l = model.links[i];
    double q = 0.0, qd = 0.0;
    if (l.joint_index >= 0) {
      q = s.q_rad[l.joint_index];
      qd = s.qd_radps[l.joint_index];
    } else {
      q = k < s.passive_q_rad.size() ? s.passive_q_rad[k] : 0.0;
      qd = k < s.passive_qd_radps.size() ? s.passive_qd_radps[k] : 0.0;
      ++k;
    }
    mb->setJointPos(static_cast<int>(i) - 1, q);
    mb->setJointVel(static_cast<int>(i) - 1, qd);
  }
}

void AddFloatingJointTorques(const BodyModel& model, btMultiBody* mb,
                             const std::array<double, kNumJoints>& tau_Nm) {
  for (size_t i = 1; i < model.links.size(); ++i) {
    const Link& l = model.links[i];
    const int bt = static_cast<int>(i) - 1;
    mb->addJointTorque(bt, l.joint_index >= 0
                               ? tau_Nm[l.joint_index]
                               : PassiveJointMoment(l, mb->getJointPos(bt), mb->getJointVel(bt)));
  }
}

}  // namespace halemu::emu::bullet
