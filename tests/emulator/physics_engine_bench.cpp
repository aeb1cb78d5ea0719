// SPDX-License-Identifier: MIT
// Steps per second of each physics engine side by side, in the same run, for the same model
// and the same motion: the trial patient standing on his pads and seated on the chair,
// contacts on, joints PD-held (the engine tests' PD), h = 1 ms. Prints a table and the
// ode / bullet ratio. Not a test (no timed assertions):
//   build/tests/emulator/physics_engine_bench [seconds_simulated] [repeats]
// Steps per CPU second of this process (std::clock: what the engine costs, less disturbed
// than wall time on a shared machine); each cell is the best of `repeats` runs.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "halemu/emu/body.hpp"
#include "halemu/emu/physics_backend.hpp"

namespace {

using halemu::emu::BodyState;
using halemu::emu::kNumJoints;

// Steps per CPU second of `steps` PD-held steps from `target`.
double StepsPerSecond(halemu::emu::PhysicsBackend& b, const BodyState& target, int steps) {
  b.SetState(target);
  const std::clock_t start = std::clock();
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
  const double cpu_s = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
  return steps / cpu_s;
}

}  // namespace

int main(int argc, char** argv) {
  const double simulated_s = argc > 1 ? std::atof(argv[1]) : 5.0;
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  if (!(simulated_s > 0.0)) {
    std::fprintf(stderr, "usage: physics_engine_bench [seconds_simulated > 0] [repeats >= 1]\n");
    return 2;
  }
  const halemu::emu::BodyModel model = halemu::emu::LoadBodyModel(
      halemu::emu::BuildBodyUrdf(halemu::emu::DefaultBodyParams()), "trial patient");
  const halemu::emu::Environment env;
  const halemu::emu::BackendOptions opt;  // h = 1 ms
  const int steps = static_cast<int>(simulated_s / opt.h_s);
  const BodyState standing = halemu::emu::StandingState(model, env);
  const BodyState seated = halemu::emu::SeatedState(model, env);

  // engines interleaved per repeat so a load change on the machine hits both alike
  std::array<std::array<double, 2>, 2> best{};  // [engine][standing, seated]
  const char* const engines[2] = {"bullet", "ode"};
  for (int r = 0; r < repeats; ++r) {
    for (int e = 0; e < 2; ++e) {
      auto b = halemu::emu::MakeBackend(engines[e], model, env, opt);
      best[e][0] = std::max(best[e][0], StepsPerSecond(*b, standing, steps));
      best[e][1] = std::max(best[e][1], StepsPerSecond(*b, seated, steps));
    }
  }
  std::printf("h = %.2f ms, %.1f s simulated, best of %d\n", opt.h_s * 1e3, simulated_s, repeats);
  std::printf("%-8s %16s %16s   (steps per CPU second)\n", "engine", "standing", "seated");
  for (int e = 0; e < 2; ++e) {
    std::printf("%-8s %16.0f %16.0f\n", engines[e], best[e][0], best[e][1]);
  }
  std::printf("%-8s %16.2f %16.2f\n", "ode/bul", best[1][0] / best[0][0], best[1][1] / best[0][1]);
  return 0;
}
