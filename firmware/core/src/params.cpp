// SPDX-License-Identifier: MIT
#include "halemu/fw/params.hpp"

namespace halemu::fw {
namespace {

// Collects the first failing check; every check gets an ordinal for telemetry.
struct Checker {
  ParamCheck result{};
  uint32_t count = 0;

  void Check(ParamStatus kind, const char* field, float value, float lo, float hi, int index) {
    ++count;
    if (result.status != ParamStatus::kOk) return;
    // written so that NaN fails
    if (!(value >= lo && value <= hi)) {
      result.status = kind;
      result.field = field;
      result.index = index;
      result.value = value;
      result.min = lo;
      result.max = hi;
      result.field_number = count;
    }
  }
  void Range(const char* field, float value, float lo, float hi, int index = -1) {
    Check(ParamStatus::kOutOfRange, field, value, lo, hi, index);
  }
  void Relation(const char* field, float value, float lo, float hi, int index = -1) {
    Check(ParamStatus::kInconsistent, field, value, lo, hi, index);
  }
  // an integer field against integer bounds, compared exactly (a float holds integers only
  // up to 2^24: 30000001 us would compare as 30000000 and pass a 30000000 limit)
  void RangeInt(const char* field, uint64_t value, uint64_t lo, uint64_t hi) {
    ++count;
    if (result.status != ParamStatus::kOk) return;
    if (value < lo || value > hi) {
      result.status = ParamStatus::kOutOfRange;
      result.field = field;
      result.index = -1;
      result.value = static_cast<float>(value);
      result.min = static_cast<float>(lo);
      result.max = static_cast<float>(hi);
      result.field_number = count;
    }
  }
  template <typename T, std::size_t N>
  void RangeAll(const char* field, const std::array<T, N>& values, float lo, float hi) {
    for (std::size_t i = 0; i < N; ++i) {
      Range(field, static_cast<float>(values[i]), lo, hi, static_cast<int>(i));
    }
  }
};

}  // namespace

Params DefaultParams() { return Params{}; }

ParamCheck ValidateParams(const Params& p) {
  Checker c;
  // timing
  c.RangeInt("control_period_us", p.control_period_us, 250, 10000);

  // model: plausible human + suit segment values
  c.Range("shank_mass_kg", p.shank_mass_kg, 1.0F, 20.0F);
  c.Range("shank_length_m", p.shank_length_m, 0.25F, 0.65F);
  c.Range("shank_com_m", p.shank_com_m, 0.0F, p.shank_length_m);
  c.Range("thigh_mass_kg", p.thigh_mass_kg, 1.0F, 25.0F);
  c.Range("thigh_length_m", p.thigh_length_m, 0.25F, 0.65F);
  c.Range("thigh_com_m", p.thigh_com_m, 0.0F, p.thigh_length_m);
  c.Range("hat_mass_kg", p.hat_mass_kg, 15.0F, 120.0F);
  c.Range("hat_com_m", p.hat_com_m, 0.1F, 0.8F);
  c.Range("suit_shank_mass_kg", p.suit_shank_mass_kg, 0.0F, 10.0F);
  c.Range("suit_shank_com_m", p.suit_shank_com_m, 0.0F, p.shank_length_m);
  c.Range("suit_thigh_mass_kg", p.suit_thigh_mass_kg, 0.0F, 10.0F);
  c.Range("suit_thigh_com_m", p.suit_thigh_com_m, 0.0F, p.thigh_length_m);
  c.Range("suit_waist_mass_kg", p.suit_waist_mass_kg, 0.0F, 20.0F);
  c.Range("suit_waist_com_m", p.suit_waist_com_m, 0.0F, 0.8F);
  c.Range("total_mass_kg", p.total_mass_kg, 30.0F, 150.0F);
  c.Range("gravity_mps2", p.gravity_mps2, 9.7F, 9.9F);

  // sensors: pot calibration must map the full ADC range into a few radians, either sign
  c.RangeAll("pot_offset_counts", p.pot_offset_counts, 0.0F, 4095.0F);
  for (int j = 0; j < kNumJoints; ++j) {
    const float s = p.pot_scale_rad_per_count[j];
    const float mag = s < 0.0F ? -s : s;
    c.Range("pot_scale_rad_per_count", mag, 0.5e-3F, 3.0e-3F, j);
  }
  c.RangeAll("torque_per_current_Nm_per_A", p.torque_per_current_Nm_per_A, 0.1F, 100.0F);
  c.RangeAll("pad_x_m", p.pad_x_m, -0.15F, 0.30F);
  for (int s = 0; s < kNumSides; ++s) {
    const float toe = p.pad_x_m[s * kPadsPerShoe + kToe];
    const float ball = p.pad_x_m[s * kPadsPerShoe + kBall];
    const float heel = p.pad_x_m[s * kPadsPerShoe + kHeel];
    c.Relation("pad_x_m", heel, -0.15F, ball - 0.02F, s * kPadsPerShoe + kHeel);
    c.Relation("pad_x_m", toe, ball + 0.01F, 0.30F, s * kPadsPerShoe + kToe);
  }
  c.Range("joint_speed_cutoff_Hz", p.joint_speed_cutoff_Hz, 1.0F, 100.0F);
  c.Range("cop_speed_cutoff_Hz", p.cop_speed_cutoff_Hz, 0.5F, 50.0F);
  c.Range("cop_min_load_N", p.cop_min_load_N, 5.0F, 300.0F);
  c.Range("trunk_time_constant_s", p.trunk_time_constant_s, 0.05F, 10.0F);
  c.Range("trunk_accel_gate_mps2", p.trunk_accel_gate_mps2, 0.1F, 5.0F);
  c.Range("trunk_align_window_s", p.trunk_align_window_s, 0.02F, 1.0F);
  c.Relation("trunk_align_spread_max_rad", p.trunk_align_spread_max_rad, 0.01F,
             p.trunk_consistency_max_rad);
  c.Range("trunk_align_pots_spread_max_rad", p.trunk_align_pots_spread_max_rad, 0.002F, 0.2F);
  c.Relation("trunk_align_timeout_s", p.trunk_align_timeout_s, p.trunk_align_window_s + 0.5F,
             60.0F);

  // the COP reference region must lie inside every foot's support polygon
  const float heel_max = p.pad_x_m[kHeel] > p.pad_x_m[kPadsPerShoe + kHeel]
                             ? p.pad_x_m[kHeel]
                             : p.pad_x_m[kPadsPerShoe + kHeel];
  const float toe_min = p.pad_x_m[kToe] < p.pad_x_m[kPadsPerShoe + kToe]
                            ? p.pad_x_m[kToe]
                            : p.pad_x_m[kPadsPerShoe + kToe];
  c.Relation("cop_ref_m", p.cop_ref_m, heel_max + 0.03F, toe_min - 0.03F);
  c.Range("sit_cop_back_m", p.sit_cop_back_m, 0.01F, 0.15F);
  c.Range("sit_cop_forth_m", p.sit_cop_forth_m, 0.01F, 0.15F);
  c.Relation("sit_cop_back_m", p.sit_cop_back_m, 0.01F, p.cop_ref_m - heel_max);
  c.Relation("sit_cop_forth_m", p.sit_cop_forth_m, 0.01F, toe_min - p.cop_ref_m);

  // start conditions: each must mean a real forward shift, none trivially true
  c.Range("start_hip_rad", p.start_hip_rad, 1.60F, 2.20F);
  c.Range("start_trunk_rad", p.start_trunk_rad, 0.05F, 0.70F);
  c.Relation("start_cop_m", p.start_cop_m, heel_max + 0.04F, toe_min - 0.02F);
  c.Range("start_frf_N_per_kg", p.start_frf_N_per_kg, 1.5F, 9.0F);
  c.RangeInt("start_debounce_us", p.start_debounce_us, 100000, 3000000);
  c.RangeInt("rearm_us", p.rearm_us, 200000, 10000000);
  c.Range("stand_knee_ref_rad", p.stand_knee_ref_rad, 0.0F, 0.20F);
  c.Relation("stand_knee_rad", p.stand_knee_rad, p.stand_knee_ref_rad + 0.03F, 0.35F);
  c.RangeInt("stand_debounce_us", p.stand_debounce_us, 10000, 1000000);
  c.RangeInt("stand_settle_us", p.stand_settle_us, 0, 5000000);
  c.RangeInt("sit_debounce_us", p.sit_debounce_us, 100000, 3000000);
  c.Range("seat_knee_margin_rad", p.seat_knee_margin_rad, 0.05F, 0.50F);
  c.Range("seat_height_margin_m", p.seat_height_margin_m, 0.01F, 0.15F);
  c.RangeInt("seat_debounce_us", p.seat_debounce_us, 0, 500000);
  c.RangeInt("seat_decay_us", p.seat_decay_us, 300000, 5000000);

  // references: transfers slow enough for a paralysed man, speed below the supervisor limit
  c.Range("rise_period_s", p.rise_period_s, 1.5F, 15.0F);
  c.RangeInt("rise_ramp_in_us", p.rise_ramp_in_us, 0, 2000000);
  c.Range("descent_period_s", p.descent_period_s, 2.0F, 20.0F);
  c.Range("descent_knee_extra_rad", p.descent_knee_extra_rad, -0.3F, 0.2F);
  c.Relation("knee_ref_speed_max_rad_s", p.knee_ref_speed_max_rad_s, 0.1F,
             0.5F * p.joint_speed_limit_rad_s);
  c.Range("hip_ref_speed_max_rad_s", p.hip_ref_speed_max_rad_s, 0.05F, 1.5F);
  c.Range("ref_rom_margin_rad", p.ref_rom_margin_rad, 0.02F, 0.4F);
  c.Range("descent_lean_margin_m", p.descent_lean_margin_m, 0.0F, 0.2F);
  c.Relation("start_standing_seat_knee_rad", p.start_standing_seat_knee_rad, 0.9F,
             p.joint_max_rad[kKnee] - p.ref_rom_margin_rad);
  c.RangeInt("descent_lean_max_us", p.descent_lean_max_us, 0, 5000000);
  c.Range("rise_ankle_gain_fraction", p.rise_ankle_gain_fraction, 0.2F, 1.0F);
  c.Range("descent_ankle_kp_Nm_per_rad", p.descent_ankle_kp_Nm_per_rad, 0.0F, 1500.0F);
  c.Range("descent_ankle_kd_Nms_per_rad", p.descent_ankle_kd_Nms_per_rad, 0.0F, 100.0F);
  c.Relation("descent_ankle_end_default_rad", p.descent_ankle_end_default_rad,
             p.joint_min_rad[kAnkle] + p.ref_rom_margin_rad,
             p.joint_max_rad[kAnkle] - p.ref_rom_margin_rad);
  c.Range("descent_ankle_extra_rad", p.descent_ankle_extra_rad, -0.2F, 0.3F);
  c.Range("descent_lean_cop_speed_mps", p.descent_lean_cop_speed_mps, 0.005F, 0.5F);
  c.Range("descent_hip_ref_speed_max_rad_s", p.descent_hip_ref_speed_max_rad_s, 0.05F, 1.5F);
  c.Range("cop_trim_gain_per_s", p.cop_trim_gain_per_s, 0.0F, 5.0F);
  c.Range("cop_trim_descent_gain_per_s", p.cop_trim_descent_gain_per_s, 0.0F, 5.0F);
  c.Range("cop_trim_max_m", p.cop_trim_max_m, 0.0F, 0.15F);
  c.Range("cop_trim_min_load_fraction", p.cop_trim_min_load_fraction, 0.1F, 1.0F);
  c.Relation("hip_ref_max_rad", p.hip_ref_max_rad, 1.2F, p.joint_max_rad[kHip] - 0.05F);
  c.Range("trunk_ref_min_rad", p.trunk_ref_min_rad, -0.3F, 0.2F);
  c.Relation("trunk_ref_max_rad", p.trunk_ref_max_rad, p.trunk_ref_min_rad + 0.1F, 1.0F);
  c.Relation("stand_trunk_ref_max_rad", p.stand_trunk_ref_max_rad, p.trunk_ref_min_rad + 0.05F,
             p.trunk_ref_max_rad);

  // gains: non-negative, bounded so a 0.1 rad / 1 cm error cannot command beyond a rating
  c.RangeAll("hip_kp_Nm_per_rad", p.hip_kp_Nm_per_rad, 0.0F, 700.0F);
  c.RangeAll("hip_kd_Nms_per_rad", p.hip_kd_Nms_per_rad, 0.0F, 50.0F);
  c.RangeAll("knee_kp_Nm_per_rad", p.knee_kp_Nm_per_rad, 0.0F, 600.0F);
  c.RangeAll("knee_kd_Nms_per_rad", p.knee_kd_Nms_per_rad, 0.0F, 50.0F);
  c.RangeAll("ankle_kp_Nm_per_m", p.ankle_kp_Nm_per_m, 0.0F, 4000.0F);
  c.RangeAll("ankle_kd_Nms_per_m", p.ankle_kd_Nms_per_m, 0.0F, 2000.0F);
  c.Range("cop_limit_margin_m", p.cop_limit_margin_m, 0.0F, 0.05F);
  c.Range("knee_ki_Nm_per_rad_s", p.knee_ki_Nm_per_rad_s, 0.0F, 1000.0F);
  c.Range("knee_integral_max_Nm", p.knee_integral_max_Nm, 0.0F, 30.0F);
  c.Range("ankle_hold_kp_Nm_per_rad", p.ankle_hold_kp_Nm_per_rad, 0.0F, 1000.0F);
  c.Range("ankle_hold_kd_Nms_per_rad", p.ankle_hold_kd_Nms_per_rad, 0.0F, 50.0F);
  c.Range("gravity_compensation_fraction", p.gravity_compensation_fraction, 0.0F, 1.2F);
  c.RangeAll("gravity_compensation_joint_fraction", p.gravity_compensation_joint_fraction, 0.0F,
             1.2F);
  c.Range("load_share_min", p.load_share_min, 0.0F, 0.5F);
  c.Range("load_share_time_constant_s", p.load_share_time_constant_s, 0.0F, 5.0F);

  // knee spring
  c.Range("knee_spring_stiffness_N_per_m", p.knee_spring_stiffness_N_per_m, 0.0F, 100000.0F);
  c.Range("knee_spring_preload_N", p.knee_spring_preload_N, 0.0F, 1000.0F);
  c.Range("knee_spring_arm_m", p.knee_spring_arm_m, 0.0F, 0.1F);
  c.Range("knee_spring_compensation_fraction", p.knee_spring_compensation_fraction, 0.0F, 1.0F);
  c.Range("sit_spring_compensation_fraction", p.sit_spring_compensation_fraction, 0.0F, 1.0F);

  // limits: never above the hardware, ROM containing the seated and standing postures
  for (int j = 0; j < kNumJoints; ++j) {
    c.Range("torque_limit_Nm", p.torque_limit_Nm[j], 1.0F, kPowerUnitRatingNm[j % kJointsPerLeg],
            j);
  }
  c.RangeAll("torque_rate_limit_Nm_per_s", p.torque_rate_limit_Nm_per_s, 10.0F, 1000.0F);
  for (int j = 0; j < kJointsPerLeg; ++j) {
    c.Range("joint_min_rad", p.joint_min_rad[j], -0.8F, 0.0F, j);
    c.Relation("joint_max_rad", p.joint_max_rad[j], p.joint_min_rad[j] + 0.3F, 2.6F, j);
    c.Relation("seated_min_rad", p.seated_min_rad[j], p.joint_min_rad[j], p.joint_max_rad[j], j);
    c.Relation("seated_max_rad", p.seated_max_rad[j], p.seated_min_rad[j], p.joint_max_rad[j], j);
    c.Relation("standing_min_rad", p.standing_min_rad[j], p.joint_min_rad[j], p.joint_max_rad[j], j);
    c.Relation("standing_max_rad", p.standing_max_rad[j], p.standing_min_rad[j], p.joint_max_rad[j], j);
  }
  c.Relation("start_hip_rad", p.start_hip_rad, p.joint_min_rad[kHip], p.joint_max_rad[kHip]);
  c.Relation("stand_knee_ref_rad", p.stand_knee_ref_rad, p.joint_min_rad[kKnee],
             p.joint_max_rad[kKnee]);
  c.Range("joint_speed_limit_rad_s", p.joint_speed_limit_rad_s, 0.5F, 6.0F);

  // supervisor: detection fast enough for a fall (fault-tolerant time ~200 ms)
  const uint64_t period_us = p.control_period_us;
  c.RangeInt("unit_timeout_us", p.unit_timeout_us, 2 * period_us, 50000);
  c.RangeInt("shoe_timeout_us", p.shoe_timeout_us, 2 * period_us, 100000);
  c.RangeInt("accel_timeout_us", p.accel_timeout_us, 2 * period_us, 200000);
  c.RangeInt("comm_error_limit", p.comm_error_limit, 1, 20);
  c.RangeInt("pot_counts_min", p.pot_counts_min, 0, 200);
  c.RangeInt("pot_counts_max", p.pot_counts_max, 3895, 4095);
  c.Range("pot_jump_max_rad", p.pot_jump_max_rad, 0.005F, 0.2F);
  c.RangeInt("pot_reject_limit", p.pot_reject_limit, 1, 20);
  c.RangeInt("speed_debounce_us", p.speed_debounce_us, 0, 50000);
  c.Range("torque_tracking_fraction", p.torque_tracking_fraction, 0.05F, 2.0F);
  c.Range("torque_saturation_fraction", p.torque_saturation_fraction, 0.5F, 1.2F);
  c.Range("torque_saturation_command_fraction", p.torque_saturation_command_fraction, 0.3F, 1.0F);
  c.RangeInt("torque_tracking_debounce_us", p.torque_tracking_debounce_us, 0, 100000);
  c.Range("overcurrent_fraction", p.overcurrent_fraction, 1.0F, 2.0F);
  c.RangeInt("overcurrent_debounce_us", p.overcurrent_debounce_us, 0, 100000);
  c.RangeInt("unit_disabled_debounce_us", p.unit_disabled_debounce_us, 0, 100000);
  c.Range("frf_pad_max_N", p.frf_pad_max_N, 200.0F, 1000.0F);
  c.Range("frf_pad_min_N", p.frf_pad_min_N, -100.0F, 0.0F);
  c.RangeInt("frf_range_debounce_us", p.frf_range_debounce_us, 0, 50000);
  c.Range("frf_airbag_tolerance_fraction", p.frf_airbag_tolerance_fraction, 0.02F, 0.5F);
  c.Range("airbag_time_constant_s", p.airbag_time_constant_s, 0.0F, 3.0F);
  c.Range("frf_total_max_fraction", p.frf_total_max_fraction, 1.05F, 3.0F);
  c.RangeInt("frf_plausibility_debounce_us", p.frf_plausibility_debounce_us, 0, 2000000);
  c.Range("accel_magnitude_tolerance_mps2", p.accel_magnitude_tolerance_mps2, 0.5F, 9.0F);
  c.RangeInt("accel_magnitude_debounce_us", p.accel_magnitude_debounce_us, 0, 2000000);
  c.Range("trunk_consistency_max_rad", p.trunk_consistency_max_rad, 0.05F, 0.6F);
  c.RangeInt("trunk_consistency_debounce_us", p.trunk_consistency_debounce_us, 0, 5000000);
  c.Range("asymmetry_max_rad", p.asymmetry_max_rad, 0.05F, 0.8F);
  c.RangeInt("asymmetry_debounce_us", p.asymmetry_debounce_us, 0, 2000000);
  c.Range("chain_consistency_max_rad", p.chain_consistency_max_rad, 0.03F, 0.5F);
  c.RangeInt("chain_consistency_debounce_us", p.chain_consistency_debounce_us, 0, 2000000);
  c.Range("pot_stuck_band_rad", p.pot_stuck_band_rad, 0.002F, 0.05F);
  c.Range("pot_stuck_twin_motion_rad", p.pot_stuck_twin_motion_rad, 0.02F, 0.5F);
  // the twin must move clearly more than the band a moving pot may stay within
  c.Relation("pot_stuck_twin_motion_rad", p.pot_stuck_twin_motion_rad,
             3.0F * p.pot_stuck_band_rad, 0.5F);
  c.Range("chain_min_foot_load_N_per_kg", p.chain_min_foot_load_N_per_kg, 0.2F, 5.0F);
  c.Range("tracking_error_max_rad", p.tracking_error_max_rad, 0.05F, 1.0F);
  c.RangeInt("tracking_error_debounce_us", p.tracking_error_debounce_us, 0, 5000000);
  // 1.5 periods, rounded up to a whole us
  c.RangeInt("deadline_max_us", p.deadline_max_us, (3 * period_us + 1) / 2, 20 * period_us);
  c.RangeInt("transfer_timeout_margin_us", p.transfer_timeout_margin_us, 500000, 30000000);
  c.Range("descent_overrun_rad", p.descent_overrun_rad, 0.05F, 0.5F);
  c.Range("stop_lowering_speed_mps", p.stop_lowering_speed_mps, 0.01F, 0.12F);
  c.RangeInt("self_test_us", p.self_test_us, period_us, 10000000);
  c.RangeInt("comm_error_window_frames", p.comm_error_window_frames, p.comm_error_limit, 16);
  // the seat's evidence and search (appended: earlier checks keep their ordinals).
  // above the feet's load variation over a descent (+-3 % of m g), below what the seat takes
  // when the search presses him onto it under the full law (16 %)
  c.Range("seat_frf_drop_fraction", p.seat_frf_drop_fraction, 0.05F, 0.30F);
  c.Relation("seat_search_knee_speed_rad_s", p.seat_search_knee_speed_rad_s, 0.02F,
             p.knee_ref_speed_max_rad_s);
  // the search ends before the overrun check (bit 20 by the knee) would fire
  c.Relation("seat_search_knee_extra_rad", p.seat_search_knee_extra_rad, 0.02F,
             p.descent_overrun_rad - 0.02F);
  c.Range("seat_search_depth_m", p.seat_search_depth_m, 0.01F, 0.05F);
  c.RangeInt("seat_search_wait_us", p.seat_search_wait_us, 50000, 5000000);
  // the rise regulated on his arrival (appended: earlier checks keep their ordinals)
  c.Range("stand_min_frf_N_per_kg", p.stand_min_frf_N_per_kg, 0.0F, 9.0F);
  c.Range("rise_lag_margin_m", p.rise_lag_margin_m, 0.0F, 0.1F);
  c.Range("rise_cop_min_load_fraction", p.rise_cop_min_load_fraction, 0.2F, 1.0F);
  c.RangeInt("rise_lag_hold_max_us", p.rise_lag_hold_max_us, 0, 10000000);
  c.Range("rise_arrival_check_fraction", p.rise_arrival_check_fraction, 0.0F, 1.0F);
  c.Range("rise_arrival_min_frf_N_per_kg", p.rise_arrival_min_frf_N_per_kg, 1.0F, 9.0F);
  c.Range("rise_arrival_cop_margin_m", p.rise_arrival_cop_margin_m, 0.0F, 0.05F);
  c.RangeInt("rise_arrival_debounce_us", p.rise_arrival_debounce_us, 0, 2000000);
  c.Range("rise_arrival_window_fraction", p.rise_arrival_window_fraction, 0.05F, 1.0F);
  c.Range("sit_cop_variation_factor", p.sit_cop_variation_factor, 0.0F, 20.0F);
  c.Range("sit_cop_variation_time_constant_s", p.sit_cop_variation_time_constant_s, 0.2F, 20.0F);
  c.Range("sit_cop_variation_min_m", p.sit_cop_variation_min_m, 0.001F, 0.02F);
  // the link to the units and partial torque loss (appended: earlier checks keep their
  // ordinals). One silent unit is that unit's fault: a link loss needs at least two
  c.RangeInt("link_loss_min_units", p.link_loss_min_units, 2,
             static_cast<uint64_t>(kNumJoints));
  c.RangeInt("link_resume_blend_us", p.link_resume_blend_us, 0, 2000000);
  c.Range("partial_torque_fraction", p.partial_torque_fraction, 0.1F, 0.9F);
  c.Range("partial_torque_min_Nm", p.partial_torque_min_Nm, 1.0F, 20.0F);
  c.RangeInt("partial_torque_debounce_us", p.partial_torque_debounce_us, 5000, 1000000);
  // the rise's balance law and its return (session 9)
  c.Range("rise_seat_off_min_frf_N_per_kg", p.rise_seat_off_min_frf_N_per_kg, 0.0F, 9.0F);
  c.Range("rise_seat_off_plan_fraction", p.rise_seat_off_plan_fraction, 0.0F, 0.8F);
  c.Range("rise_return_plan_speed_fraction", p.rise_return_plan_speed_fraction, 0.0F, 2.0F);
  c.Range("rise_lag_plan_fraction_max", p.rise_lag_plan_fraction_max, 0.1F, 1.0F);
  c.Range("ankle_law_torque_fraction", p.ankle_law_torque_fraction, 0.5F, 1.0F);
  // a fault late in the rise: finish or lower (issue 21)
  c.Range("rise_finish_min_frf_N_per_kg", p.rise_finish_min_frf_N_per_kg, 3.0F, 9.8F);
  c.Range("rise_finish_margin_m", p.rise_finish_margin_m, 0.0F, 0.05F);
  c.Range("rise_finish_leg_share", p.rise_finish_leg_share, 0.5F, 1.0F);
  c.Range("cop_loss_min_load_N_per_kg", p.cop_loss_min_load_N_per_kg, 3.0F, 9.8F);
  // phase 0's seated hold (session 10)
  c.RangeAll("seated_hold_kp_Nm_per_rad", p.seated_hold_kp_Nm_per_rad, 0.0F, 500.0F);
  c.RangeAll("seated_hold_kd_Nms_per_rad", p.seated_hold_kd_Nms_per_rad, 0.0F, 20.0F);
  c.RangeAll("seated_hold_max_Nm", p.seated_hold_max_Nm, 0.0F, 30.0F);
  c.Range("seated_hold_follow_s", p.seated_hold_follow_s, 0.5F, 60.0F);
  c.Range("seated_hold_window_margin_rad", p.seated_hold_window_margin_rad, 0.0F, 0.2F);
  // partial torque loss in the achieved motion (session 11)
  c.Range("partial_torque_motion_min_load_N_per_kg", p.partial_torque_motion_min_load_N_per_kg,
          3.0F, 9.8F);
  c.Range("partial_torque_motion_margin_Nm", p.partial_torque_motion_margin_Nm, 0.0F, 50.0F);
  c.Range("partial_torque_motion_filter_s", p.partial_torque_motion_filter_s, 0.001F, 1.0F);
  c.RangeInt("partial_torque_motion_debounce_us", p.partial_torque_motion_debounce_us, 10000,
             2000000);
  // the link's faults in the rise (session 11)
  c.RangeInt("rise_fault_link_wait_max_us", p.rise_fault_link_wait_max_us, 0, 2000000);
  c.Range("rise_finish_link_min_height_fraction", p.rise_finish_link_min_height_fraction, 0.0F,
          1.0F);
  return c.result;
}

}  // namespace halemu::fw
