// SPDX-License-Identifier: MIT
// Steps per second of the plant physics alone: the trial patient standing on his pads
// (contacts on, joints PD-held), and seated on the chair. Not a test (no timed assertions):
//   build/tests/emulator/physics_bench [seconds_simulated]
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "halemu/emu/body.hpp"
#include "halemu/emu/physics_backend.hpp"

namespace {

using halemu::emu::BodyState;
using halemu::emu::kNumJoints;

double StepsPerSecond(halemu::emu::PhysicsBackend& b, const BodyState& target, int steps) {
  b.SetState(target);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    // the same per-joint PD as the engine tests (a stand-in for the power units)
    const BodyState s = b.GetState();
    std::array<double, kNumJoints> tau{};
    const double kp[3] = {4000.0, 4000.0, 2000.0};
    const double kd[3] = {200.0, 80.0, 15.0};
    for (int j = 0; j < kNumJoints; ++j) {
      tau[j] = -kp[j % 3] * (s.q_rad[j] - target.q_rad[j]) - kd[j % 3] * s.qd_radps[j];
    }
    b.SetJointTorques(tau);
    b.Step();
    (void)b.Contacts();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return steps / wall_s;
}

}  // namespace

int main(int argc, char** argv) {
  const double simulated_s = argc > 1 ? std::atof(argv[1]) : 10.0;
  const halemu::emu::BodyModel model = halemu::emu::LoadBodyModel(
      halemu::emu::BuildBodyUrdf(halemu::emu::DefaultBodyParams()), "trial patient");
  halemu::emu::Environment env;
  for (double h : {0.001, 0.0005}) {
    halemu::emu::BackendOptions opt;
    opt.h_s = h;
    auto b = halemu::emu::MakeBackend("bullet", model, env, opt);
    const int steps = static_cast<int>(simulated_s / h);
    const double standing = StepsPerSecond(*b, halemu::emu::StandingState(model, env), steps);
    const double seated = StepsPerSecond(*b, halemu::emu::SeatedState(model, env), steps);
    std::printf(
        "bullet h = %.2f ms: standing %.0f steps/s (%.1fx real time), seated %.0f "
        "steps/s (%.1fx real time)\n",
        h * 1e3, standing, standing * h, seated, seated * h);
  }
  return 0;
}
