// SPDX-License-Identifier: MIT
#include "halemu/emu/recorder.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <stdexcept>

namespace halemu::emu {

namespace {
const char* const kSide[2] = {"l", "r"};
const char* const kPad[3] = {"toe", "ball", "heel"};

void Field(std::string* line, double v) {
  line->push_back(',');
  if (std::isnan(v)) return;
  // "%.9g" exactly (std::to_chars with a precision is specified as printf's %g), without
  // printf's multi-precision path: a run formats ~75 numbers per period
  char buf[32];
  const std::to_chars_result r =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  line->append(buf, static_cast<size_t>(r.ptr - buf));
}
}  // namespace

TraceRow MakeTraceRow(const PlantTruth& truth, const PlantMeasurements& meas,
                      const ExternalSignals& external) {
  TraceRow r;
  r.t_s = static_cast<double>(truth.t_us) * 1e-6;
  r.phase = external.phase;
  for (int i = 0; i < kNumJoints; ++i) {
    r.theta_true_rad[i] = truth.q_rad[i];
    r.theta_meas_rad[i] = external.theta_meas_rad[i];
    r.tau_cmd_Nm[i] = truth.tau_cmd_Nm[i];
    r.tau_applied_Nm[i] = truth.tau_applied_Nm[i];
  }
  r.x_cop_true_m = truth.x_cop_m;
  r.x_cop_meas_m = external.x_cop_meas_m;
  r.cop_pct = external.cop_pct;
  for (int side = 0; side < 2; ++side) {
    const bool have = meas.shoes[side].seq > 0;
    for (int p = 0; p < 3; ++p) {
      r.frf_N[side * 3 + p] = have ? meas.shoes[side].frf_N[p] : std::nan("");
      r.frf_true_N[side * 3 + p] = truth.pad_normal_N[side * 3 + p];
    }
    r.airbag_meas_kg[side] = have ? meas.shoes[side].airbag_kg : std::nan("");
  }
  r.trunk_angle_rad = truth.trunk_angle_rad;
  r.seat_force_N = truth.seat_force_N;
  r.hoist_force_N = truth.hoist_force_N;
  r.com_x_m = truth.com_m.x();
  r.com_z_m = truth.com_m.z();
  r.bus_load = external.bus_load;
  r.cop_pct_true = truth.cop_pct;
  r.pelvis_z_m = truth.pelvis_m.z();
  r.arm_fx_N = truth.arms.force_x_N;
  r.arm_fz_N = truth.arms.force_z_N;
  r.arm_my_Nm = truth.arms.moment_y_Nm;
  const bool accel = meas.accel.seq > 0;
  r.accel_x_meas_mps2 = accel ? meas.accel.specific_force_mps2[0] : std::nan("");
  r.accel_z_meas_mps2 = accel ? meas.accel.specific_force_mps2[2] : std::nan("");
  r.trunk_angle_meas_rad = external.trunk_angle_meas_rad;
  r.cop_ref_x_meas_m = external.cop_ref_x_meas_m;
  r.fault_bits = external.fault_bits;
  r.reaction = external.reaction;
  r.theta_ref_rad = external.theta_ref_rad;
  return r;
}

std::string TraceCsvHeader() {
  std::string h = "t,phase";
  for (int j = 0; j < 3; ++j) {
    for (int side = 0; side < 2; ++side) {
      const std::string js = std::string(JointName(j)) + "_" + kSide[side];
      for (const char* column : {"theta_%_true", "theta_%_meas", "tau_%_cmd", "tau_%_applied"}) {
        std::string name(column);
        name.replace(name.find('%'), 1, js);
        h += ',';
        h += name;
      }
    }
  }
  h += ",x_cop_true,x_cop_meas,cop_pct";
  for (int side = 0; side < 2; ++side) {
    for (int p = 0; p < 3; ++p) h += std::string(",frf_") + kPad[p] + "_" + kSide[side];
  }
  h += ",trunk_angle,seat_force,hoist_force,com_x,com_z,bus_load";
  // appended columns (not part of the original contract; readers go by name)
  for (int side = 0; side < 2; ++side) {
    for (int p = 0; p < 3; ++p) h += std::string(",frf_") + kPad[p] + "_" + kSide[side] + "_true";
  }
  h += ",cop_pct_true,pelvis_z,arm_fx,arm_fz,arm_my,accel_x_meas,accel_z_meas,airbag_l,airbag_r";
  h += ",trunk_angle_meas,cop_ref_x_meas,fault_bits,reaction";
  // the firmware's joint references, in the order of the joint columns above
  for (int j = 0; j < 3; ++j) {
    for (int side = 0; side < 2; ++side) {
      h += std::string(",theta_") + JointName(j) + "_" + kSide[side] + "_ref";
    }
  }
  return h;
}

std::string TraceCsvLine(const TraceRow& r) {
  std::string line;
  line.reserve(700);
  char t[32];
  std::snprintf(t, sizeof t, "%.6f", r.t_s);
  line = t;
  Field(&line, r.phase);
  for (int j = 0; j < 3; ++j) {
    for (int side = 0; side < 2; ++side) {
      const int i = side * 3 + j;
      Field(&line, r.theta_true_rad[i]);
      Field(&line, r.theta_meas_rad[i]);
      Field(&line, r.tau_cmd_Nm[i]);
      Field(&line, r.tau_applied_Nm[i]);
    }
  }
  Field(&line, r.x_cop_true_m);
  Field(&line, r.x_cop_meas_m);
  Field(&line, r.cop_pct);
  for (double f : r.frf_N) Field(&line, f);
  Field(&line, r.trunk_angle_rad);
  Field(&line, r.seat_force_N);
  Field(&line, r.hoist_force_N);
  Field(&line, r.com_x_m);
  Field(&line, r.com_z_m);
  Field(&line, r.bus_load);
  for (double f : r.frf_true_N) Field(&line, f);
  Field(&line, r.cop_pct_true);
  Field(&line, r.pelvis_z_m);
  Field(&line, r.arm_fx_N);
  Field(&line, r.arm_fz_N);
  Field(&line, r.arm_my_Nm);
  Field(&line, r.accel_x_meas_mps2);
  Field(&line, r.accel_z_meas_mps2);
  Field(&line, r.airbag_meas_kg[0]);
  Field(&line, r.airbag_meas_kg[1]);
  Field(&line, r.trunk_angle_meas_rad);
  Field(&line, r.cop_ref_x_meas_m);
  // fault bits exactly (%.9g would round a 10-digit word)
  line.push_back(',');
  if (!std::isnan(r.fault_bits)) {
    char bits[24];
    std::snprintf(bits, sizeof bits, "%.0f", r.fault_bits);
    line.append(bits);
  }
  Field(&line, r.reaction);
  for (int j = 0; j < 3; ++j) {
    for (int side = 0; side < 2; ++side) Field(&line, r.theta_ref_rad[side * 3 + j]);
  }
  return line;
}

void Recorder::WriteCsv(std::ostream& out) const {
  out << TraceCsvHeader() << '\n';
  for (const TraceRow& r : rows_) out << TraceCsvLine(r) << '\n';
}

void Recorder::WriteCsvFile(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the trace");
  WriteCsv(out);
  if (!out) throw std::runtime_error(path + ": error while writing the trace");
}

}  // namespace halemu::emu
