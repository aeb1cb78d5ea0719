// SPDX-License-Identifier: MIT
#pragma once

#include <memory>

#include "halemu/emu/physics_backend.hpp"

namespace halemu::emu {

/// The ODE (0.16, double precision, maximal coordinates) implementation of PhysicsBackend.
/// Internal: use MakeBackend("ode", ...). Throws std::runtime_error on a bad model, bad
/// options, or an ODE library that is not the double-precision build.
std::unique_ptr<PhysicsBackend> MakeOdeBackend(const BodyModel& body, const Environment& env,
                                               const BackendOptions& opt);

}  // namespace halemu::emu
