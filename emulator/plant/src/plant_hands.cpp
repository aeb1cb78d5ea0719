// SPDX-License-Identifier: MIT
// The 3-D wearer's hands on the bars (issue 18: "a grip that can push, pull and let go"):
// per hand held on its parallel bar, held on the front bar, reaching for one, or open
// (hand_grip.hpp; docs/model.md, "Hands: hold, let go, reach").
#include <algorithm>
#include <cmath>

#include "halemu/emu/plant.hpp"

namespace halemu::emu {

namespace {

/// His arm's muscles holding or moving the hand with force f_hand (on the forearm at
/// hand_W): the reaction on the trunk is -f_hand at the shoulder plus the couple
/// (hand - shoulder) x (-f_hand): a torque between arm and trunk, with no net force or
/// moment on him (equal and opposite forces at two points alone would add one).
void ArmMuscles(PhysicsBackend& backend, int fore, int root, const Eigen::Vector3d& hand_W,
                const Eigen::Vector3d& shoulder_W, const Eigen::Vector3d& f_hand) {
  backend.AddExternalForce(fore, hand_W, f_hand);
  backend.AddExternalForce(root, shoulder_W, -f_hand);
  const Eigen::Vector3d couple = (hand_W - shoulder_W).cross(-f_hand);
  const double size = couple.norm();
  if (size <= 0.0) return;
  // the couple as two opposite forces on the trunk 0.1 m apart, d perpendicular to it
  const Eigen::Vector3d axis = couple / size;
  Eigen::Vector3d d = axis.cross(std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX()
                                                          : Eigen::Vector3d::UnitY());
  d *= 0.1 / d.norm();
  const Eigen::Vector3d f = couple.cross(d) / d.squaredNorm();
  backend.AddExternalForce(root, shoulder_W + d, f);
  backend.AddExternalForce(root, shoulder_W, -f);
}

}  // namespace

void Plant::HoldHandsOnBars(const Eigen::Isometry3d& X_WR) {
  const Eigen::Vector3d v_root = backend_->LinkLinearVelocity(root_);
  const Eigen::Vector3d w_root = backend_->LinkAngularVelocity(root_);
  const BarsSpec& bars = scenario_.bars;
  for (int side = 0; side < 2; ++side) {
    const ArmChain& arm = arms_3d_[side];
    bar_lateral_N_[side] = 0.0;
    front_bar_N_[side].setZero();
    if (arm.upper < 0) continue;
    const HandGrip grip = grips_.Hand(side);
    if (grip.state == GripState::kReleased) continue;  // open: the arm hangs, no force
    const Eigen::Vector3d shoulder_W = X_WR * arm.shoulder_in_root_m;
    const Eigen::Isometry3d X_WF = backend_->LinkPose(arm.fore);
    const Eigen::Vector3d hand_W = X_WF * arm.hand_in_fore_m;
    const Eigen::Vector3d v_hand = backend_->LinkLinearVelocity(arm.fore) +
                                   backend_->LinkAngularVelocity(arm.fore).cross(
                                       hand_W - X_WF.translation());
    const Eigen::Vector3d v_shoulder = v_root + w_root.cross(shoulder_W - X_WR.translation());
    if (grip.state == GripState::kReaching) {
      // his arm moves the open hand to the bar (muscles: equal and opposite at the shoulder,
      // bounded); the hand closes once it is there
      const Eigen::Vector3d target =
          grip.bar == GripBar::kParallel
              ? BarGripPoint(arm, shoulder_W, bar_y_m_[side], grip_)
              : Eigen::Vector3d(front_bar_x_m_, shoulder_W.y(), bars.front_height_m);
      const Eigen::Vector3d to_target = target - hand_W;
      if (to_target.norm() <= bars.capture_distance_m) {
        grips_.Capture(side);
        if (grip.bar == GripBar::kFront) {
          front_grip_m_[side] = target;
          front_arm_m_[side] = target - shoulder_W;  // the arm locked as it closes
        }
        continue;  // held from the next step
      }
      Eigen::Vector3d f = bars.reach_stiffness_N_per_m * to_target -
                          bars.reach_damping_Ns_per_m * (v_hand - v_shoulder);
      const double n = f.norm();
      if (n > bars.reach_force_N) f *= bars.reach_force_N / n;
      ArmMuscles(*backend_, arm.fore, root_, hand_W, shoulder_W, f);
      continue;
    }
    if (grip.bar == GripBar::kFront) {
      // the locked arm keeps the hand where it closed relative to the shoulder (internal);
      // the bar holds the grip point, through the arm as a strut on the shoulder: it pushes
      // and pulls him in every direction (an external force)
      const Eigen::Vector3d to_arm = shoulder_W + front_arm_m_[side] - hand_W;
      const Eigen::Vector3d f_arm =
          grip_.stiffness_N_per_m * to_arm - grip_.damping_Ns_per_m * (v_hand - v_shoulder);
      ArmMuscles(*backend_, arm.fore, root_, hand_W, shoulder_W, f_arm);
      const Eigen::Vector3d f_bar =
          grip_.stiffness_N_per_m * (front_grip_m_[side] - (shoulder_W + front_arm_m_[side])) -
          grip_.damping_Ns_per_m * v_shoulder;
      backend_->AddExternalForce(root_, shoulder_W, f_bar);
      front_bar_N_[side] = f_bar;
      continue;
    }
    // held on the parallel bar: x, z his arm holding its posture (relative to the
    // shoulder); y the fixed bar
    const Eigen::Vector3d to_grip = BarGripPoint(arm, shoulder_W, bar_y_m_[side], grip_) - hand_W;
    Eigen::Vector3d v = v_hand - v_shoulder;
    v.y() = v_hand.y();
    const Eigen::Vector3d f = grip_.stiffness_N_per_m * to_grip - grip_.damping_Ns_per_m * v;
    backend_->AddExternalForce(arm.fore, hand_W, f);
    backend_->AddExternalForce(root_, shoulder_W, Eigen::Vector3d(-f.x(), 0.0, -f.z()));
    bar_lateral_N_[side] = f.y();
  }
}

}  // namespace halemu::emu
