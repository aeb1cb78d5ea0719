// SPDX-License-Identifier: MIT
// The wearer's body selection (wearer.body: planar | 3d) and the signals per side it gives
// (issue 18): docs/model.md, "The 3-D body"; docs/outputs.md, "The medio-lateral columns".
#include "halemu/emu/wearer_body.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "halemu/emu/body.hpp"
#include "halemu/emu/body3d.hpp"

namespace halemu::emu {

namespace {

std::string ReadUrdfText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the body URDF");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

BodyModel LoadWearerBody(const Scenario& scenario) {
  const WearerSpec& w = scenario.wearer;
  if (w.body == WearerSpec::Body::k3d) {
    if (!w.urdf_path.empty()) return LoadBody3dModel(ReadUrdfText(w.urdf_path), w.urdf_path);
    Body3dParams params = WearerBody3dParams(w.height_m, w.mass_kg);
    params.leg_mass_scale = w.leg_mass_scale;
    return LoadBody3dModel(BuildBody3dUrdf(params), scenario.source + " (generated 3-D body)");
  }
  if (!w.urdf_path.empty()) return LoadBodyModelFile(w.urdf_path);
  return LoadBodyModel(BuildBodyUrdf(WearerBodyParams(w.height_m, w.mass_kg)),
                       scenario.source + " (generated body)");
}

RootJoint WearerRoot(const Scenario& scenario, std::string_view /*engine: all three have one*/) {
  return scenario.wearer.body == WearerSpec::Body::kPlanar ? RootJoint::kPlanar
                                                           : RootJoint::kFloating;
}

const char* BodyModelName(WearerSpec::Body body) {
  return body == WearerSpec::Body::k3d ? "3d" : "planar";
}

std::array<Eigen::Vector3d, 2> SplitHands(const ArmWrench& arms,
                                          const std::array<HandForce, 2>* feedback_hands) {
  constexpr double kSameForce_N = 1e-6;
  if (feedback_hands != nullptr) {
    const HandForce& l = (*feedback_hands)[0];
    const HandForce& r = (*feedback_hands)[1];
    if (std::abs(l.force_x_N + r.force_x_N - arms.force_x_N) < kSameForce_N &&
        std::abs(l.force_z_N + r.force_z_N - arms.force_z_N) < kSameForce_N) {
      return {Eigen::Vector3d(l.force_x_N, 0.0, l.force_z_N),
              Eigen::Vector3d(r.force_x_N, 0.0, r.force_z_N)};
    }
  }
  const Eigen::Vector3d half(0.5 * arms.force_x_N, 0.0, 0.5 * arms.force_z_N);
  return {half, half};
}

std::array<ArmChain, 2> FindArms(const BodyModel& model) {
  std::array<ArmChain, 2> arms{};
  for (int side = 0; side < 2; ++side) {
    const std::string sfx = side == 0 ? "_l" : "_r";
    ArmChain& a = arms[side];
    for (std::size_t i = 1; i < model.links.size(); ++i) {
      if (model.links[i].joint_name == "shoulder" + sfx) a.upper = static_cast<int>(i);
      if (model.links[i].joint_name == "elbow" + sfx) a.fore = static_cast<int>(i);
    }
    if (a.upper < 0 || a.fore < 0 || model.links[static_cast<std::size_t>(a.upper)].parent != 0 ||
        model.links[static_cast<std::size_t>(a.fore)].parent != a.upper) {
      a = ArmChain{};
      continue;
    }
    const Link& upper = model.links[static_cast<std::size_t>(a.upper)];
    const Link& fore = model.links[static_cast<std::size_t>(a.fore)];
    a.shoulder_in_root_m = upper.joint_origin.translation();
    a.upper_length_m = fore.joint_origin.translation().norm();
    for (const Collider& c : fore.colliders) {
      if (c.role == ContactRole::kOther) a.hand_in_fore_m = c.position_m;  // the hand sphere
    }
    a.fore_length_m = a.hand_in_fore_m.norm();
  }
  return arms;
}

Eigen::Vector3d BarGripPoint(const ArmChain& arm, const Eigen::Vector3d& shoulder_W, double bar_y_m,
                             const BarGrip& grip) {
  const double reach = grip.reach_fraction * (arm.upper_length_m + arm.fore_length_m);
  const double drop = shoulder_W.z() - grip.bar_height_m;
  const double forward = std::abs(drop) < reach ? std::sqrt(reach * reach - drop * drop) : 0.0;
  return Eigen::Vector3d(shoulder_W.x() + forward, bar_y_m, grip.bar_height_m);
}

FloatingState ArmsOnBars(const BodyModel& model, const BodyState& state, const BarGrip& grip) {
  FloatingState f;
  const Eigen::Isometry3d root = ForwardKinematics(model, state)[0];
  f.root_position_m = root.translation();
  f.root_orientation = Eigen::Quaterniond(root.linear());
  f.root_velocity_mps = Eigen::Vector3d(state.root_vx_mps, 0.0, state.root_vz_mps);
  f.root_angular_velocity_radps = Eigen::Vector3d(0.0, state.root_pitch_rate_radps, 0.0);
  f.q_rad = state.q_rad;
  f.qd_radps = state.qd_radps;
  const std::vector<int> passive = model.PassiveLinks();
  f.passive_q_rad.assign(passive.size(), 0.0);
  f.passive_qd_radps.assign(passive.size(), 0.0);
  for (const ArmChain& arm : FindArms(model)) {
    if (arm.upper < 0) continue;
    // in the arm's sagittal plane: angles from the downward vertical, forward positive; the
    // trunk's pitch turns the hanging arm back by that much (flexion axes along -y)
    const Eigen::Vector3d shoulder_W = root * arm.shoulder_in_root_m;
    const Eigen::Vector3d to_hand =
        BarGripPoint(arm, shoulder_W, shoulder_W.y(), grip) - shoulder_W;
    const double l1 = arm.upper_length_m, l2 = arm.fore_length_m;
    const double d = std::clamp(to_hand.norm(), std::abs(l1 - l2) + 1e-6, l1 + l2 - 1e-6);
    const double elbow =
        std::acos(std::clamp((d * d - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0));
    const double to_target = std::atan2(to_hand.x(), -to_hand.z());
    const double upper_abs =
        to_target - std::atan2(l2 * std::sin(elbow), l1 + l2 * std::cos(elbow));
    const double shoulder = upper_abs + state.root_pitch_rad;
    for (std::size_t k = 0; k < passive.size(); ++k) {
      if (passive[k] == arm.upper) f.passive_q_rad[k] = shoulder;
      if (passive[k] == arm.fore) f.passive_q_rad[k] = elbow;
    }
  }
  return f;
}

std::array<int, 2 * kNumTracedPassive> TracedPassiveLinks(const BodyModel& model) {
  std::array<int, 2 * kNumTracedPassive> out{};
  for (int n = 0; n < kNumTracedPassive; ++n) {
    for (int side = 0; side < 2; ++side) {
      // the 3-D URDF names each joint's child link; the loader names a model link after it
      out[n * 2 + side] = -1;
      const std::string joint = std::string(kTracedPassiveNames[n]) + (side == 0 ? "_l" : "_r");
      for (std::size_t i = 1; i < model.links.size(); ++i) {
        const Link& l = model.links[i];
        if (l.revolute && l.joint_index < 0 && l.joint_name == joint) {
          out[n * 2 + side] = static_cast<int>(i);
        }
      }
    }
  }
  return out;
}

double LateralCop(const std::array<double, 6>& pad_force_N, const std::array<double, 6>& pad_y_m,
                  double mid_y_m) {
  double total = 0.0, moment = 0.0;
  for (int p = 0; p < 6; ++p) {
    total += pad_force_N[p];
    moment += pad_force_N[p] * (pad_y_m[p] - mid_y_m);
  }
  return total > 1.0 ? moment / total : std::numeric_limits<double>::quiet_NaN();
}

Eigen::Vector2d RollYaw(const Eigen::Matrix3d& r) {
  return Eigen::Vector2d(std::atan2(r(2, 1), r(2, 2)), std::atan2(r(1, 0), r(0, 0)));
}

}  // namespace halemu::emu
