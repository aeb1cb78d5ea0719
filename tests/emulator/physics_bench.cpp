// SPDX-License-Identifier: MIT
// Steps per second of the plant physics alone: the trial patient standing on his pads
// (contacts on, joints PD-held), and seated on the chair. Not a test (no timed assertions):
//   build/tests/emulator/physics_bench [seconds_simulated]
#include <array>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>

#include "halemu/emu/body.hpp"
#include "halemu/emu/physics_backend.hpp"

namespace {

using halemu::emu::BodyState;
using halemu::emu::kNumJoints;

// Steps per wall-clock second and per CPU second of this process (the latter is what a
// loaded shared machine does not distort).
struct Rate {
  double wall;
  double cpu;
};

Rate StepsPerSecond(halemu::emu::PhysicsBackend& b, const BodyState& target, int steps) {
  b.SetState(target);
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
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
  const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {steps / wall_s, steps / cpu_s};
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
    const Rate standing = StepsPerSecond(*b, halemu::emu::StandingState(model, env), steps);
    const Rate seated = StepsPerSecond(*b, halemu::emu::SeatedState(model, env), steps);
    std::printf("bullet h = %.2f ms: standing %.0f steps/s per CPU s (%.0f wall, %.1fx real "
                "time per CPU), seated %.0f per CPU s (%.0f wall)\n",
                h * 1e3, standing.cpu, standing.wall, standing.cpu * h, seated.cpu, seated.wall);
  }
  return 0;
}
