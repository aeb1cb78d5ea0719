// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "halemu/emu/plant.hpp"

/// The recorder: every control period the true and the measured value of every signal, as
/// rows of trace.csv. The column names are a contract (docs/devices.md, "Trace columns").
namespace halemu::emu {

/// Signals that come from outside the plant (the firmware's telemetry, the bus); NaN when
/// unknown, written as an empty field.
struct ExternalSignals {
  double phase = std::numeric_limits<double>::quiet_NaN();  ///< firmware phase
  /// the firmware's joint angles (rad), index side * 3 + joint
  std::array<double, kNumJoints> theta_meas_rad{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double x_cop_meas_m = std::numeric_limits<double>::quiet_NaN();  ///< firmware COP, m
  double cop_pct = std::numeric_limits<double>::quiet_NaN();       ///< firmware COP, %
  double bus_load = std::numeric_limits<double>::quiet_NaN();      ///< 0..1
  /// the firmware's trunk angle (TELEMETRY_JOINTS_L.TRUNK_ANGLE), rad
  double trunk_angle_meas_rad = std::numeric_limits<double>::quiet_NaN();
  /// the firmware's COP reference (TELEMETRY_JOINTS_R.COP_REF_X), m from the ankle axis
  double cop_ref_x_meas_m = std::numeric_limits<double>::quiet_NaN();
  /// the firmware's latched fault bits (TELEMETRY_STATE.FAULT_BITS, docs/safety.md)
  double fault_bits = std::numeric_limits<double>::quiet_NaN();
  /// the firmware's supervisor reaction (TELEMETRY_STATE.REACTION)
  double reaction = std::numeric_limits<double>::quiet_NaN();
  /// the firmware's joint references (TELEMETRY_JOINT_REFS), rad, index side * 3 + joint; an
  /// ankle without an angle reference (it follows the COP) is NaN
  std::array<double, kNumJoints> theta_ref_rad{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
};

/// One row of the trace (SI). Arrays are indexed side * 3 + joint (joints) and
/// side * 3 + pad (pads, toe 0 ball 1 heel 2).
struct TraceRow {
  double t_s = 0.0;
  double phase = 0.0;
  std::array<double, kNumJoints> theta_true_rad{}, theta_meas_rad{}, tau_cmd_Nm{}, tau_applied_Nm{};
  double x_cop_true_m = 0.0, x_cop_meas_m = 0.0, cop_pct = 0.0;
  std::array<double, kNumPads> frf_N{};  ///< measured (device output)
  double trunk_angle_rad = 0.0, seat_force_N = 0.0, hoist_force_N = 0.0;
  double com_x_m = 0.0, com_z_m = 0.0, bus_load = 0.0;
  // appended after the contract columns
  std::array<double, kNumPads> frf_true_N{};  ///< true pad normal forces
  double cop_pct_true = 0.0;
  double pelvis_z_m = 0.0;
  double arm_fx_N = 0.0, arm_fz_N = 0.0, arm_my_Nm = 0.0;
  double accel_x_meas_mps2 = 0.0, accel_z_meas_mps2 = 0.0;
  std::array<double, 2> airbag_meas_kg{};
  // the firmware's telemetry beyond the contract columns (NaN before the first frame)
  double trunk_angle_meas_rad = 0.0, cop_ref_x_meas_m = 0.0;
  double fault_bits = 0.0;  ///< integer 0 .. 2^32-1, written as an integer
  double reaction = 0.0;
  /// the firmware's joint references, rad, side * 3 + joint (NaN: none shown yet / the ankle
  /// follows the COP); columns theta_<joint>_<side>_ref
  std::array<double, kNumJoints> theta_ref_rad{};
  // the medio-lateral signals (issue 18; docs/outputs.md, "The medio-lateral columns")
  double y_cop_true_m = 0.0, y_cop_meas_m = 0.0, com_y_m = 0.0;
  double pelvis_roll_rad = 0.0, pelvis_yaw_rad = 0.0;
  /// each bar's force on him, index side * 3 + axis (x, y, z); columns hand_<l|r>_f<x|y|z>
  std::array<double, 6> hand_force_N{};
  /// the 3-D body's passive joints, index name * 2 + side (kTracedPassiveNames); columns
  /// theta_<name>_<l|r>_true; 0 on the planar body
  std::array<double, 2 * kNumTracedPassive> passive_q_rad{};
};

/// Fills a row from the plant's truth and measurements and the outside signals.
TraceRow MakeTraceRow(const PlantTruth& truth, const PlantMeasurements& meas,
                      const ExternalSignals& external);

/// The header line of trace.csv (no newline): t, phase, theta_hip_l_true, theta_hip_l_meas,
/// tau_hip_l_cmd, tau_hip_l_applied, ... (joints hip, knee, ankle; sides l, r), x_cop_true,
/// x_cop_meas, cop_pct, frf_toe_l ... frf_heel_r, trunk_angle, seat_force, hoist_force,
/// com_x, com_z, bus_load, then the appended columns (the medio-lateral ones last: y_cop_true,
/// y_cop_meas, com_y, pelvis_roll, pelvis_yaw, hand_l_fx .. hand_r_fz, theta_hip_abd_l_true
/// .. theta_elbow_r_true).
std::string TraceCsvHeader();
/// One row as a CSV line (no newline); NaN as an empty field; %.9g.
std::string TraceCsvLine(const TraceRow& row);
/// Writes `v` exactly as printf("%.9g", v) does into `out` (at least 32 chars; no NUL) and
/// returns the length: the trace's number format. Any double, NaN as printf writes it.
size_t FormatPercent9g(double v, char* out);

/// Keeps every row of a run.
class Recorder {
 public:
  /// Reserves room for `expected_rows` (no allocation while recording up to that).
  explicit Recorder(std::size_t expected_rows = 0) { rows_.reserve(expected_rows); }
  void Clear() { rows_.clear(); }
  void Record(const TraceRow& row) { rows_.push_back(row); }
  void Record(const PlantTruth& truth, const PlantMeasurements& meas,
              const ExternalSignals& external) {
    rows_.push_back(MakeTraceRow(truth, meas, external));
  }
  const std::vector<TraceRow>& Rows() const { return rows_; }
  /// Header and every row, one per line.
  void WriteCsv(std::ostream& out) const;
  /// Writes trace.csv at path; throws std::runtime_error naming the path if it cannot.
  void WriteCsvFile(const std::string& path) const;

 private:
  std::vector<TraceRow> rows_;
};

}  // namespace halemu::emu
