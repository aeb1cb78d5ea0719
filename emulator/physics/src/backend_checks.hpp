// SPDX-License-Identifier: MIT
#pragma once

#include <string_view>

#include "halemu/emu/physics_backend.hpp"

/// What every backend demands of its input before it builds anything (internal to the
/// physics library).
namespace halemu::emu {

/// Throws std::runtime_error, naming `engine` ("bullet", "ode", "mujoco"), the field and its
/// allowed range, unless: 0 < opt.h_s <= 0.01 s; the body has 7 links (root + 6 joints), the
/// root first without a parent, each other link a revolute joint link with a unique joint
/// index 0..5 and its parent before it, every link with mass > 0; both contact laws with
/// stiffness > 0, damping >= 0 and friction >= 0.
void ValidateBackendInput(std::string_view engine, const BodyModel& model, const Environment& env,
                          const BackendOptions& opt);

}  // namespace halemu::emu
