// SPDX-License-Identifier: MIT
// Engine selection behind the physics contract.
#include <algorithm>
#include <array>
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

void ValidateBackendInput(std::string_view engine, const BodyModel& model, const Environment& env,
                          const BackendOptions& opt) {
  const std::string who = std::string(engine) + " backend: ";
  if (!(opt.h_s > 0.0 && opt.h_s <= 0.01)) {
    throw std::runtime_error(who + "BackendOptions.h_s = " + std::to_string(opt.h_s) +
                             " s is outside (0, 0.01]");
  }
  if (model.links.size() != 1 + kNumJoints) {
    throw std::runtime_error(who + "the body must have 7 links (root + 6 joints), got " +
                             std::to_string(model.links.size()));
  }
  std::array<bool, kNumJoints> seen{};
  for (size_t i = 0; i < model.links.size(); ++i) {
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
