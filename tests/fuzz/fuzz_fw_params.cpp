// SPDX-License-Identifier: MIT
// Fuzz harness: hal-firmware's parameter file loader (firmware/app ParseParamsYaml) and the
// core's validation behind it (fw::ValidateParams), on any text.
//
// Properties:
//   - never a crash or undefined behaviour; a refused file gives a message starting with
//     the file's name (docs/firmware-process.md: file, line, column, key, allowed range);
//   - an accepted set passes ValidateParams and round-trips through --print-config's text
//     bit for bit;
//   - an accepted set holds the limits the documentation states, checked here in exact
//     arithmetic (integers, double), not with the validator's float comparisons:
//     docs/controller.md section 5 (pads ordered, COP reference and sit region inside the
//     feet, start COP not trivially true, standing threshold above the standing reference,
//     reference speed at most half the supervisor limit, command limits at or below the
//     ratings 70 / 60 / 40 N m of docs/conventions.md, ROM containing the seated window,
//     timeouts at least two periods, ankle CoM gain at most the rating per cm), params.hpp (control period
//     250 .. 10000 us, torque rate at most the units' 1000 N m/s, gravity compensation
//     0 .. 1.2, load share 0 .. 0.5), every float finite, and every integer field inside the
//     range its error message states (allowed [min, max]), exactly.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_input.hpp"
#include "halemu/fw/app/params_file.hpp"
#include "halemu/fw/params.hpp"

