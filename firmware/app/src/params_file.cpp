// SPDX-License-Identifier: MIT
#include "halemu/fw/app/params_file.hpp"

#include <sys/stat.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <type_traits>
#include <vector>

namespace halemu::fw {
namespace {

// the type tag and length of a member type
template <typename T>
struct FieldTraits;
template <>
struct FieldTraits<float> {
  static constexpr ParamType kType = ParamType::kFloat;
  static constexpr size_t kCount = 1;
};
template <>
struct FieldTraits<uint32_t> {
  static constexpr ParamType kType = ParamType::kUint32;
  static constexpr size_t kCount = 1;
};
template <>
struct FieldTraits<uint16_t> {
  static constexpr ParamType kType = ParamType::kUint16;
  static constexpr size_t kCount = 1;
};
template <>
struct FieldTraits<bool> {
  static constexpr ParamType kType = ParamType::kBool;
  static constexpr size_t kCount = 1;
};
template <>
struct FieldTraits<LoadShareRule> {
  static constexpr ParamType kType = ParamType::kLoadShareRule;
  static constexpr size_t kCount = 1;
};
template <size_t N>
struct FieldTraits<std::array<float, N>> {
  static constexpr ParamType kType = ParamType::kFloatArray;
  static constexpr size_t kCount = N;
};

template <typename T>
constexpr ParamField MakeField(const char* name, size_t offset) {
  return ParamField{name, FieldTraits<T>::kType, offset, FieldTraits<T>::kCount};
}

static_assert(std::is_standard_layout_v<Params>, "offsetof needs a standard-layout Params");

// one row per fw::Params member (tests/firmware/app_params_file_test.cpp parses params.hpp and
// fails if a member is missing here)
#define HALEMU_PARAM_FIELD(member) \
  MakeField<decltype(Params::member)>(#member, offsetof(Params, member))
const ParamField kFields[] = {
    HALEMU_PARAM_FIELD(control_period_us),
    HALEMU_PARAM_FIELD(shank_mass_kg),
    HALEMU_PARAM_FIELD(shank_com_m),
    HALEMU_PARAM_FIELD(shank_length_m),
    HALEMU_PARAM_FIELD(thigh_mass_kg),
    HALEMU_PARAM_FIELD(thigh_com_m),
    HALEMU_PARAM_FIELD(thigh_length_m),
    HALEMU_PARAM_FIELD(hat_mass_kg),
    HALEMU_PARAM_FIELD(hat_com_m),
    HALEMU_PARAM_FIELD(suit_shank_mass_kg),
    HALEMU_PARAM_FIELD(suit_shank_com_m),
    HALEMU_PARAM_FIELD(suit_thigh_mass_kg),
    HALEMU_PARAM_FIELD(suit_thigh_com_m),
    HALEMU_PARAM_FIELD(suit_waist_mass_kg),
    HALEMU_PARAM_FIELD(suit_waist_com_m),
    HALEMU_PARAM_FIELD(total_mass_kg),
    HALEMU_PARAM_FIELD(gravity_mps2),
    HALEMU_PARAM_FIELD(pot_offset_counts),
    HALEMU_PARAM_FIELD(pot_scale_rad_per_count),
    HALEMU_PARAM_FIELD(torque_per_current_Nm_per_A),
    HALEMU_PARAM_FIELD(pad_x_m),
    HALEMU_PARAM_FIELD(joint_speed_cutoff_Hz),
    HALEMU_PARAM_FIELD(cop_speed_cutoff_Hz),
    HALEMU_PARAM_FIELD(cop_min_load_N),
    HALEMU_PARAM_FIELD(trunk_time_constant_s),
    HALEMU_PARAM_FIELD(trunk_accel_gate_mps2),
    HALEMU_PARAM_FIELD(trunk_align_window_s),
    HALEMU_PARAM_FIELD(trunk_align_spread_max_rad),
    HALEMU_PARAM_FIELD(trunk_align_pots_spread_max_rad),
    HALEMU_PARAM_FIELD(trunk_align_timeout_s),
    HALEMU_PARAM_FIELD(start_hip_rad),
    HALEMU_PARAM_FIELD(start_trunk_rad),
    HALEMU_PARAM_FIELD(start_cop_m),
    HALEMU_PARAM_FIELD(start_frf_N_per_kg),
    HALEMU_PARAM_FIELD(start_debounce_us),
    HALEMU_PARAM_FIELD(rearm_us),
    HALEMU_PARAM_FIELD(stand_knee_rad),
    HALEMU_PARAM_FIELD(stand_debounce_us),
    HALEMU_PARAM_FIELD(stand_settle_us),
    HALEMU_PARAM_FIELD(sit_cop_back_m),
    HALEMU_PARAM_FIELD(sit_cop_forth_m),
    HALEMU_PARAM_FIELD(sit_debounce_us),
    HALEMU_PARAM_FIELD(seat_knee_margin_rad),
    HALEMU_PARAM_FIELD(seat_height_margin_m),
    HALEMU_PARAM_FIELD(seat_debounce_us),
    HALEMU_PARAM_FIELD(seat_frf_drop_fraction),
    HALEMU_PARAM_FIELD(seat_evidence_required),
    HALEMU_PARAM_FIELD(seat_search_knee_speed_rad_s),
    HALEMU_PARAM_FIELD(seat_search_knee_extra_rad),
    HALEMU_PARAM_FIELD(seat_search_depth_m),
    HALEMU_PARAM_FIELD(seat_search_wait_us),
    HALEMU_PARAM_FIELD(seat_decay_us),
    HALEMU_PARAM_FIELD(rise_period_s),
    HALEMU_PARAM_FIELD(rise_ramp_in_us),
    HALEMU_PARAM_FIELD(descent_period_s),
    HALEMU_PARAM_FIELD(descent_lean_margin_m),
    HALEMU_PARAM_FIELD(descent_lean_max_us),
    HALEMU_PARAM_FIELD(descent_ankle_kp_Nm_per_rad),
    HALEMU_PARAM_FIELD(rise_ankle_gain_fraction),
    HALEMU_PARAM_FIELD(descent_ankle_kd_Nms_per_rad),
    HALEMU_PARAM_FIELD(descent_ankle_end_default_rad),
    HALEMU_PARAM_FIELD(descent_hip_ref_speed_max_rad_s),
    HALEMU_PARAM_FIELD(descent_lean_cop_speed_mps),
    HALEMU_PARAM_FIELD(descent_ankle_extra_rad),
    HALEMU_PARAM_FIELD(stand_knee_ref_rad),
    HALEMU_PARAM_FIELD(descent_knee_extra_rad),
    HALEMU_PARAM_FIELD(knee_ref_speed_max_rad_s),
    HALEMU_PARAM_FIELD(cop_ref_m),
    HALEMU_PARAM_FIELD(hip_ref_speed_max_rad_s),
    HALEMU_PARAM_FIELD(cop_trim_gain_per_s),
    HALEMU_PARAM_FIELD(cop_trim_descent_gain_per_s),
    HALEMU_PARAM_FIELD(cop_trim_max_m),
    HALEMU_PARAM_FIELD(cop_trim_min_load_fraction),
    HALEMU_PARAM_FIELD(hip_ref_max_rad),
    HALEMU_PARAM_FIELD(ref_rom_margin_rad),
    HALEMU_PARAM_FIELD(trunk_ref_min_rad),
    HALEMU_PARAM_FIELD(trunk_ref_max_rad),
    HALEMU_PARAM_FIELD(stand_trunk_ref_max_rad),
    HALEMU_PARAM_FIELD(hip_kp_Nm_per_rad),
    HALEMU_PARAM_FIELD(hip_kd_Nms_per_rad),
    HALEMU_PARAM_FIELD(knee_kp_Nm_per_rad),
    HALEMU_PARAM_FIELD(knee_kd_Nms_per_rad),
    HALEMU_PARAM_FIELD(ankle_kp_Nm_per_m),
    HALEMU_PARAM_FIELD(ankle_kd_Nms_per_m),
    HALEMU_PARAM_FIELD(cop_limit_margin_m),
    HALEMU_PARAM_FIELD(knee_ki_Nm_per_rad_s),
    HALEMU_PARAM_FIELD(knee_integral_max_Nm),
    HALEMU_PARAM_FIELD(ankle_hold_kp_Nm_per_rad),
    HALEMU_PARAM_FIELD(ankle_hold_kd_Nms_per_rad),
    HALEMU_PARAM_FIELD(gravity_compensation_fraction),
    HALEMU_PARAM_FIELD(gravity_compensation_joint_fraction),
    HALEMU_PARAM_FIELD(load_share_rule),
    HALEMU_PARAM_FIELD(load_share_min),
    HALEMU_PARAM_FIELD(load_share_time_constant_s),
    HALEMU_PARAM_FIELD(knee_spring_stiffness_N_per_m),
    HALEMU_PARAM_FIELD(knee_spring_preload_N),
    HALEMU_PARAM_FIELD(knee_spring_arm_m),
    HALEMU_PARAM_FIELD(knee_spring_compensation_fraction),
    HALEMU_PARAM_FIELD(sit_spring_compensation_fraction),
    HALEMU_PARAM_FIELD(torque_limit_Nm),
    HALEMU_PARAM_FIELD(torque_rate_limit_Nm_per_s),
    HALEMU_PARAM_FIELD(joint_min_rad),
    HALEMU_PARAM_FIELD(joint_max_rad),
    HALEMU_PARAM_FIELD(joint_speed_limit_rad_s),
    HALEMU_PARAM_FIELD(unit_timeout_us),
    HALEMU_PARAM_FIELD(shoe_timeout_us),
    HALEMU_PARAM_FIELD(accel_timeout_us),
    HALEMU_PARAM_FIELD(comm_error_limit),
    HALEMU_PARAM_FIELD(pot_counts_min),
    HALEMU_PARAM_FIELD(pot_counts_max),
    HALEMU_PARAM_FIELD(pot_jump_max_rad),
    HALEMU_PARAM_FIELD(pot_reject_limit),
    HALEMU_PARAM_FIELD(speed_debounce_us),
    HALEMU_PARAM_FIELD(runaway_needs_unit_torque),
    HALEMU_PARAM_FIELD(torque_tracking_fraction),
    HALEMU_PARAM_FIELD(torque_saturation_fraction),
    HALEMU_PARAM_FIELD(torque_saturation_command_fraction),
    HALEMU_PARAM_FIELD(torque_tracking_debounce_us),
    HALEMU_PARAM_FIELD(overcurrent_fraction),
    HALEMU_PARAM_FIELD(overcurrent_debounce_us),
    HALEMU_PARAM_FIELD(unit_disabled_debounce_us),
    HALEMU_PARAM_FIELD(frf_pad_max_N),
    HALEMU_PARAM_FIELD(frf_pad_min_N),
    HALEMU_PARAM_FIELD(frf_range_debounce_us),
    HALEMU_PARAM_FIELD(frf_airbag_tolerance_fraction),
    HALEMU_PARAM_FIELD(airbag_time_constant_s),
    HALEMU_PARAM_FIELD(frf_total_max_fraction),
    HALEMU_PARAM_FIELD(frf_plausibility_debounce_us),
    HALEMU_PARAM_FIELD(airbag_check),
    HALEMU_PARAM_FIELD(accel_magnitude_tolerance_mps2),
    HALEMU_PARAM_FIELD(accel_magnitude_debounce_us),
    HALEMU_PARAM_FIELD(trunk_consistency_max_rad),
    HALEMU_PARAM_FIELD(trunk_consistency_debounce_us),
    HALEMU_PARAM_FIELD(asymmetry_max_rad),
    HALEMU_PARAM_FIELD(asymmetry_debounce_us),
    HALEMU_PARAM_FIELD(chain_consistency_max_rad),
    HALEMU_PARAM_FIELD(chain_consistency_debounce_us),
    HALEMU_PARAM_FIELD(pot_stuck_band_rad),
    HALEMU_PARAM_FIELD(pot_stuck_twin_motion_rad),
    HALEMU_PARAM_FIELD(chain_min_foot_load_N_per_kg),
    HALEMU_PARAM_FIELD(tracking_error_max_rad),
    HALEMU_PARAM_FIELD(tracking_error_debounce_us),
    HALEMU_PARAM_FIELD(deadline_max_us),
    HALEMU_PARAM_FIELD(transfer_timeout_margin_us),
    HALEMU_PARAM_FIELD(descent_overrun_rad),
    HALEMU_PARAM_FIELD(stop_lowers_rise),
    HALEMU_PARAM_FIELD(stop_lowers_descent),
    HALEMU_PARAM_FIELD(stop_seated_hip_hold),
    HALEMU_PARAM_FIELD(stop_lowering_speed_mps),
    HALEMU_PARAM_FIELD(self_test_us),
    HALEMU_PARAM_FIELD(seated_min_rad),
    HALEMU_PARAM_FIELD(seated_max_rad),
    HALEMU_PARAM_FIELD(start_standing),
    HALEMU_PARAM_FIELD(standing_min_rad),
    HALEMU_PARAM_FIELD(standing_max_rad),
    HALEMU_PARAM_FIELD(start_standing_seat_knee_rad),
    HALEMU_PARAM_FIELD(comm_error_window_frames),
    HALEMU_PARAM_FIELD(stand_min_frf_N_per_kg),
    HALEMU_PARAM_FIELD(rise_lag_margin_m),
    HALEMU_PARAM_FIELD(rise_cop_min_load_fraction),
    HALEMU_PARAM_FIELD(rise_lag_hold_max_us),
    HALEMU_PARAM_FIELD(rise_arrival_check_fraction),
    HALEMU_PARAM_FIELD(rise_arrival_min_frf_N_per_kg),
    HALEMU_PARAM_FIELD(rise_arrival_cop_margin_m),
    HALEMU_PARAM_FIELD(rise_arrival_debounce_us),
    HALEMU_PARAM_FIELD(rise_arrival_window_fraction),
    HALEMU_PARAM_FIELD(sit_cop_variation_factor),
    HALEMU_PARAM_FIELD(sit_cop_variation_time_constant_s),
    HALEMU_PARAM_FIELD(sit_cop_variation_min_m),
    HALEMU_PARAM_FIELD(link_loss_min_units),
    HALEMU_PARAM_FIELD(link_resume_blend_us),
    HALEMU_PARAM_FIELD(partial_torque_fraction),
    HALEMU_PARAM_FIELD(partial_torque_min_Nm),
    HALEMU_PARAM_FIELD(partial_torque_debounce_us),
    HALEMU_PARAM_FIELD(partial_torque_lowers_descent),
    HALEMU_PARAM_FIELD(rise_cop_ref_from_posture),
    HALEMU_PARAM_FIELD(ankle_kd_on_reference_rate),
    HALEMU_PARAM_FIELD(rise_seat_off_min_frf_N_per_kg),
    HALEMU_PARAM_FIELD(rise_seat_off_plan_fraction),
    HALEMU_PARAM_FIELD(rise_return_plan_speed_fraction),
    HALEMU_PARAM_FIELD(rise_lag_plan_fraction_max),
    HALEMU_PARAM_FIELD(ankle_law_torque_fraction),
    HALEMU_PARAM_FIELD(rise_fault_finish),
    HALEMU_PARAM_FIELD(rise_finish_min_frf_N_per_kg),
    HALEMU_PARAM_FIELD(rise_finish_margin_m),
    HALEMU_PARAM_FIELD(rise_finish_leg_share),
    HALEMU_PARAM_FIELD(cop_loss_com_law),
    HALEMU_PARAM_FIELD(cop_loss_min_load_N_per_kg),
    HALEMU_PARAM_FIELD(seated_hold),
    HALEMU_PARAM_FIELD(seated_hold_kp_Nm_per_rad),
    HALEMU_PARAM_FIELD(seated_hold_kd_Nms_per_rad),
    HALEMU_PARAM_FIELD(seated_hold_max_Nm),
    HALEMU_PARAM_FIELD(seated_hold_follow_s),
    HALEMU_PARAM_FIELD(seated_hold_window_margin_rad),
    HALEMU_PARAM_FIELD(partial_torque_motion),
    HALEMU_PARAM_FIELD(partial_torque_motion_min_load_N_per_kg),
    HALEMU_PARAM_FIELD(partial_torque_motion_margin_Nm),
    HALEMU_PARAM_FIELD(partial_torque_motion_filter_s),
    HALEMU_PARAM_FIELD(partial_torque_motion_debounce_us),
    HALEMU_PARAM_FIELD(rise_fault_wait_link),
    HALEMU_PARAM_FIELD(rise_fault_link_wait_max_us),
    HALEMU_PARAM_FIELD(rise_fault_link_finishes),
    HALEMU_PARAM_FIELD(rise_finish_link_min_height_fraction),
    HALEMU_PARAM_FIELD(seated_fault_hold),
    HALEMU_PARAM_FIELD(seated_runaway_needs_unit_torque),
    HALEMU_PARAM_FIELD(trunk_align_timeout_at_rest),
};
#undef HALEMU_PARAM_FIELD

constexpr size_t kFieldCount = sizeof kFields / sizeof kFields[0];

// names of LoadShareRule values in files
struct RuleName {
  LoadShareRule rule;
  const char* name;
};
constexpr RuleName kRuleNames[] = {{LoadShareRule::kHalf, "half"},
                                   {LoadShareRule::kMeasured, "measured"}};

// "FILE:LINE:COL: " with 1-based line and column
std::string Where(const std::string& file, const YAML::Mark& mark) {
  if (mark.line < 0) return file + ": ";
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) + ": ";
}

// the shortest decimal text that reads back as exactly v (at most 9 significant digits)
std::string FormatFloat(float v) {
  char buf[32];
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  return buf;
}

// a value or bound in a message: whole numbers in full (30000000, not 3e+07), others %g
std::string FormatValue(float v) {
  char buf[32];
  const double d = static_cast<double>(v);
  if (std::isfinite(d) && std::fabs(d) < 1e12 && d == std::floor(d)) {
    std::snprintf(buf, sizeof buf, "%.0f", d);
  } else {
    std::snprintf(buf, sizeof buf, "%g", d);
  }
  return buf;
}

std::string TypeText(ParamType type) {
  switch (type) {
    case ParamType::kFloat:
      return "a finite number (float)";
    case ParamType::kUint32:
      return "an integer in [0, 4294967295]";
    case ParamType::kUint16:
      return "an integer in [0, 65535]";
    case ParamType::kBool:
      return "true or false";
    case ParamType::kLoadShareRule:
      return "one of: half, measured";
    case ParamType::kFloatArray:
      return "a sequence of finite numbers";
  }
  return "?";
}

// edit distance, for "did you mean"
size_t Distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0U : 1U)});
      diag = up;
    }
  }
  return row[b.size()];
}

