// SPDX-License-Identifier: MIT
// Physics alone, every engine (bullet, ode, mujoco), same model, same motion, same run (Google Benchmark): the
// standard wearer PD-held standing on his pads and seated on the chair, contacts on, at the
// physics steps given (default 1 ms). One iteration = one control period of 1 ms simulated
// (1 / h engine steps): the CPU column is the cost of one period (a shared machine distorts
// wall time). Counters: steps_per_s and real_time_x (simulated / CPU time), per CPU second. Not a test (no timed assertions):
//   build/tests/emulator/physics_bench [--benchmark_filter=ode] [--benchmark_repetitions=3]
// Engines interleave per posture, so a change of machine load hits both alike.
#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <string>

#include "halemu/emu/body.hpp"
#include "halemu/emu/physics_backend.hpp"

namespace {

using halemu::emu::BodyState;
using halemu::emu::kNumJoints;

const char* const kEngines[] = {"bullet", "ode", "mujoco"};

// state.range(0): engine index; range(1): 0 standing, 1 seated; range(2): h in us
void BM_PhysicsPeriod(benchmark::State& state) {
  const std::string engine = kEngines[state.range(0)];
  const bool seated = state.range(1) != 0;
  const double h_s = static_cast<double>(state.range(2)) * 1e-6;
  const halemu::emu::BodyModel model = halemu::emu::LoadBodyModel(
      halemu::emu::BuildBodyUrdf(halemu::emu::DefaultBodyParams()), "standard wearer");
  const halemu::emu::Environment env;
  halemu::emu::BackendOptions opt;
  opt.h_s = h_s;
  auto b = halemu::emu::MakeBackend(engine, model, env, opt);
  const BodyState target =
      seated ? halemu::emu::SeatedState(model, env) : halemu::emu::StandingState(model, env);
  b->SetState(target);
  const int steps_per_period = static_cast<int>(1e-3 / h_s + 0.5);
  // the engine tests' per-joint PD (a stand-in for the power units)
  const double kp[3] = {4000.0, 4000.0, 2000.0};
  const double kd[3] = {200.0, 80.0, 15.0};
  for (auto _ : state) {
    for (int k = 0; k < steps_per_period; ++k) {
      const BodyState s = b->GetState();
      std::array<double, kNumJoints> tau{};
      for (int j = 0; j < kNumJoints; ++j) {
        tau[j] = -kp[j % 3] * (s.q_rad[j] - target.q_rad[j]) - kd[j % 3] * s.qd_radps[j];
      }
      b->SetJointTorques(tau);
      b->Step();
      benchmark::DoNotOptimize(b->Contacts());
    }
  }
  state.SetLabel(engine + (seated ? " seated" : " standing"));
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * steps_per_period, benchmark::Counter::kIsRate);
  state.counters["real_time_x"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 1e-3, benchmark::Counter::kIsRate);
}

void PhysicsArgs(benchmark::internal::Benchmark* b) {
  for (int64_t h_us : {1000, 500, 250}) {
    for (int64_t posture : {0, 1}) {
      for (int64_t engine : {0, 1, 2}) b->Args({engine, posture, h_us});
    }
  }
  b->ArgNames({"engine", "seated", "h_us"});
}

// CPU time (the default): what the engine costs, not what the other users of the machine do
BENCHMARK(BM_PhysicsPeriod)->Apply(PhysicsArgs)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
