// SPDX-License-Identifier: MIT
// Runs one scenario with the firmware core in-process (no bus) and writes its trace: the
// tool used to tune the plant against the closed-loop test.
//   inprocess_run SCENARIO [ENGINE] [TRACE.csv]
#include <cstdio>
#include <exception>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "inprocess_link.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCENARIO.yaml [bullet|ode] [trace.csv]\n", argv[0]);
    return 2;
  }
  try {
    const auto scenario = halemu::emu::LoadScenario(argv[1]);
    auto params = halemu::fw::DefaultParams();
    // tuning: HALEMU_TUNE="start_cop_m=0.02 start_frf_N_per_kg=2.0"
    if (const char* tune = std::getenv("HALEMU_TUNE")) {
      std::istringstream in(tune);
      std::string kv;
      while (in >> kv) {
        const auto eq = kv.find('=');
        const std::string k = kv.substr(0, eq);
        const float v = std::stof(kv.substr(eq + 1));
#define HALEMU_TUNE_FIELD(f) if (k == #f) params.f = static_cast<decltype(params.f)>(v); else
        HALEMU_TUNE_FIELD(start_cop_m) HALEMU_TUNE_FIELD(start_frf_N_per_kg)
        HALEMU_TUNE_FIELD(start_hip_rad) HALEMU_TUNE_FIELD(start_trunk_rad)
        HALEMU_TUNE_FIELD(cop_ref_m) HALEMU_TUNE_FIELD(rise_period_s)
        HALEMU_TUNE_FIELD(gravity_compensation_fraction) HALEMU_TUNE_FIELD(start_debounce_us)
        { std::fprintf(stderr, "unknown tune key %s\n", k.c_str()); return 2; }
      }
    }
    const auto result = halemu::test::RunInProcess(scenario, argc > 2 ? argv[2] : "bullet",
                                                   params);
    std::printf("%s", result.Describe().c_str());
    if (argc > 3) {
      std::ofstream out(argv[3]);
      out << halemu::emu::TraceCsvHeader() << '\n';
      for (const auto& row : result.rows) out << halemu::emu::TraceCsvLine(row) << '\n';
    }
    return result.AllPass() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