// the scalar text of a plain (unquoted) YAML scalar; false for anything else
bool PlainScalar(const YAML::Node& node, std::string* text) {
  if (!node.IsScalar() || node.Tag() == "!") return false;
  *text = node.Scalar();
  return true;
}

bool ParseFloat(const YAML::Node& node, float* out) {
  std::string s;
  if (!PlainScalar(node, &s) || s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || errno == ERANGE) return false;
  if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(FLT_MAX)) return false;
  *out = static_cast<float>(v);
  return true;
}

bool ParseUnsigned(const YAML::Node& node, uint64_t max, uint64_t* out) {
  std::string s;
  if (!PlainScalar(node, &s) || s.empty() || s.size() > 20) return false;
  size_t i = s[0] == '+' ? 1 : 0;
  if (i == s.size()) return false;
  for (size_t k = i; k < s.size(); ++k) {
    if (s[k] < '0' || s[k] > '9') return false;
  }
  errno = 0;
  const unsigned long long v = std::strtoull(s.c_str() + i, nullptr, 10);
  if (errno == ERANGE || v > max) return false;
  *out = v;
  return true;
}

bool ParseBool(const YAML::Node& node, bool* out) {
  std::string s;
  if (!PlainScalar(node, &s)) return false;
  if (s == "true" || s == "True" || s == "TRUE") {
    *out = true;
    return true;
  }
  if (s == "false" || s == "False" || s == "FALSE") {
    *out = false;
    return true;
  }
  return false;
}

