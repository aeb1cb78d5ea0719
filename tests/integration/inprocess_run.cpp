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
#define HALEMU_TUNE_SIDES(f) if (k == #f) params.f.fill(v); else
        HALEMU_TUNE_FIELD(start_cop_m) HALEMU_TUNE_FIELD(start_frf_N_per_kg)
        HALEMU_TUNE_FIELD(start_hip_rad) HALEMU_TUNE_FIELD(start_trunk_rad)
        HALEMU_TUNE_FIELD(cop_ref_m) HALEMU_TUNE_FIELD(rise_period_s)
        HALEMU_TUNE_FIELD(descent_period_s) HALEMU_TUNE_FIELD(knee_ref_speed_max_rad_s)
        HALEMU_TUNE_FIELD(hip_ref_speed_max_rad_s) HALEMU_TUNE_FIELD(trunk_ref_max_rad)
        HALEMU_TUNE_FIELD(trunk_ref_min_rad) HALEMU_TUNE_FIELD(stand_knee_ref_rad)
        HALEMU_TUNE_FIELD(gravity_compensation_fraction) HALEMU_TUNE_FIELD(start_debounce_us)
        HALEMU_TUNE_FIELD(knee_spring_compensation_fraction)
        HALEMU_TUNE_FIELD(sit_spring_compensation_fraction)
        HALEMU_TUNE_FIELD(sit_cop_back_m) HALEMU_TUNE_FIELD(sit_cop_forth_m)
        HALEMU_TUNE_FIELD(sit_debounce_us) HALEMU_TUNE_FIELD(seat_knee_margin_rad)
        HALEMU_TUNE_FIELD(seat_decay_us) HALEMU_TUNE_FIELD(descent_knee_extra_rad)
        HALEMU_TUNE_FIELD(hat_com_m) HALEMU_TUNE_FIELD(hat_mass_kg)
        HALEMU_TUNE_FIELD(torque_rate_limit_Nm_per_s) HALEMU_TUNE_FIELD(rise_ramp_in_us) HALEMU_TUNE_FIELD(hip_ref_max_rad) HALEMU_TUNE_FIELD(stand_trunk_ref_max_rad)
        if (k == "g_hip") params.gravity_compensation_joint_fraction[0] = v; else
        if (k == "g_knee") params.gravity_compensation_joint_fraction[1] = v; else
        HALEMU_TUNE_FIELD(cop_trim_gain_per_s) HALEMU_TUNE_FIELD(cop_trim_max_m)
        HALEMU_TUNE_FIELD(cop_trim_min_load_fraction)
        HALEMU_TUNE_FIELD(airbag_time_constant_s) HALEMU_TUNE_FIELD(cop_limit_margin_m)
        HALEMU_TUNE_SIDES(hip_kp_Nm_per_rad) HALEMU_TUNE_SIDES(hip_kd_Nms_per_rad)
        HALEMU_TUNE_SIDES(knee_kp_Nm_per_rad) HALEMU_TUNE_SIDES(knee_kd_Nms_per_rad)
        HALEMU_TUNE_SIDES(ankle_kp_Nm_per_m) HALEMU_TUNE_SIDES(ankle_kd_Nms_per_m)
        { std::fprintf(stderr, "unknown tune key %s\n", k.c_str()); return 2; }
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
            "hip_ref_r,hip_sat_l,trunk,cop_trim,g_hip_l,g_knee_l,g_ankle_l,law_hip_l,law_knee_l,"
            "law_ankle_l,law_hip_r,law_knee_r,law_ankle_r,frf_per_kg\n";
      for (size_t i = 0; i < tm.size(); ++i) {
        const auto& t = tm[i];
        fw << (i < result.rows.size() ? result.rows[i].t_s : 0.0) << ',' << int(t.phase) << ','
           << t.fault_bits << ',' << int(t.joint_off_mask) << ',' << int(t.start_conditions)
           << ',' << t.cop_ref_m << ',' << t.x_cop_m << ',' << t.knee_ref_rad[0] << ','
           << t.knee_ref_rad[1] << ',' << t.hip_ref_rad[0] << ',' << t.hip_ref_rad[1] << ','
           << int(t.hip_ref_saturated[0]) << ',' << t.trunk_angle_rad << ',' << t.cop_trim_m << ','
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
