// SPDX-License-Identifier: MIT
// The wearer's body selection (wearer.body: planar | 3d) and the signals per side it gives
// (issue 18): docs/model.md, "The 3-D body"; docs/outputs.md, "The medio-lateral columns".
#include "halemu/emu/wearer_body.hpp"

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
    return LoadBody3dModel(BuildBody3dUrdf(WearerBody3dParams(w.height_m, w.mass_kg)),
                           scenario.source + " (generated 3-D body)");
  }
  if (!w.urdf_path.empty()) return LoadBodyModelFile(w.urdf_path);
  return LoadBodyModel(BuildBodyUrdf(WearerBodyParams(w.height_m, w.mass_kg)),
                       scenario.source + " (generated body)");
}

RootJoint WearerRoot(const Scenario& scenario, std::string_view engine) {
  if (scenario.wearer.body == WearerSpec::Body::kPlanar) return RootJoint::kPlanar;
  if (engine != "ode" && engine != "mujoco") {
    throw std::invalid_argument(scenario.source + ": wearer.body: 3d runs on the engines ode and " +
                                "mujoco; the " + std::string(engine) +
                                " backend has no floating root yet (docs/engines.md, "
                                "\"Floating root\")");
  }
  return RootJoint::kFloating;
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