bool ParseRule(const YAML::Node& node, LoadShareRule* out) {
  std::string s;
  if (!PlainScalar(node, &s)) return false;
  for (const RuleName& r : kRuleNames) {
    if (s == r.name) {
      *out = r.rule;
      return true;
    }
  }
  return false;
}

// what the user wrote, for messages
std::string Shown(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a sequence";
  if (node.IsMap()) return "a map";
  return "nothing";
}

// where each key (and array element) was written, for validation messages
struct Marks {
  std::map<std::string, YAML::Mark> key;
  std::map<std::string, std::vector<YAML::Mark>> elements;
};

// one key's value into the field; "" or the message after "FILE:LINE:COL: "
bool SetField(const ParamField& f, const YAML::Node& value, const std::string& file, Params* params,
              Marks* marks, std::string* error) {
  char* base = reinterpret_cast<char*>(params) + f.offset;
  const YAML::Mark mark = value.Mark();
  auto fail = [&](const YAML::Mark& m, const std::string& key, const std::string& what) {
    *error = Where(file, m) + key + ": " + what;
    return false;
  };
  const std::string got = "expected " + TypeText(f.type) + ", got " + Shown(value);
  switch (f.type) {
    case ParamType::kFloat: {
      float v = 0.0F;
      if (!ParseFloat(value, &v)) return fail(mark, f.name, got);
      *reinterpret_cast<float*>(base) = v;
      return true;
    }
    case ParamType::kUint32: {
      uint64_t v = 0;
      if (!ParseUnsigned(value, 0xFFFFFFFFULL, &v)) return fail(mark, f.name, got);
      *reinterpret_cast<uint32_t*>(base) = static_cast<uint32_t>(v);
      return true;
    }
    case ParamType::kUint16: {
      uint64_t v = 0;
      if (!ParseUnsigned(value, 0xFFFFULL, &v)) return fail(mark, f.name, got);
      *reinterpret_cast<uint16_t*>(base) = static_cast<uint16_t>(v);
      return true;
    }
    case ParamType::kBool: {
      bool v = false;
      if (!ParseBool(value, &v)) return fail(mark, f.name, got);
      *reinterpret_cast<bool*>(base) = v;
      return true;
    }
    case ParamType::kLoadShareRule: {
      LoadShareRule v = LoadShareRule::kHalf;
      if (!ParseRule(value, &v)) return fail(mark, f.name, got);
      *reinterpret_cast<LoadShareRule*>(base) = v;
      return true;
    }
    case ParamType::kFloatArray: {
      const std::string n = std::to_string(f.count);
      if (!value.IsSequence()) {
        return fail(mark, f.name, "expected a sequence of " + n + " numbers, got " + Shown(value));
      }
      if (value.size() != f.count) {
        return fail(mark, f.name,
                    "expected a sequence of " + n + " numbers, got " +
                        std::to_string(value.size()) + " (allowed: exactly " + n + " elements)");
      }
      float* dst = reinterpret_cast<float*>(base);
      std::vector<YAML::Mark>& em = marks->elements[f.name];
      for (size_t i = 0; i < f.count; ++i) {
        const YAML::Node e = value[i];
        float v = 0.0F;
        const std::string key = std::string(f.name) + "[" + std::to_string(i) + "]";
        if (!ParseFloat(e, &v)) {
          return fail(e.Mark(), key,
                      "expected " + TypeText(ParamType::kFloat) + ", got " + Shown(e));
        }
        dst[i] = v;
        em.push_back(e.Mark());
      }
      return true;
    }
  }
  return fail(mark, f.name, "unsupported field type");
}

