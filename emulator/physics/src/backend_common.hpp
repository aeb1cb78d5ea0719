// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "halemu/emu/physics_backend.hpp"

/// What every backend shares (internal to the physics library): the checks of its input
/// before it builds anything, and how a contact force is booked into the ContactReport.
namespace halemu::emu {

/// What a body collider touches.
enum class EnvKind { kNone, kFloor, kChair };

/// Books one contact's force on the body into *report: a pad on the floor to its pad, a seat
/// collider on the chair to the seat; anything else names its link once in other_contacts
/// (the oracle's "other contact"; its force is not booked), if `touching` (an engine that
/// also reports points not yet in contact says which are).
void BookContact(const Collider& collider, EnvKind env, const std::string& link_name,
                 const Eigen::Vector3d& force_on_body_N, ContactReport* report,
                 bool touching = true);

/// Per model link, its joint's rate (index 0, the root: 0): an actuated joint's from qd by
/// its joint index, a passive one's from passive_qd in BodyModel::PassiveLinks() order (0
/// past its end).
std::vector<double> LinkRates(const BodyModel& model, const std::array<double, kNumJoints>& qd,
                              const std::vector<double>& passive_qd);

/// Throws std::runtime_error, naming `engine` ("bullet", "ode", "mujoco"), the field and its
/// allowed range, unless: 0 < opt.h_s <= 0.01 s; with a floating root, the body is a tree of
/// revolute links (actuated index unique 0..5 or -1 = passive with a valid law); else it has 7 links (root + 6 joints), the
/// root first without a parent, each other link a revolute joint link with a unique joint
/// index 0..5 and its parent before it, every link with mass > 0; both contact laws with
/// stiffness > 0, damping >= 0 and friction >= 0.
void ValidateBackendInput(std::string_view engine, const BodyModel& model, const Environment& env,
                          const BackendOptions& opt);

/// The floating root's sagittal projection into *s (GetState() of a floating-root body):
/// x, z and the pitch of the root frame, and their rates. The joints are left as they are.
void ProjectRootOntoSagittalPlane(const FloatingState& f, BodyState* s);

}  // namespace halemu::emu
