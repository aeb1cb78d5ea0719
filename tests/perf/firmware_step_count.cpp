// SPDX-License-Identifier: MIT
// Driver for tools/bench-callgrind: replays the recorded sit -> stand -> sit cycle through
// fw::Step with callgrind collecting only inside the Step calls of each phase (client
// requests), one dump per phase; prints the calls per phase so the script can divide.
// Without valgrind it just runs (the requests are no-ops).
#include <valgrind/callgrind.h>

#include <cstdio>

#include "halemu/fw/controller.hpp"
#include "step_cycle.hpp"

int main() {
  using namespace halemu::fw;
  const Params params = DefaultParams();
  const test::RecordedCycle cycle = test::RecordCycle(params);
  State s;
  (void)Init(params, &s);
  // one dump per run of periods in one phase (the phase the core was in when it started)
  long segment_calls = 0;
  int phase = 0;
  auto dump = [&](int shown) {
    char name[64];
    std::snprintf(name, sizeof name, "phase=%d calls=%ld", shown, segment_calls);
    CALLGRIND_DUMP_STATS_AT(name);
    segment_calls = 0;
  };
  for (const Inputs& in : cycle.inputs) {
    CALLGRIND_TOGGLE_COLLECT;
    const Outputs out = Step(params, in, &s);
    CALLGRIND_TOGGLE_COLLECT;
    ++segment_calls;
    const int now = static_cast<int>(out.telemetry.phase);
    if (now != phase) {
      dump(phase);
      phase = now;
    }
  }
  dump(phase);
  std::printf("calls_total %zu\n", cycle.inputs.size());
  return 0;
}