// fw::ValidateParams's verdict as a message naming field, element, value and range
std::string ValidationMessage(const ParamCheck& check, const std::string& file,
                              const Marks& marks, const Params& params) {
  std::string key = check.field;
  YAML::Mark mark = YAML::Mark::null_mark();
  bool in_file = false;
  const auto k = marks.key.find(check.field);
  if (k != marks.key.end()) {
    in_file = true;
    mark = k->second;
    const auto e = marks.elements.find(check.field);
    if (check.index >= 0 && e != marks.elements.end() &&
        static_cast<size_t>(check.index) < e->second.size()) {
      mark = e->second[static_cast<size_t>(check.index)];
    }
  }
  if (check.index >= 0) key += "[" + std::to_string(check.index) + "]";
  const std::string range = "[" + FormatValue(check.min) + ", " + FormatValue(check.max) + "]";
  // an integer field's value as read (ParamCheck's float holds integers exactly only up
  // to 2^24: 30000001 would show as 3e+07)
  std::string value = FormatValue(check.value);
  const ParamField* f = FindParamField(check.field);
  if (f != nullptr && (f->type == ParamType::kUint32 || f->type == ParamType::kUint16)) {
    const char* at = reinterpret_cast<const char*>(&params) + f->offset;
    uint32_t v = 0;
    if (f->type == ParamType::kUint32) {
      std::memcpy(&v, at, sizeof(uint32_t));
    } else {
      uint16_t v16 = 0;
      std::memcpy(&v16, at, sizeof v16);
      v = v16;
    }
    value = std::to_string(v);
  }
  std::string msg =
      Where(file, mark) + key + ": " + (in_file ? "" : "default ") + "value " + value;
  if (check.status == ParamStatus::kInconsistent) {
    msg += " inconsistent with the other parameters (allowed " + range + " given them)";
  } else {
    msg += " out of range (allowed " + range + ")";
  }
  if (!in_file) msg += "; the key is not in the file, another key makes its default invalid";
  return msg;
}

}  // namespace

