// SPDX-License-Identifier: MIT
// Engine selection behind the physics contract.
#include <stdexcept>
#include <string>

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

std::unique_ptr<PhysicsBackend> MakeBackend(std::string_view engine, const BodyModel& body,
                                            const Environment& env, const BackendOptions& opt) {
  if (engine == "bullet") return MakeBulletBackend(body, env, opt);
  if (engine == "ode") return MakeOdeBackend(body, env, opt);
  if (engine == "mujoco") return MakeMujocoBackend(body, env, opt);
  throw std::invalid_argument("unknown physics engine '" + std::string(engine) +
                              "'; allowed: bullet, ode, mujoco");
}

}  // namespace halemu::emu
