// SPDX-License-Identifier: MIT
// Engine selection behind the physics contract.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "backend_common.hpp"
#include "bullet_backend.hpp"
#include "halemu/emu/physics_backend.hpp"
#include "mujoco_backend.hpp"
#include "ode_backend.hpp"

namespace halemu::emu {

void PhysicsBackend::SetFloatingState(const FloatingState&) {
  throw std::logic_error(std::string(Name()) + " backend: not built with a floating root");
}

FloatingState PhysicsBackend::GetFloatingState() const {
  throw std::logic_error(std::string(Name()) + " backend: not built with a floating root");
}

namespace {

// The floating-root body of any size (the 3-D wearer, the analytic test bodies): the root
// first without a parent, every other link a revolute joint with its parent before it, an
// actuated joint index 0..5 used at most once or -1 (passive, with a law of finite,
// non-negative coefficients), every link with mass > 0.
void ValidateMultibody(const std::string& who, const BodyModel& model) {
  if (model.links.empty()) throw std::runtime_error(who + "the body has no links");
  std::array<bool, kNumJoints> seen{};
  for (size_t i = 0; i < model.links.size(); ++i) {
    const Link& l = model.links[i];
    const bool ok_parent =
        i == 0 ? l.parent == -1 : (l.parent >= 0 && l.parent < static_cast<int>(i));
    const bool ok_index = l.joint_index >= -1 && l.joint_index < kNumJoints &&
                          (l.joint_index < 0 || !seen[l.joint_index]);
    if (!ok_parent || (i > 0 && (!l.revolute || !ok_index))) {
      throw std::runtime_error(who + "link '" + l.name +
                               "' must be a revolute joint link (joint index -1 or a unique "
                               "0..5) with its parent before it");
    }
    if (i > 0 && l.joint_index >= 0) seen[l.joint_index] = true;
    const PassiveJointLaw& p = l.passive;
    for (const double c : {p.stiffness_Nm_per_rad, p.damping_Nms_per_rad,
                           p.stop_stiffness_Nm_per_rad, p.stop_damping_Nms_per_rad}) {
      if (!(c >= 0.0 && std::isfinite(c))) {
        throw std::runtime_error(who + "link '" + l.name +
                                 "': passive joint coefficients must be finite and >= 0");
      }
    }
    if (!(l.mass_kg > 0.0)) throw std::runtime_error(who + "link '" + l.name + "' has no mass");
  }
}

}  // namespace

void ProjectRootOntoSagittalPlane(const FloatingState& f, BodyState* s) {
  const Eigen::Matrix3d r = f.root_orientation.toRotationMatrix();
  s->root_x_m = f.root_position_m.x();
  s->root_z_m = f.root_position_m.z();
  s->root_pitch_rad = std::atan2(r(0, 2), r(0, 0));
  s->root_vx_mps = f.root_velocity_mps.x();
  s->root_vz_mps = f.root_velocity_mps.z();
  s->root_pitch_rate_radps = f.root_angular_velocity_radps.y();
}

void ValidateBackendInput(std::string_view engine, const BodyModel& model, const Environment& env,
                          const BackendOptions& opt) {
  const std::string who = std::string(engine) + " backend: ";
  if (!(opt.h_s > 0.0 && opt.h_s <= 0.01)) {
    throw std::runtime_error(who + "BackendOptions.h_s = " + std::to_string(opt.h_s) +
                             " s is outside (0, 0.01]");
  }
  if (opt.root == RootJoint::kFloating) {
    ValidateMultibody(who, model);
  } else if (model.links.size() != 1 + kNumJoints) {
    throw std::runtime_error(who + "the body must have 7 links (root + 6 joints), got " +
                             std::to_string(model.links.size()));
  }
  std::array<bool, kNumJoints> seen{};
  for (size_t i = 0; i < model.links.size() && opt.root != RootJoint::kFloating; ++i) {
    const Link& l = model.links[i];
    const bool ok_parent =
        i == 0 ? l.parent == -1 : (l.parent >= 0 && l.parent < static_cast<int>(i));
    if (!ok_parent || (i > 0 && (!l.revolute || l.joint_index < 0 || l.joint_index >= kNumJoints ||
                                 seen[l.joint_index]))) {
      throw std::runtime_error(who + "link '" + l.name +
                               "' must be a revolute joint link (unique joint index 0..5) "
                               "with its parent before it");
    }
    if (i > 0) seen[l.joint_index] = true;
    if (!(l.mass_kg > 0.0)) throw std::runtime_error(who + "link '" + l.name + "' has no mass");
  }
  for (const auto* c : {&env.foot_floor, &env.body_chair}) {
    if (!(c->stiffness_N_per_m > 0.0 && c->damping_Ns_per_m >= 0.0 && c->friction >= 0.0)) {
      throw std::runtime_error(who +
                               "ContactParams need stiffness > 0, damping >= 0, friction >= 0");
    }
  }
}

std::vector<double> LinkRates(const BodyModel& model, const std::array<double, kNumJoints>& qd,
                              const std::vector<double>& passive_qd) {
  std::vector<double> rates(model.links.size(), 0.0);
  size_t k = 0;
  for (size_t i = 1; i < model.links.size(); ++i) {
    const Link& l = model.links[i];
    if (l.joint_index >= 0) {
      rates[i] = qd[l.joint_index];
    } else if (l.revolute) {
      rates[i] = k < passive_qd.size() ? passive_qd[k] : 0.0;
      ++k;
    }
  }
  return rates;
}

void BookContact(const Collider& collider, EnvKind env, const std::string& link_name,
                 const Eigen::Vector3d& force_on_body_N, ContactReport* report, bool touching) {
  if (collider.role == ContactRole::kPad && env == EnvKind::kFloor) {
    report->pad_force_N[collider.pad_index] += force_on_body_N;
  } else if (collider.role == ContactRole::kSeat && env == EnvKind::kChair) {
    report->seat_force_N += force_on_body_N;
  } else if (touching && std::find(report->other_contacts.begin(), report->other_contacts.end(),
                                   link_name) == report->other_contacts.end()) {
    report->other_contacts.push_back(link_name);
  }
}

std::unique_ptr<PhysicsBackend> MakeBackend(std::string_view engine, const BodyModel& body,
                                            const Environment& env, const BackendOptions& opt) {
  if (engine == "bullet") return MakeBulletBackend(body, env, opt);
  if (engine == "ode") return MakeOdeBackend(body, env, opt);
  if (engine == "mujoco") return MakeMujocoBackend(body, env, opt);
  throw std::invalid_argument("unknown physics engine '" + std::string(engine) +
                              "'; allowed: bullet, ode, mujoco");
}

}  // namespace halemu::emu