const ParamField* ParamFields() { return kFields; }
size_t ParamFieldCount() { return kFieldCount; }

const ParamField* FindParamField(const std::string& name) {
  for (const ParamField& f : kFields) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

bool ParseParamsYaml(const std::string& text, const std::string& file, Params* params,
                     std::string* error) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    *error = Where(file, e.mark) + "YAML syntax error: " + e.msg;
    return false;
  }
  Marks marks;
  Params p = *params;
  // an empty file keeps every default
  if (root.IsDefined() && !root.IsNull()) {
    if (!root.IsMap()) {
      *error = Where(file, root.Mark()) + "<top level>: expected a map of fw::Params field " +
               "names to values, got " + Shown(root);
      return false;
    }
    for (const auto& kv : root) {
      const YAML::Node& key = kv.first;
      if (!key.IsScalar()) {
        *error = Where(file, key.Mark()) + "<top level>: keys must be plain parameter names";
        return false;
      }
      const std::string name = key.Scalar();
      const ParamField* f = FindParamField(name);
      if (f == nullptr) {
        // the nearest name, when there is a plausible one
        const ParamField* best = nullptr;
        size_t best_d = 4;
        for (const ParamField& c : kFields) {
          const size_t d = Distance(name, c.name);
          if (d < best_d) {
            best_d = d;
            best = &c;
          }
        }
        *error = Where(file, key.Mark()) + name + ": unknown key (allowed: the fw::Params field " +
                 "names, `hal-firmware --print-config` lists them" +
                 (best != nullptr ? std::string("; did you mean '") + best->name + "'?" : "") + ")";
        return false;
      }
      if (marks.key.count(name) != 0) {
        *error = Where(file, key.Mark()) + name + ": duplicate key (allowed: each key once; " +
                 "first at line " + std::to_string(marks.key[name].line + 1) + ")";
        return false;
      }
      marks.key[name] = key.Mark();
      if (!SetField(*f, kv.second, file, &p, &marks, error)) return false;
    }
  }
  // the set as a whole must pass the core's own validation
  const ParamCheck check = ValidateParams(p);
  if (check.status != ParamStatus::kOk) {
    *error = ValidationMessage(check, file, marks, p);
    return false;
  }
  *params = p;
  return true;
}

