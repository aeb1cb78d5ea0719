// SPDX-License-Identifier: MIT
// The 3-D body's physics cost beside the planar body's, same run (Google Benchmark; not a
// test): standing on the pads without a chair, the six sagittal joints PD-held (3000 N m/rad,
// 5 N m s/rad: the 3-D stand test's hold), contacts on, h = 1 ms. One iteration = one step;
// steps_per_s is per CPU second (a shared machine distorts wall time).
//   build/tests/emulator/physics_3d_bench [--benchmark_repetitions=3]
#include <benchmark/benchmark.h>

#include <array>
#include <string>

#include "halemu/emu/body.hpp"
#include "halemu/emu/body3d.hpp"
#include "halemu/emu/physics_backend.hpp"

namespace {

using namespace halemu::emu;  // NOLINT: a benchmark of this one library

const char* const kEngines[] = {"bullet", "ode", "mujoco"};

// state.range(0): engine index; range(1): 0 planar body, 1 the 3-D body (floating root)
void BM_StandingStep(benchmark::State& state) {
  const std::string engine = kEngines[state.range(0)];
  const bool three_d = state.range(1) != 0;
  Environment env;
  env.chair_present = false;
  const BodyModel model =
      three_d ? LoadBody3dModel(BuildBody3dUrdf(WearerBody3dParams(1.60, 68.0)), "3-D wearer")
              : LoadBodyModel(BuildBodyUrdf(DefaultBodyParams()), "standard wearer");
  BackendOptions opt;
  if (three_d) opt.root = RootJoint::kFloating;
  auto b = MakeBackend(engine, model, env, opt);
  if (three_d) {
    b->SetFloatingState(Body3dStandingState(model, env));
  } else {
    b->SetState(StandingState(model, env));
  }
  for (auto _ : state) {
    const BodyState s = b->GetState();
    std::array<double, kNumJoints> tau{};
    for (int j = 0; j < kNumJoints; ++j) tau[j] = -3000.0 * s.q_rad[j] - 5.0 * s.qd_radps[j];
    b->SetJointTorques(tau);
    b->Step();
    benchmark::DoNotOptimize(b->Contacts());
  }
  state.SetLabel(engine + (three_d ? " 3-D body" : " planar body"));
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_StandingStep)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->ArgNames({"engine", "3d"})
    ->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
