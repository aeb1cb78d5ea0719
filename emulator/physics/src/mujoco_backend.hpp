// SPDX-License-Identifier: MIT
#pragma once

#include <memory>

#include "halemu/emu/physics_backend.hpp"

namespace halemu::emu {

/// The MuJoCo (2.2.2, reduced coordinates, soft contacts) implementation of PhysicsBackend.
/// Internal: use MakeBackend("mujoco", ...). Throws std::runtime_error on a bad model, bad
/// options, or a model MuJoCo refuses (its compiler message).
std::unique_ptr<PhysicsBackend> MakeMujocoBackend(const BodyModel& body, const Environment& env,
                                                  const BackendOptions& opt);

}  // namespace halemu::emu
