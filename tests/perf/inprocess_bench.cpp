// SPDX-License-Identifier: MIT
// The whole loop with no transport at all: the firmware core in-process against the plant
// (tests/integration's InProcessLink, the same period order as RunInProcess), with the trace
// row formatted as halemu run writes it, timed per part in the same run: the lower bound of
// what any bus costs on top of the physics. Not a test:
//   build/tests/perf/inprocess_bench SCENARIO [bullet|ode]
#include <time.h>

#include <cstdio>
#include <exception>
#include <string>

#include "halemu/emu/oracle.hpp"
#include "halemu/emu/recorder.hpp"
#include "inprocess_link.hpp"

namespace {

double Now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCENARIO.yaml [bullet|ode]\n", argv[0]);
    return 2;
  }
  try {
    namespace emu = halemu::emu;
    namespace fw = halemu::fw;
    const std::string engine = argc > 2 ? argv[2] : "bullet";
    const emu::Scenario scenario = emu::LoadScenario(argv[1]);
    const fw::Params params = halemu::test::ScenarioFirmwareParams(scenario);
    emu::Plant plant(scenario, engine);
    emu::Oracle oracle(plant);
    fw::State state{};
    (void)fw::Init(params, &state);
    halemu::test::InProcessLink link;
    double physics_wall = 0.0, physics_cpu = 0.0, step_wall = 0.0;
    size_t bytes = 0, periods = 0;
    const double cpu0 = Now(CLOCK_PROCESS_CPUTIME_ID), wall0 = Now(CLOCK_MONOTONIC);
    while (!plant.Finished()) {
      // the core answers this period's samples, then physics advances one period
      const double s0 = Now(CLOCK_MONOTONIC);
      const fw::Inputs in = link.MakeInputs(plant.Measurements(), plant.TimeUs());
      const fw::Outputs out = fw::Step(params, in, &state);
      plant.ApplyCommands(halemu::test::InProcessLink::Commands(out));
      plant.SetMonitor(halemu::test::InProcessLink::Monitor(out.telemetry));
      const double p0 = Now(CLOCK_MONOTONIC);
      step_wall += p0 - s0;
      // physics CPU on every 16th period (the thread CPU clock is a syscall here)
      const bool sample = periods % 16 == 0;
      const double c0 = sample ? Now(CLOCK_THREAD_CPUTIME_ID) : 0.0;
      plant.Advance();
      if (sample) physics_cpu += 16.0 * (Now(CLOCK_THREAD_CPUTIME_ID) - c0);
      physics_wall += Now(CLOCK_MONOTONIC) - p0;
      oracle.Observe(plant.Truth(), static_cast<int>(out.telemetry.phase));
      bytes += emu::TraceCsvLine(emu::MakeTraceRow(plant.Truth(), plant.Measurements(),
                                                   halemu::test::InProcessLink::External(
                                                       out.telemetry)))
                   .size();
      ++periods;
    }
    const double cpu = Now(CLOCK_PROCESS_CPUTIME_ID) - cpu0, wall = Now(CLOCK_MONOTONIC) - wall0;
    const double sim = plant.TimeS();
    std::printf("| engine | periods | CPU real-time factor | CPU loop/physics | wall real-time "
                "factor | wall loop/physics | physics CPU us/period | core Step + link wall "
                "us/period | trace bytes |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    std::printf("| %s | %zu | %.2f | %.3f | %.2f | %.3f | %.1f | %.2f | %zu |\n", engine.c_str(),
                periods, sim / cpu, cpu / physics_cpu, sim / wall, wall / physics_wall,
                physics_cpu * 1e6 / static_cast<double>(periods),
                step_wall * 1e6 / static_cast<double>(periods), bytes);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