bool LoadParamsFile(const std::string& path, Params* params, std::string* error) {
  // a folder opens like a file but reads as nothing: it must not pass for an empty file
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    *error = path + ": cannot read the parameter file: it is a directory";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open the parameter file (" + std::string(std::strerror(errno)) + ")";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    *error = path + ": cannot read the parameter file (" + std::string(std::strerror(errno)) + ")";
    return false;
  }
  return ParseParamsYaml(ss.str(), path, params, error);
}

std::string FormatParamsYaml(const Params& params) {
  std::string out =
      "# hal-firmware parameters (fw::Params): every key optional, units in the names.\n"
      "# Written by `hal-firmware --print-config`; see docs/firmware-process.md.\n";
  const char* base = reinterpret_cast<const char*>(&params);
  for (const ParamField& f : kFields) {
    const char* at = base + f.offset;
    out += f.name;
    out += ": ";
    switch (f.type) {
      case ParamType::kFloat:
        out += FormatFloat(*reinterpret_cast<const float*>(at));
        break;
      case ParamType::kUint32:
        out += std::to_string(*reinterpret_cast<const uint32_t*>(at));
        break;
      case ParamType::kUint16:
        out += std::to_string(*reinterpret_cast<const uint16_t*>(at));
        break;
      case ParamType::kBool:
        out += *reinterpret_cast<const bool*>(at) ? "true" : "false";
        break;
      case ParamType::kLoadShareRule: {
        const LoadShareRule r = *reinterpret_cast<const LoadShareRule*>(at);
        for (const RuleName& n : kRuleNames) {
          if (n.rule == r) out += n.name;
        }
        break;
      }
      case ParamType::kFloatArray: {
        const float* v = reinterpret_cast<const float*>(at);
        out += "[";
        for (size_t i = 0; i < f.count; ++i) {
          if (i > 0) out += ", ";
          out += FormatFloat(v[i]);
        }
        out += "]";
        break;
      }
    }
    out += "\n";
  }
  return out;
}

}  // namespace halemu::fw
