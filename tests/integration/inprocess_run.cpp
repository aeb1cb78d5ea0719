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
#include <vector>

#include "halemu/fw/app/params_file.hpp"
#include "inprocess_link.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCENARIO.yaml [bullet|ode] [trace.csv]\n", argv[0]);
    return 2;
  }
  try {
    const auto scenario = halemu::emu::LoadScenario(argv[1]);
    auto params = halemu::test::ScenarioFirmwareParams(scenario);
    // tuning: HALEMU_TUNE="start_cop_m=0.02 knee_kp_Nm_per_rad=[400,400]", parsed by the
    // firmware's own params file loader over the scenario's parameters
    if (const char* tune = std::getenv("HALEMU_TUNE")) {
      std::istringstream in(tune);
      std::string kv, yaml;
      while (in >> kv) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos) {
          std::fprintf(stderr, "HALEMU_TUNE: expected name=value, got '%s'\n", kv.c_str());
          return 2;
        }
        yaml += kv.substr(0, eq) + ": " + kv.substr(eq + 1) + "\n";
      }
      std::string error;
      if (!halemu::fw::ParseParamsYaml(yaml, "HALEMU_TUNE", &params, &error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
      }
    }
    std::vector<halemu::fw::Telemetry> tm;
    const auto result = halemu::test::RunInProcess(scenario, argc > 2 ? argv[2] : "bullet",
                                                   params, argc > 3 ? &tm : nullptr);
    std::printf("%s", result.Describe().c_str());
    if (argc > 3) {
      std::ofstream out(argv[3]);
      out << halemu::emu::TraceCsvHeader() << '\n';
      for (const auto& row : result.rows) out << halemu::emu::TraceCsvLine(row) << '\n';
      // the firmware's own view, one row per period: TRACE.csv.fw.csv
      std::ofstream fw(std::string(argv[3]) + ".fw.csv");
      fw << "t,phase,faults,off,start_bits,cop_ref,x_cop,knee_ref_l,knee_ref_r,hip_ref_l,"
            "hip_ref_r,hip_sat_l,trunk,g_hip_l,g_knee_l,g_ankle_l,law_hip_l,law_knee_l,"
            "law_ankle_l,law_hip_r,law_knee_r,law_ankle_r,frf_per_kg\n";
      for (size_t i = 0; i < tm.size(); ++i) {
        const auto& t = tm[i];
        fw << (i < result.rows.size() ? result.rows[i].t_s : 0.0) << ',' << int(t.phase) << ','
           << t.fault_bits << ',' << int(t.joint_off_mask) << ',' << int(t.start_conditions)
           << ',' << t.cop_ref_m << ',' << t.x_cop_m << ',' << t.knee_ref_rad[0] << ','
           << t.knee_ref_rad[1] << ',' << t.hip_ref_rad[0] << ',' << t.hip_ref_rad[1] << ','
           << int(t.hip_ref_saturated[0]) << ',' << t.trunk_angle_rad << ','
           << t.gravity_torque_Nm[0] << ',' << t.gravity_torque_Nm[1] << ','
           << t.gravity_torque_Nm[2] << ',' << t.law_torque_Nm[0] << ',' << t.law_torque_Nm[1]
           << ',' << t.law_torque_Nm[2] << ',' << t.law_torque_Nm[3] << ','
           << t.law_torque_Nm[4] << ',' << t.law_torque_Nm[5] << ',' << t.frf_per_kg_N_per_kg
           << '\n';
      }
    }
    return result.AllPass() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
