// SPDX-License-Identifier: MIT
#pragma once

#include <memory>

#include "halemu/emu/physics_backend.hpp"

namespace halemu::emu {

/// The Bullet (btMultiBody, double precision) implementation of PhysicsBackend.
/// Internal: use MakeBackend("bullet", ...). Throws std::runtime_error on a bad model.
std::unique_ptr<PhysicsBackend> MakeBulletBackend(const BodyModel& body, const Environment& env,
                                                  const BackendOptions& opt);

}  // namespace halemu::emu
