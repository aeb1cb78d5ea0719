// SPDX-License-Identifier: MIT
#include "halemu/emu/recorder.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <stdexcept>

namespace halemu::emu {

namespace {
const char* const kSide[2] = {"l", "r"};
const char* const kPad[3] = {"toe", "ball", "heel"};

void Field(std::string* line, double v) {
  line->push_back(',');
  if (std::isnan(v)) return;
  char buf[32];
  line->append(buf, FormatPercent9g(v, buf));
}

// 10^k for k = 0..27, each exact in x87 extended precision (5^27 < 2^64)
long double Pow10(int k) {
  static const auto kTable = [] {
    std::array<long double, 28> t{};
    long double p = 1.0L;
    for (auto& e : t) {
      e = p;
      p *= 10.0L;
    }
    return t;
  }();
  return kTable[static_cast<size_t>(k)];
}

size_t SlowPercent9g(double v, char* out) {
  // std::to_chars with a precision is specified as printf's %g
  const std::to_chars_result r = std::to_chars(out, out + 32, v, std::chars_format::general, 9);
  return static_cast<size_t>(r.ptr - out);
}
}  // namespace

size_t FormatPercent9g(double v, char* out) {
  // The 9 significant digits from one product in extended precision: a * 10^k for the k that
  // puts it in [1e8, 1e9) is correctly rounded to 64 bits, so within 1e9 * 2^-64 = 5.4e-11
  // of the exact decimal value; unless that lies within 1e-6 of a rounding tie, rounding it
  // to the nearest integer gives printf's 9 digits. Ties, zero, infinities, NaN, extended
  // precision that is not 64 bits, and magnitudes outside 1e-18..1e18 go through
  // std::to_chars (the trace's numbers are ~1e-6..1e4; a run formats ~75 a period).
  static_assert(sizeof(long double) >= 10, "x87 extended precision expected");
  const double a = std::fabs(v);
  if (std::numeric_limits<long double>::digits != 64 || !(a >= 1e-18 && a < 1e18)) {
    return SlowPercent9g(v, out);
  }
  // decimal exponent from the binary one (floor(e2 log10 2) is within one of it; the loop
  // below settles it), without a log10 call
  int e2 = 0;
  (void)std::frexp(a, &e2);
  int e10 = static_cast<int>(std::floor(static_cast<double>(e2 - 1) * 0.30102999566398120));
  long double scaled = 0.0L;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int k = 8 - e10;
    scaled = k >= 0 ? static_cast<long double>(a) * Pow10(k) : static_cast<long double>(a) / Pow10(-k);
    if (scaled < 1e8L) {
      --e10;
    } else if (scaled >= 1e9L) {
      ++e10;
    } else {
      break;
    }
  }
  if (!(scaled >= 1e8L && scaled < 1e9L)) return SlowPercent9g(v, out);
  const long double whole = std::floor(scaled);
  const long double frac = scaled - whole;
  if (std::fabs(frac - 0.5L) < 1e-6L) return SlowPercent9g(v, out);
  auto m = static_cast<uint64_t>(whole) + (frac > 0.5L ? 1U : 0U);
  if (m == 1000000000U) {
    m = 100000000U;
    ++e10;
  }
  // the 9 digits, then printf's %g layout: exponent form if X < -4 or X >= 9, trailing
  // zeros (and a bare point) removed
  char digits[9];
  for (int i = 8; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + m % 10U);
    m /= 10U;
  }
  int n_digits = 9;
  while (n_digits > 1 && digits[n_digits - 1] == '0') --n_digits;
  size_t n = 0;
  if (v < 0) out[n++] = '-';
  if (e10 < -4 || e10 >= 9) {
    out[n++] = digits[0];
    if (n_digits > 1) {
      out[n++] = '.';
      for (int i = 1; i < n_digits; ++i) out[n++] = digits[i];
    }
    out[n++] = 'e';
    out[n++] = e10 < 0 ? '-' : '+';
    const int x = e10 < 0 ? -e10 : e10;
    if (x >= 100) out[n++] = static_cast<char>('0' + x / 100);
    out[n++] = static_cast<char>('0' + (x / 10) % 10);
    out[n++] = static_cast<char>('0' + x % 10);
    return n;
  }
  if (e10 >= 0) {
    // X + 1 digits before the point
    for (int i = 0; i <= e10; ++i) out[n++] = i < n_digits ? digits[i] : '0';
    if (n_digits > e10 + 1) {
      out[n++] = '.';
      for (int i = e10 + 1; i < n_digits; ++i) out[n++] = digits[i];
    }
    return n;
  }
  out[n++] = '0';
  out[n++] = '.';
  for (int i = 0; i < -e10 - 1; ++i) out[n++] = '0';
  for (int i = 0; i < n_digits; ++i) out[n++] = digits[i];
  return n;
}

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
  r.y_cop_true_m = truth.y_cop_m;
  r.y_cop_meas_m = truth.y_cop_meas_m;
  r.com_y_m = truth.com_m.y();
  r.pelvis_roll_rad = truth.pelvis_roll_rad;
  r.pelvis_yaw_rad = truth.pelvis_yaw_rad;
  for (int side = 0; side < 2; ++side) {
    for (int a = 0; a < 3; ++a) r.hand_force_N[side * 3 + a] = truth.hand_force_N[side](a);
  }
  r.passive_q_rad = truth.passive_joint_q_rad;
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
  // the medio-lateral signals (issue 18)
  h += ",y_cop_true,y_cop_meas,com_y,pelvis_roll,pelvis_yaw";
  for (int side = 0; side < 2; ++side) {
    for (const char* axis : {"x", "y", "z"}) h += std::string(",hand_") + kSide[side] + "_f" + axis;
  }
  for (int n = 0; n < kNumTracedPassive; ++n) {
    for (int side = 0; side < 2; ++side) {
      h += std::string(",theta_") + kTracedPassiveNames[n] + "_" + kSide[side] + "_true";
    }
  }
  return h;
}

std::string TraceCsvLine(const TraceRow& r) {
  std::string line;
  line.reserve(900);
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
  Field(&line, r.y_cop_true_m);
  Field(&line, r.y_cop_meas_m);
  Field(&line, r.com_y_m);
  Field(&line, r.pelvis_roll_rad);
  Field(&line, r.pelvis_yaw_rad);
  for (double f : r.hand_force_N) Field(&line, f);
  for (double q : r.passive_q_rad) Field(&line, q);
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
