// SPDX-License-Identifier: MIT
// fw::Step per call (Google Benchmark), replaying one recorded sit -> stand -> sit cycle of
// the core (step_cycle.hpp) from Init, so every phase's code runs in proportion to a real
// cycle. Instructions per call, independent of machine load: tools/bench-callgrind. Not a test.
//   build/tests/perf/firmware_step_bench
#include <benchmark/benchmark.h>

#include "halemu/fw/controller.hpp"
#include "step_cycle.hpp"

namespace {

using namespace halemu::fw;

void BM_FirmwareStep(benchmark::State& state) {
  const Params params = DefaultParams();
  const test::RecordedCycle cycle = test::RecordCycle(params);
  State s;
  (void)Init(params, &s);
  size_t i = 0;
  for (auto _ : state) {
    // a new cycle from Init once the recording is used up (Init outside the timing)
    if (i == cycle.inputs.size()) {
      state.PauseTiming();
      (void)Init(params, &s);
      i = 0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(Step(params, cycle.inputs[i++], &s));
  }
  state.counters["cycle_periods"] = static_cast<double>(cycle.inputs.size());
}
BENCHMARK(BM_FirmwareStep)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