namespace {

namespace fw = halemu::fw;

constexpr char kFile[] = "fuzz.yaml";
constexpr double kRatingNm[3] = {70.0, 60.0, 40.0};  // docs/conventions.md

void Within(const char* what, int index, double v, double lo, double hi) {
  FUZZ_CHECK(std::isfinite(v) && v >= lo && v <= hi,
             "accepted %s[%d] = %.17g outside the documented [%.17g, %.17g]", what, index, v, lo,
             hi);
}

void CheckDocumentedLimits(const fw::Params& p) {
  // every float of the set is finite
  for (size_t i = 0; i < fw::ParamFieldCount(); ++i) {
    const fw::ParamField& f = fw::ParamFields()[i];
    if (f.type != fw::ParamType::kFloat && f.type != fw::ParamType::kFloatArray) continue;
    for (size_t k = 0; k < f.count; ++k) {
      float v = 0.0F;
      std::memcpy(&v, reinterpret_cast<const char*>(&p) + f.offset + k * sizeof(float),
                  sizeof v);
      FUZZ_CHECK(std::isfinite(v), "accepted %s[%zu] is not finite", f.name, k);
    }
  }
  const double period = p.control_period_us;
  Within("control_period_us", -1, period, 250.0, 10000.0);
  // timeouts at least two periods
  Within("unit_timeout_us", -1, p.unit_timeout_us, 2.0 * period, 50000.0);
  Within("shoe_timeout_us", -1, p.shoe_timeout_us, 2.0 * period, 100000.0);
  Within("accel_timeout_us", -1, p.accel_timeout_us, 2.0 * period, 200000.0);
  Within("deadline_max_us", -1, p.deadline_max_us, 1.5 * period, 20.0 * period);
  Within("self_test_us", -1, p.self_test_us, period, 10000000.0);
  // integer fields whose stated range lies beyond float's 2^24 exact integers
  Within("transfer_timeout_margin_us", -1, p.transfer_timeout_margin_us, 500000.0, 30000000.0);
  Within("start_debounce_us", -1, p.start_debounce_us, 100000.0, 3000000.0);
  Within("rearm_us", -1, p.rearm_us, 200000.0, 10000000.0);
  Within("seat_decay_us", -1, p.seat_decay_us, 300000.0, 5000000.0);
  Within("trunk_consistency_debounce_us", -1, p.trunk_consistency_debounce_us, 0.0, 5000000.0);
  Within("tracking_error_debounce_us", -1, p.tracking_error_debounce_us, 0.0, 5000000.0);
  // limits at or below the hardware
  for (int j = 0; j < fw::kNumJoints; ++j) {
    Within("torque_limit_Nm", j, p.torque_limit_Nm[j], 0.0, kRatingNm[j % 3]);
    Within("torque_rate_limit_Nm_per_s", j, p.torque_rate_limit_Nm_per_s[j], 0.0, 1000.0);
  }
  // pads ordered heel < ball < toe on each foot
  for (int s = 0; s < fw::kNumSides; ++s) {
    const double toe = p.pad_x_m[s * 3 + 0], ball = p.pad_x_m[s * 3 + 1],
                 heel = p.pad_x_m[s * 3 + 2];
    FUZZ_CHECK(heel < ball && ball < toe, "side %d pads not ordered: heel %g ball %g toe %g", s,
               heel, ball, toe);
  }
  // the COP reference, the sit region and the start COP inside both feet
  const double heel_max = std::fmax(p.pad_x_m[2], p.pad_x_m[5]);
  const double toe_min = std::fmin(p.pad_x_m[0], p.pad_x_m[3]);
  const double cop_ref = p.cop_ref_m;
  FUZZ_CHECK(heel_max < cop_ref && cop_ref < toe_min, "cop_ref_m %g outside the feet [%g, %g]",
             cop_ref, heel_max, toe_min);
  FUZZ_CHECK(cop_ref - static_cast<double>(p.sit_cop_back_m) >= heel_max - 1e-6 &&
                 cop_ref + static_cast<double>(p.sit_cop_forth_m) <= toe_min + 1e-6,
             "the sit region leaves the feet");
  FUZZ_CHECK(p.start_cop_m > heel_max && p.start_cop_m < toe_min,
             "start_cop_m %g trivially true or unreachable", static_cast<double>(p.start_cop_m));
  // thresholds against references and the supervisor
  FUZZ_CHECK(p.stand_knee_rad > p.stand_knee_ref_rad, "stand_knee_rad not above its reference");
  FUZZ_CHECK(static_cast<double>(p.knee_ref_speed_max_rad_s) <=
                 0.5 * static_cast<double>(p.joint_speed_limit_rad_s) * (1.0 + 1e-6),
             "knee reference speed above half the supervisor limit");
  for (int s = 0; s < fw::kNumSides; ++s) {
    // (7) regulates the model CoM: 1 cm of CoM error commands at most the ankle's rating
    Within("ankle_kp_Nm_per_m", s, p.ankle_kp_Nm_per_m[s], 0.0,
           static_cast<double>(fw::kPowerUnitRatingNm[fw::kAnkle]) / 0.01 * (1.0 + 1e-6));
  }
  // the ROM contains the seated window
  for (int j = 0; j < fw::kJointsPerLeg; ++j) {
    FUZZ_CHECK(p.joint_min_rad[j] <= p.seated_min_rad[j] &&
                   p.seated_min_rad[j] <= p.seated_max_rad[j] &&
                   p.seated_max_rad[j] <= p.joint_max_rad[j],
               "joint type %d: the seated window is not inside the ROM", j);
  }
  Within("gravity_compensation_fraction", -1, p.gravity_compensation_fraction, 0.0, 1.2);
  Within("load_share_min", -1, p.load_share_min, 0.0, 0.5);
}

bool SameBits(const fw::Params& a, const fw::Params& b) {
  for (size_t i = 0; i < fw::ParamFieldCount(); ++i) {
    const fw::ParamField& f = fw::ParamFields()[i];
    const size_t width = f.type == fw::ParamType::kFloat || f.type == fw::ParamType::kFloatArray
                             ? sizeof(float) * f.count
                         : f.type == fw::ParamType::kUint32 ? sizeof(uint32_t)
                         : f.type == fw::ParamType::kUint16 ? sizeof(uint16_t)
                                                             : 1;
    if (std::memcmp(reinterpret_cast<const char*>(&a) + f.offset,
                    reinterpret_cast<const char*>(&b) + f.offset, width) != 0) {
      std::fprintf(stderr, "field %s differs\n", f.name);
      return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 16384) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  fw::Params p = fw::DefaultParams();
  std::string error;
  if (!fw::ParseParamsYaml(text, kFile, &p, &error)) {
    FUZZ_CHECK(error.rfind(kFile, 0) == 0, "the message does not name the file: %s",
               error.c_str());
    return 0;
  }
  const fw::ParamCheck check = fw::ValidateParams(p);
  FUZZ_CHECK(check.status == fw::ParamStatus::kOk, "accepted a set ValidateParams refuses (%s)",
             check.field);
  CheckDocumentedLimits(p);
  // --print-config's text reads back bit for bit
  const std::string printed = fw::FormatParamsYaml(p);
  fw::Params q = fw::DefaultParams();
  FUZZ_CHECK(fw::ParseParamsYaml(printed, "printed.yaml", &q, &error), "printed set refused: %s",
             error.c_str());
  FUZZ_CHECK(SameBits(p, q), "printed set reads back different");
  return 0;
}
