// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/fw/types.hpp"

/// The controller's parameter set: model (paper's Table 1 + suit), sensor calibration,
/// thresholds, gains, limits and timing, with units in the names. Defaults and their reasons
/// are in docs/controller.md and docs/safety.md. Constant for a run (MuJoCo's mjModel).
namespace halemu::fw {

/// Power unit torque ratings (hardware; a limit parameter may not exceed them), N m,
/// per joint type (hip, knee, ankle).
inline constexpr std::array<float, kJointsPerLeg> kPowerUnitRatingNm{70.0F, 60.0F, 40.0F};

/// How the weight of the upper body (link 3) is shared between the legs in (15)-(17).
enum class LoadShareRule : uint8_t {
  kHalf = 0,      ///< half each, always
  kMeasured = 1,  ///< by each foot's measured FRF load, clamped, half when not measurable
};

/// All parameters of the core. Angles rad, lengths m, masses kg, times us unless named.
struct Params {
  // --- timing -----------------------------------------------------------------------
  uint32_t control_period_us = 1000;  ///< nominal control period, us [250, 10000]

  // --- controller model: paper's Table 1 (per leg for links 1-2; link 3 whole HAT) ---
  float shank_mass_kg = 6.62F;    ///< m1, one leg's shank, kg
  float shank_com_m = 0.25F;      ///< s1, ankle to shank CoM, m
  float shank_length_m = 0.45F;   ///< l1, ankle to knee, m
  float thigh_mass_kg = 6.64F;    ///< m2, one leg's thigh, kg
  float thigh_com_m = 0.20F;      ///< s2, knee to thigh CoM, m
  float thigh_length_m = 0.35F;   ///< l2, knee to hip, m
  float hat_mass_kg = 48.0F;      ///< m3, head-arms-trunk (both legs' share together), kg
  float hat_com_m = 0.45F;        ///< s3, hip to HAT CoM, m

  // --- suit link masses (ours; see docs/controller.md) ----------------------------------
  float suit_shank_mass_kg = 1.8F;   ///< one leg's shank frame + ankle unit + foot plate, kg
  float suit_shank_com_m = 0.15F;    ///< ankle to its CoM, m
  float suit_thigh_mass_kg = 2.6F;   ///< one leg's thigh frame + knee unit + spring, kg
  float suit_thigh_com_m = 0.12F;    ///< knee to its CoM, m
  float suit_waist_mass_kg = 4.4F;   ///< waist frame, hip units, battery, controller box, kg
  float suit_waist_com_m = 0.15F;    ///< hip to its CoM, m

  float total_mass_kg = 81.0F;     ///< wearer + suit, normalises F in (3), kg
  float gravity_mps2 = 9.81F;      ///< g, m/s^2

  // --- sensors ------------------------------------------------------------------------
  /// Pot calibration: theta = (counts - offset) * scale, per joint index (a negative scale
  /// reverses the direction).
  std::array<float, kNumJoints> pot_offset_counts{2048.0F, 2048.0F, 2048.0F,
                                                  2048.0F, 2048.0F, 2048.0F};
  std::array<float, kNumJoints> pot_scale_rad_per_count{1.4490e-3F, 1.4490e-3F, 1.4490e-3F,
                                                        1.4490e-3F, 1.4490e-3F, 1.4490e-3F};
  /// Motor torque per current (incl. gear), N m/A, per joint index (current check).
  std::array<float, kNumJoints> torque_per_current_Nm_per_A{7.0F, 6.0F, 4.0F,
                                                            7.0F, 6.0F, 4.0F};
  /// FRF pad x from the ankle axis, m, index side * 3 + pad (toe, ball, heel).
  std::array<float, kNumSides * kPadsPerShoe> pad_x_m{0.18F, 0.13F, -0.05F,
                                                      0.18F, 0.13F, -0.05F};
  float joint_speed_cutoff_Hz = 20.0F;   ///< low-pass on the joint-angle derivative, Hz
  float cop_speed_cutoff_Hz = 5.0F;      ///< low-pass on the model CoM velocity (D of (7)), Hz
  float cop_min_load_N = 30.0F;          ///< below this FRF sum the COP is undefined, N
  float trunk_time_constant_s = 2.0F;    ///< complementary filter: accelerometer weight, s
  float trunk_accel_gate_mps2 = 1.5F;    ///< | |f| - g | beyond this: no accel correction
  /// Initial alignment of the trunk filter (TrunkFilter): the bias starts from the mean
  /// accelerometer-minus-pots difference over this long a run of consecutive samples at
  /// rest (within the gate, phases 0 and 2), s, [0.02, 1]. Long enough to span a swing of
  /// the settling after a standing power-up: with 0.1 s a window at a turning point of the
  /// trunk (pots still, the accelerometer reading its angular acceleration) primed 4 deg
  /// off; with 0.3 s the first window lies after the swings, 0.2 deg off
  float trunk_align_window_s = 0.3F;
  /// at rest: the difference varies by at most this over the window (max - min), rad,
  /// [0.01, trunk_consistency_max_rad]; the trial patient standing in the bars shows up to
  /// 0.076 rad in 0.3 s windows (seated 0.037), the first 0.1 s after a standing power-up 0.67
  float trunk_align_spread_max_rad = 0.12F;
  /// at rest: the pot chain varies by at most this over the window (max - min), rad,
  /// [0.002, 0.2]; sitting or standing still it varies by < 0.007 rad in 0.3 s, while he
  /// settles after a standing power-up by 0.05 in 0.1 s
  float trunk_align_pots_spread_max_rad = 0.02F;
  /// no alignment after this much time seated or standing: fault bit 13 (the accelerometer
  /// cannot be checked against the pots), s, [trunk_align_window_s + 0.5, 60]
  float trunk_align_timeout_s = 5.0F;

  // --- phase conditions (1)-(6) and debounce -------------------------------------------------
  float start_hip_rad = 1.833F;         ///< (1) hip flexion above (105 deg)
  float start_trunk_rad = 0.175F;       ///< (1') fused trunk lean above (10 deg), cross-check
  float start_cop_m = 0.0F;             ///< (2) system COP forward of, m
  float start_frf_N_per_kg = 2.0F;      ///< (3) FRF sum / total mass above, N/kg
  uint32_t start_debounce_us = 400000;  ///< (1)-(3) all held this long
  uint32_t rearm_us = 1000000;          ///< in phase 0, start conditions false this long first
  float stand_knee_rad = 0.14F;         ///< (4) knee below (8 deg)
  uint32_t stand_debounce_us = 100000;  ///< (4) held this long
  uint32_t stand_settle_us = 1000000;   ///< in phase 2, no sit detection before this
  float sit_cop_back_m = 0.0365F;       ///< (5) x_ref - x_cop above -> sit
  float sit_cop_forth_m = 0.054F;       ///< (5) x_cop - x_ref above -> sit
  uint32_t sit_debounce_us = 500000;    ///< (5) held this long
  /// (6) th4 = descent target - margin (3 deg: with descent_knee_extra_rad the knee angle he
  /// sat at; 10 deg let the torques decay 8 cm above the seat, controller.md section 4)
  float seat_knee_margin_rad = 0.05F;
  /// (6') or the model hip height (l1 cos phi1 + l2 cos phi2) within this of its value
  /// when the seat was learnt (the first rise): the buttocks on the seat whatever the shank
  /// does (1.5 cm; 5 cm let him fall the last centimetres, controller.md section 4), m
  float seat_height_margin_m = 0.015F;
  uint32_t seat_debounce_us = 50000;    ///< (6) with the seat carrying him, held this long
  /// Evidence that a seat carries him before phase 4 lets the torques decay: the feet's
  /// measured load (the six pads' sum, both shoes healthy) this fraction of his configured
  /// weight (total_mass_kg x g) below the most they carried since the seat search began.
  /// Under the full law the suit holds him as the search presses him onto the seat: the
  /// seat then takes 16-18 % of his weight (stand-to-sit, Bullet), while the feet's load
  /// varies by +-3 % over the descent; without a chair it does not fall (W5). A posture
  /// alone ((6), (6')) let the torques decay where there was no chair, fraction of m g
  float seat_frf_drop_fraction = 0.10F;
  /// Phase 4 (the decay) and a stop's settling only once the seat carries him
  /// (seat_frf_drop_fraction), after a seat search past the plan; no seat: bit 20, a hold.
  /// Off by default: it holds the W5 chair-missing case in the emulator and sits the
  /// trial patient down in clinical-trial and stand-to-sit, but the new landing (pressed
  /// onto the seat under the full law, knee 95 instead of 93 deg) makes the soak's second
  /// rise fail (docs/faults.md, W5); on the landing being re-tuned it becomes the default
  bool seat_evidence_required = false;
  /// The seat search: once (6) or (6') holds (the seat should be there) the knee
  /// references go on past the descent plan at this speed until the seat carries him
  /// (about 5 cm/s of hip height at the seated knee), rad/s
  float seat_search_knee_speed_rad_s = 0.15F;
  /// and at most this far past the descent plan's end (below descent_overrun_rad): about
  /// 4.5 cm of hip height at the seated knee, rad
  float seat_search_knee_extra_rad = 0.10F;
  /// No seat: the search has reached its end for this long, or the model hip height is this
  /// far below the seat's (learnt at the first rise), and the feet still carry him: bit 20,
  /// a hold (the spec's W5: the descent stops within 50 mm past the seat's height), m
  float seat_search_depth_m = 0.04F;
  uint32_t seat_search_wait_us = 300000;  ///< the search's end held this long without a seat, us
  uint32_t seat_decay_us = 2000000;     ///< phase 4: torque decay duration

  // --- references -------------------------------------------------------------------------
  float rise_period_s = 3.0F;             ///< nominal sit-to-stand duration, s
  /// phase 1 onset: the law's torques blend in from the seated output over this time (his
  /// arms hold his trunk until he sees the phase change and lets the suit take it), us
  uint32_t rise_ramp_in_us = 500000;
  float descent_period_s = 8.0F;          ///< nominal stand-to-sit duration (the trial: ~7 s), s
  /// Descent, lean first: the knee plan waits until the model CoM is within this of the COP
  /// reference, m (large: no waiting)
  float descent_lean_margin_m = 0.01F;
  uint32_t descent_lean_max_us = 2000000;  ///< and waits at most this long, us
  /// Descent: each shank follows a planned angle (ankle position loop) from where it stands
  /// to where it was at the seat (the first rise, the feet have not moved), along the knee plan's
  /// profile, so the hip's (14) has one free joint to place the CoM with and the knees go
  /// forward, away from the chair's front edge, N m/rad and N m s/rad per ankle
  float descent_ankle_kp_Nm_per_rad = 300.0F;
  /// rise: (7)'s CoM gain is scaled by this (his arms already pull him forward), [0.2, 1]
  float rise_ankle_gain_fraction = 0.55F;
  float descent_ankle_kd_Nms_per_rad = 15.0F;
  /// the shank's end angle when no rise preceded the descent (started standing), rad
  float descent_ankle_end_default_rad = 0.24F;
  /// the shank ends this much further forward than at the rise start: the knees forward
  /// keep the CoM over the feet until the seat takes him (feet where they were), rad
  float descent_ankle_extra_rad = 0.10F;
  float descent_lean_cop_speed_mps = 0.05F;  ///< COP reference speed while leaning first
  /// hip reference slew limit in the descent: a fast lean's reaction tips the shanks back
  /// past what the heel-limited ankles hold, rad/s
  float descent_hip_ref_speed_max_rad_s = 0.25F;
  float stand_knee_ref_rad = 0.0F;        ///< knee reference when standing (straight)
  /// descent target = the seat's knee (the first rise's) + this: the plan runs 3 deg past the
  /// seat's angle so (6) fires at that angle, not 3 deg short of it, rad
  float descent_knee_extra_rad = 0.05F;
  float knee_ref_speed_max_rad_s = 1.0F;  ///< knee reference speed limit (anti-spasm)
  /// COP reference from the ankle axis, m. The paper's standing region was 6.35-15.4 cm;
  /// braced on the bars with the suit's trunk lean bounded (stand_trunk_ref_max_rad) our
  /// trial patient stands with his COP 2-3 cm in front of the ankles, so a reference of 5 cm
  /// put him at the back edge of (5)'s region and he "asked to sit" by standing still
  float cop_ref_m = 0.035F;
  float hip_ref_speed_max_rad_s = 1.5F;   ///< hip reference slew limit
  /// Measured-COP trim of the (14) target while the feet carry him: the target moves by
  /// gain x (x_ref - x_cop) per second, within +-max, so the trunk lean corrects what the
  /// model (Table 1) and the unknown bar forces get wrong. Off by default: with the suit
  /// fitted to its wearer the model is right, and braced on the bars his measured COP is
  /// not his CoM: the trim then leans him against his own arms until (5) reads a request
  /// to sit
  float cop_trim_gain_per_s = 0.0F;
  /// the same trim in the descent, where a model that puts the trunk's CoM too high leans
  /// him too little and the knees bring his CoM behind the heels, 1/s
  float cop_trim_descent_gain_per_s = 1.0F;
  float cop_trim_max_m = 0.12F;             ///< trim bound, m
  float cop_trim_min_load_fraction = 0.5F;  ///< active when the FRF sum exceeds this x m g
  /// hip references stay below this (the wearer's anatomical stop is 120 deg), rad
  float hip_ref_max_rad = 2.05F;
  float ref_rom_margin_rad = 0.20F;       ///< knee references stay this far inside the ROM
  float trunk_ref_min_rad = -0.10F;       ///< hip reference keeps the trunk at/above this
  float trunk_ref_max_rad = 0.90F;        ///< and at/below this lean (52 deg)
  /// standing (phase 2): the trunk stays nearly upright and the ankles place the CoM; the
  /// legs and the trunk can otherwise trade lean for lean (same CoM) and drift into a
  /// crouch with the shanks tilted back against the chair
  float stand_trunk_ref_max_rad = 0.15F;

  // --- control law (7)-(9), per side (left 0, right 1) -------------------------------------
  std::array<float, kNumSides> hip_kp_Nm_per_rad{100.0F, 100.0F};
  std::array<float, kNumSides> hip_kd_Nms_per_rad{3.5F, 3.5F};
  std::array<float, kNumSides> knee_kp_Nm_per_rad{400.0F, 400.0F};
  std::array<float, kNumSides> knee_kd_Nms_per_rad{10.0F, 10.0F};
  std::array<float, kNumSides> ankle_kp_Nm_per_m{730.0F, 730.0F};  ///< 18 N m/(m kg) x 81/2
  std::array<float, kNumSides> ankle_kd_Nms_per_m{324.0F, 324.0F}; ///< 8 N m s/(m kg) x 81/2
  /// (7) never asks more of a foot than its measured load can give: the torque keeps the
  /// implied COP -tau / F_foot this far inside the heel and toe pads, m
  float cop_limit_margin_m = 0.0F;
  /// Standing (phase 2): bounded integral on the knee error against the model mismatch,
  /// N m/(rad s), and its bound, N m.
  float knee_ki_Nm_per_rad_s = 150.0F;
  float knee_integral_max_Nm = 20.0F;
  float ankle_hold_kp_Nm_per_rad = 50.0F;  ///< ankle angle hold when the COP is lost (an unloaded foot: 0.017 kg m^2, 200 limit-cycles)
  float ankle_hold_kd_Nms_per_rad = 1.5F;
  float gravity_compensation_fraction = 1.0F;  ///< scales (15)-(17), [0, 1.2]
  /// Per-wearer calibration of (15)-(17) per joint type (hip, knee, ankle), on top of the
  /// overall fraction: Table 1's HAT (48 kg, CoM 0.45 m above the hip) holds the trunk
  /// with ~1.8 times the moment the trial patient's trunk needs, [0, 1.2] each
  std::array<float, kJointsPerLeg> gravity_compensation_joint_fraction{1.0F, 1.0F, 1.0F};
  LoadShareRule load_share_rule = LoadShareRule::kMeasured;
  float load_share_min = 0.3F;  ///< clamp of the measured share, [0, 0.5]
  float load_share_time_constant_s = 0.2F;  ///< low-pass on the measured share, s

  // --- knee spring (passive, in the suit) and its compensation -----------------------------
  float knee_spring_stiffness_N_per_m = 26480.0F;  ///< k of the suit's knee spring
  float knee_spring_preload_N = 123.6F;            ///< F0, initial tension
  float knee_spring_arm_m = 0.030F;                ///< r, pulley radius (moment arm)
  float knee_spring_compensation_fraction = 1.0F;  ///< phases 1-4: fraction compensated
  float sit_spring_compensation_fraction = 1.0F;   ///< phase 0: fraction cancelled

  // --- limits --------------------------------------------------------------------------------
  /// Command limit per unit, <= kPowerUnitRatingNm.
  std::array<float, kNumJoints> torque_limit_Nm{70.0F, 60.0F, 40.0F, 70.0F, 60.0F, 40.0F};
  /// Command slew limit per unit, N m/s (below the units' 1000 so they never clip).
  std::array<float, kNumJoints> torque_rate_limit_Nm_per_s{800.0F, 800.0F, 800.0F,
                                                           800.0F, 800.0F, 800.0F};
  /// Joint range of motion per joint type (hip, knee, ankle), rad.
  std::array<float, kJointsPerLeg> joint_min_rad{-0.35F, -0.09F, -0.52F};
  std::array<float, kJointsPerLeg> joint_max_rad{2.45F, 2.00F, 0.52F};
  float joint_speed_limit_rad_s = 3.0F;  ///< supervisor: faster is a runaway

  // --- supervisor -------------------------------------------------------------------------------
  uint32_t unit_timeout_us = 5000;       ///< power unit silent this long
  uint32_t shoe_timeout_us = 10000;      ///< shoe silent this long
  uint32_t accel_timeout_us = 20000;     ///< accelerometer silent this long
  uint32_t comm_error_limit = 3;  ///< rejected frames among comm_error_window_frames -> fault
  uint16_t pot_counts_min = 16;          ///< below: open / short circuit
  uint16_t pot_counts_max = 4079;        ///< above: open / short circuit
  float pot_jump_max_rad = 0.03F;        ///< sample-to-sample step above this is rejected
  uint32_t pot_reject_limit = 2;         ///< consecutive rejected pot samples -> fault
  uint32_t speed_debounce_us = 5000;     ///< joint over speed limit this long
  /// Bit 5 (runaway) only when the unit's own torque drives the fast motion and its command
  /// does not (a joint pushed fast against its unit, a spasm, is not the unit's fault). Off:
  /// any joint faster than joint_speed_limit_rad_s. On, W2 +30 N m standing no longer
  /// switches the knees off (a fall onto the chair at 2.2 m/s, 8 270 N), but the knee PD's
  /// rebound then takes a knee 2 deg past its stop in two rows that pass with it off
  /// (S7 mid-rise, A1 hip + W3 standing; docs/faults.md, "Session 7")
  bool runaway_needs_unit_torque = false;
  float torque_tracking_fraction = 0.3F; ///< |kt i - cmd| > this x rating -> fault
  uint32_t torque_tracking_debounce_us = 20000;  ///< held this long
  /// Bit 6 also when the unit delivers at least this fraction of its rating (|kt i|) while
  /// its command asks at most torque_saturation_command_fraction of it: a runaway to the
  /// unit's limit in the direction of a command already above (1 - torque_tracking_fraction)
  /// of the rating differs from it by less than the tracking threshold (the seated knee's
  /// spring compensation is 41 of 60 N m: 19 N m against 18). [0.5, 1.2]
  float torque_saturation_fraction = 0.95F;
  /// ... and the command at most this fraction of the rating, [0.3, 1.0]; a command above
  /// it and a runaway to the limit stay indistinguishable by current (docs/safety.md)
  float torque_saturation_command_fraction = 0.8F;
  float overcurrent_fraction = 1.25F;    ///< |kt i| > this x rating -> fault
  uint32_t overcurrent_debounce_us = 10000;  ///< held this long
  uint32_t unit_disabled_debounce_us = 20000;  ///< enabled but reports disabled this long
  float frf_pad_max_N = 990.0F;          ///< a pad at/above this (sensor saturates at 1000)
  float frf_pad_min_N = -20.0F;          ///< a pad below this
  uint32_t frf_range_debounce_us = 3000;
  float frf_airbag_tolerance_fraction = 0.08F;  ///< |lagged sum - airbag g| > this x m g -> fault
  /// The air bag is a slow pneumatic load cell: the FRF sum is passed through this
  /// first-order lag before it is compared with it (a seat-off loads the feet by hundreds
  /// of N within 0.1 s, which the bag shows only over ~1 s), s
  float airbag_time_constant_s = 0.5F;
  float frf_total_max_fraction = 1.4F;   ///< FRF sum > this x m g -> fault
  uint32_t frf_plausibility_debounce_us = 300000;  ///< held this long
  bool airbag_check = true;              ///< compare each shoe's FRF sum with its air bag
  float accel_magnitude_tolerance_mps2 = 3.0F;    ///< | |f| - g | above this is implausible
  uint32_t accel_magnitude_debounce_us = 200000;  ///< held this long
  float trunk_consistency_max_rad = 0.21F;    ///< |accel - pot trunk| filtered (12 deg)
  uint32_t trunk_consistency_debounce_us = 500000;  ///< held this long
  float asymmetry_max_rad = 0.26F;       ///< |left - right| hip or knee (15 deg)
  uint32_t asymmetry_debounce_us = 200000;  ///< held this long
  /// Both feet flat under one pelvis, the legs' pot chains ankle - knee + hip give the same
  /// trunk angle: a difference beyond this, feet loaded, on his feet (phases 1-3), is a pot
  /// that lies (stuck while the leg moves, drifting, a cuff slipped). 4 deg: the spec's S3
  /// "flagged before 5 deg" with the debounce at 5 deg/s; nominal runs stay within 0.5 deg
  /// (quantisation, emulator), rad
  float chain_consistency_max_rad = 0.07F;
  uint32_t chain_consistency_debounce_us = 100000;  ///< held this long, us
  /// Each foot carrying at least this (per kg of total_mass_kg) for the chain to be judged:
  /// a foot in the air or tipping is not flat, N/kg
  float chain_min_foot_load_N_per_kg = 1.0F;
  /// A stuck pot (S1) in a transfer (phases 1, 3, not under a stop): its angle stays within pot_stuck_band_rad
  /// while the same joint of the other leg moves by pot_stuck_twin_motion_rad. The legs
  /// move together in a transfer, and the control loop drives a joint whose pot is stuck
  /// against it: a knee stuck mid-rise was driven 2 deg past its stop in 0.5 s before bit
  /// 15 saw it (phases campaign). Which pot lies is known, so it is rebuilt from the pot
  /// chains (as a lost pot) and its unit keeps working. 0.5 deg: 6 counts of the 12-bit
  /// pot; 3 deg: ~75 ms of a rise's knee, rad
  float pot_stuck_band_rad = 0.0087F;
  float pot_stuck_twin_motion_rad = 0.052F;
  float tracking_error_max_rad = 0.35F;  ///< |ref - angle| hip or knee in phases 1, 3 (20 deg)
  uint32_t tracking_error_debounce_us = 500000;  ///< held this long
  uint32_t deadline_max_us = 3000;       ///< t_us step above this -> deadline fault
  uint32_t transfer_timeout_margin_us = 3000000;  ///< phase 1/3 beyond plan + this
  float descent_overrun_rad = 0.175F;    ///< knee beyond the descent target by this
  /// Protective stop in phase 1 (rising): lower him back onto the seat instead of holding
  /// (docs/safety.md, "Lowering"). On: a rise frozen half-way is not a posture he can keep;
  /// held, he sank back onto the chair for nearly every fault mid-rise (docs/faults.md)
  bool stop_lowers_rise = true;
  /// Protective stop in phase 3 (sitting down): the descent plan continued, slowed, instead of
  /// holding. Off: on the trial patient the phases campaign held him safely half-way far more
  /// often than it lowered him safely (docs/faults.md)
  bool stop_lowers_descent = false;
  /// Once a stop has lowered him onto the seat, the hips go on holding his trunk at the
  /// posture the lowering ended in (the control law's hip PD and gravity terms) while the
  /// knees and ankles hand over to the seated output. His own trunk control is not assumed:
  /// seated after a stop mid-rise with his trunk free and his arms still pushing up on the
  /// bars, he tipped backwards until his pelvis met the seat edge (phases campaign)
  bool stop_seated_hip_hold = true;
  /// Protective stop in phases 1 and 3 (docs/safety.md): the suit lowers him back onto the
  /// seat (rising: back to the posture the rise began from; descending: the descent plan continued), slowed
  /// so that the plan's hip height never sinks faster than this, m/s. Below the 0.15 m/s at
  /// which a pelvis sinking with no sit commanded counts as a fall
  float stop_lowering_speed_mps = 0.06F;
  uint32_t self_test_us = 500000;        ///< after Init, seated posture within this
  /// Seated posture window for the start-up self-test, per joint type, rad. The hip's lower
  /// bound admits the high chairs clinics use (seat heights up to 115 % of knee height in
  /// sit-to-stand studies: Rodosky, Andriacchi, Andersson 1989, J Orthop Res 7:266; 60 cm
  /// in Yoshioka et al. 2014, BioMed Eng OnLine 13:27): on a chair at 110 % of his lower
  /// leg, feet flat and ankle inside its range, the thigh slopes ~30-37 deg down (hip
  /// 53-60 deg, docs/patient.md "Start postures"); 45 deg still tells seated from standing
  /// (hip ~0) by far.
  std::array<float, kJointsPerLeg> seated_min_rad{0.79F, 1.05F, -0.35F};
  std::array<float, kJointsPerLeg> seated_max_rad{2.10F, 1.95F, 0.35F};
  /// Start-up in the standing phase (the suit put on and switched on with the wearer
  /// standing in the bars, held by the therapists): the self-test then checks the standing
  /// window below, and the first descent returns the knees to start_standing_seat_knee_rad.
  bool start_standing = false;
  std::array<float, kJointsPerLeg> standing_min_rad{-0.30F, -0.05F, -0.30F};
  std::array<float, kJointsPerLeg> standing_max_rad{0.60F, 0.30F, 0.30F};
  float start_standing_seat_knee_rad = 1.5708F;  ///< the seated knee of his chair, rad

  // --- supervisor, added after the first campaign (docs/safety.md) -----------------------
  /// comm_error_limit rejected frames among a node's last this many frames -> fault
  /// (frames, not periods: the shoes and the accelerometer report every second period),
  /// [comm_error_limit, 16]. 8: three rejections in a row, and every other frame rejected
  /// (reorder, stale replay) both latch; two isolated rejections are tolerated.
  uint32_t comm_error_window_frames = 8;

  // --- the rise regulated on his arrival over his feet (session 8, docs/controller.md
  // section 2 "Arrival" and section 4 item 13; every switch default off until a sweep shows
  // it better) ---------------------------------------------------------------------------
  /// (4'') phase 2 only with the feet carrying at least this, per kg of total_mass_kg: never
  /// "standing" while the seat carries him. 0: off (knees alone), N/kg, [0, 9]
  float stand_min_frf_N_per_kg = 0.0F;
  /// Rise: the knee plan's clock slows, and stands at twice this, while his CoM lags the COP
  /// reference by more than this (the measured COP once the feet carry
  /// rise_cop_min_load_fraction of his weight, the model CoM (13) before, or with the COP
  /// lost). 0: off (the timed plan), m, [0, 0.1]
  float rise_lag_margin_m = 0.0F;
  /// The measured COP is his CoM's ground projection only with the feet carrying him: below
  /// this fraction of m g (the seat or the bars carry the rest) the model CoM is used, [0.2, 1]
  float rise_cop_min_load_fraction = 0.5F;
  /// At most this much plan time withheld in one rise; then he is taken back to the seat
  /// (with rise_arrival_check_fraction on), us, [0, 10 s]
  uint32_t rise_lag_hold_max_us = 3000000;
  /// Arrival check: once the rise plan is this far through its time (0..1), he must be over
  /// his feet (the feet carrying rise_arrival_min_frf_N_per_kg, the measured COP at least
  /// rise_arrival_cop_margin_m in front of the heel pads), or he is returned to the seat
  /// (Reaction::kReturnToSeat). 0: off, [0, 1]
  float rise_arrival_check_fraction = 0.0F;
  float rise_arrival_min_frf_N_per_kg = 4.0F;  ///< over his feet: load, N/kg, [1, 9]
  float rise_arrival_cop_margin_m = 0.03F;     ///< over his feet: COP before the heels, m, [0, 0.05]
  uint32_t rise_arrival_debounce_us = 200000;  ///< not over his feet this long, us, [0, 2 s]
  /// the arrival is judged from rise_arrival_check_fraction for this much more of the plan
  /// (braced on the bars at the end of the rise his COP is back near the heels), [0.05, 1]
  float rise_arrival_window_fraction = 0.2F;
  /// (5') the sit request also moves the COP from where he stands by more than this many
  /// times the standing COP's own variation (its mean absolute deviation, learnt while
  /// standing inside the region, sit_cop_variation_time_constant_s): trunk control and sway
  /// move the COP within a few deviations, a deliberate push beyond them. 0: off (the
  /// region alone), [0, 20]
  float sit_cop_variation_factor = 4.0F;
  float sit_cop_variation_time_constant_s = 2.0F;  ///< its learning, s, [0.2, 20]
  float sit_cop_variation_min_m = 0.003F;  ///< the deviation at least this (quiet standing), m, [0.001, 0.02]

  // --- the link to the units and partial torque loss (issue 21; docs/safety.md) ----------------
  /// This many power units silent at once (age_us > unit_timeout_us) is the link, not the
  /// units: a babbling node, a bus-off controller, a cut cable starve every unit at once,
  /// while a dead unit goes silent alone. Those units are not switched off: they are
  /// commanded, enabled, with the torque they were last measured giving (their watchdog,
  /// if it has timed out, holds that torque) and taken back when heard again. units, [2, 6]
  uint32_t link_loss_min_units = 2;
  /// A unit taken back after its watchdog ran (or after a link loss): its command goes from
  /// the torque it was giving to the control law's over this time (raised cosine), so the
  /// law's different view of the held posture is no torque step, us, [0, 2000000]
  uint32_t link_resume_blend_us = 300000;
  /// Partial torque loss (bit 25): the unit's torque from its current (kt i) short of the
  /// last command by more than this fraction of that command. 0.3: a unit at 70 % of its
  /// command or less; the honest shortfall (current loop lag 1.5 ms under the 800 N m/s
  /// rate limit, 0.02 A noise) is under 2 N m, [0.1, 0.9]
  float partial_torque_fraction = 0.3F;
  /// judged only while the command is at least this large: below it the shortfall is within
  /// the current's noise and lag, N m, [1, 20]
  float partial_torque_min_Nm = 5.0F;
  /// the shortfall held this long (per sample, as bit 6), us, [5000, 1000000]
  uint32_t partial_torque_debounce_us = 50000;
  /// Sitting down, a stop for a weak unit alone (bit 25, start-only faults aside) lets the
  /// descent go on to the seat at stop_lowering_speed_mps instead of holding him half-way
  /// (the half-way hold is session 7's open hazard: his CoM creeps behind his heels), as
  /// every unit still works. Off: the descent's stop is a hold as for any fault
  bool partial_torque_lowers_descent = true;
  // --- the rise's balance law and its return (session 9, issue 20; docs/controller.md
  // section 4 items 13-15) --------------------------------------------------------------
  /// Rise: the CoM reference of (7)/(14) starts at his model CoM (13) where he sits (behind
  /// the ankles, the chair carries him) instead of 3 cm inside the heels, so the law does not
  /// push him forward at the heel limit before the plan asks it
  bool rise_cop_ref_from_posture = false;
  /// (7)'s rate term on the CoM velocity *relative to the reference's* (the planned CoM
  /// moves 10-15 cm forward in the rise: damped as an absolute rate it braked the planned
  /// motion with up to 55 N m of plantarflexion and put the COP on the toes)
  bool ankle_kd_on_reference_rate = false;
  /// Rise, before seat-off: the knee plan's clock stands while the feet carry less than this
  /// per kg of total_mass_kg (the weight has not come onto the feet); past
  /// rise_seat_off_plan_fraction of the plan. 0: off, N/kg, [0, 9]
  float rise_seat_off_min_frf_N_per_kg = 0.0F;
  /// the plan runs freely up to this fraction of its time (the first knee extension that
  /// lifts him off the seat), [0, 0.8]
  float rise_seat_off_plan_fraction = 0.2F;
  /// the return to the seat runs the rise's own plan backwards (knees, CoM reference) at
  /// this fraction of its speed, ending at the posture he rose from with zero speed; 0: the
  /// stop's lowering (supervisor), [0, 2]
  float rise_return_plan_speed_fraction = 0.0F;
  /// the lag hold (rise_lag_margin_m) acts only up to this fraction of the plan's time: late
  /// in the rise, knees at 20-25 deg, a held knee let the shanks tip back over the heel-
  /// limited ankles (pull 110 N fell where the timed plan stood him up), [0.1, 1]
  float rise_lag_plan_fraction_max = 1.0F;
  /// The ankle's balance law (phases 1-3, the COP law and the descent's shank plan) asks at
  /// most this fraction of the ankle's torque_limit_Nm: the rest is the reserve a hold or a
  /// stop needs (issue 20: >= 20 % margin to the rating). 1: the limit alone, [0.5, 1]
  float ankle_law_torque_fraction = 1.0F;
  // --- a fault late in the rise: finish or lower (issue 21; docs/safety.md, "Finish or
  // lower"; rise_fault.hpp) ------------------------------------------------------------------
  /// A stop in the rise with him over his feet (rise_finish_min_frf_N_per_kg,
  /// rise_finish_margin_m) and a fault the remaining units can ride (at most one knee off)
  /// finishes the rise along its plan and holds him standing, instead of lowering him.
  /// Off: every stop in the rise lowers (stop_lowers_rise)
  bool rise_fault_finish = true;
  /// over his feet: the feet carry at least this per kg of total_mass_kg (the rest on his
  /// arms; the seat left), N/kg, [3, 9.8]
  float rise_finish_min_frf_N_per_kg = 6.0F;
  /// and the measured COP and the model CoM this far inside the heel and toe pads (0: over
  /// the support polygon itself), m, [0, 0.05]
  float rise_finish_margin_m = 0.0F;
  /// one knee off, the other leg's model carries this share of the upper body, [0.5, 1]
  float rise_finish_leg_share = 0.9F;
  /// Standing with the shoes lost: the ankle law (7) goes on, on the model CoM, with the load
  /// of the feet's last good sample, instead of the ankles' angle hold (cop_loss.hpp). Off:
  /// the angle hold
  bool cop_loss_com_law = true;
  /// ... if the feet carried at least this per kg of total_mass_kg then, N/kg, [3, 9.8]
  float cop_loss_min_load_N_per_kg = 6.0F;

  // --- phase 0's seated hold (session 10, seated_hold.hpp; docs/controller.md) ---------
  /// hold the seated posture in phase 0 once the self-test has passed (false: the knee
  /// spring's cancellation alone, as before)
  bool seated_hold = true;
  /// position gain per joint type (hip, knee, ankle), N m/rad, [0, 500]: the knee's 150 holds
  /// the 2-5 N m the spring's model misses (its F0 and k to +-10 %) within ~1-2 deg; the
  /// hip's 0: the hip is where he leans to convey a stand-up, and any hold there resists it
  /// (20 N m/rad, bounded at 8 N m, delayed the trial's scripted lean and its rise failed)
  std::array<float, kJointsPerLeg> seated_hold_kp_Nm_per_rad{0.0F, 150.0F, 60.0F};
  /// velocity gain per joint type, N m s/rad, [0, 20]: h kd / I well below 1 for the
  /// lightest chain (a lifted foot, I ~ 0.015 kg m^2, 1 ms period + bus delay); hip 0 as kp
  std::array<float, kJointsPerLeg> seated_hold_kd_Nms_per_rad{0.0F, 6.0F, 1.0F};
  /// bound of the hold's torque per joint type, N m, [0, 30]: gentle, a fraction of the
  /// ratings (hip 70, knee 60, ankle 40); what he can move against with his arms
  std::array<float, kJointsPerLeg> seated_hold_max_Nm{8.0F, 20.0F, 10.0F};
  /// time constant with which the held angles follow his posture, s, [0.5, 60]: a
  /// deliberate repositioning over seconds is accepted, a spring's pull over 0.1 s is not
  float seated_hold_follow_s = 5.0F;
  /// the held angles stay this far inside the seated window, rad, [0, 0.2] (2 deg)
  float seated_hold_window_margin_rad = 0.035F;
  // --- partial torque loss seen in the achieved motion (session 11, issue 21; bit 25's
  // second channel; firmware/core/src/motion_torque.cpp, docs/safety.md) --------------------
  /// judge each unit's command against the torque his motion says its joint receives
  /// through the model (hip, knee: gravity (15)-(17) of the leg's share, the knee minus its
  /// spring; ankle: the floor's moment -F x_cop of its foot) while on his feet
  bool partial_torque_motion = false;
  /// the feet carrying at least this (per kg of total_mass_kg) for the model to be judged
  /// (the seat no longer carries him), N/kg, [3, 9.8]
  float partial_torque_motion_min_load_N_per_kg = 6.0F;
  /// model error allowed below (1 - partial_torque_fraction) of the command before the
  /// shortfall counts (the model against him, tissue, his arms on the bars), N m, [0, 50]
  float partial_torque_motion_margin_Nm = 6.0F;
  /// the command and the estimate low-passed with this time constant (the pots' and the
  /// pads' noise, the pads' lag), s, [0.001, 1]
  float partial_torque_motion_filter_s = 0.05F;
  /// the shortfall held this long, us, [10000, 2000000]
  uint32_t partial_torque_motion_debounce_us = 150000;
  // --- the link's faults in the rise (session 11, issue 21; rise_fault.hpp) ---------------
  /// A rise whose faults are only the link's (bit 24 and the node timeouts first seen while
  /// it was lost: units, shoes, accelerometer, a silent E-stop panel) decides finish or
  /// lower when the link is back (every unit taken back), by his state
  /// then, not when the fault latched: while the link is lost nothing the firmware commands
  /// arrives, the units hold on their own, and his momentum and arms move him on (B2 + B2 at
  /// rise + 1.0 s: behind his heels at the latch, over his feet 0.7 s later, lowered from
  /// there onto the chair at 0.62 m/s). Meanwhile a hold. Off: decided at the latch
  bool rise_fault_wait_link = true;
  /// the longest such a decision waits, then it is taken as the link stands, us,
  /// [0, 2000000]
  uint32_t rise_fault_link_wait_max_us = 500000;
  /// and, decided with every unit back and the feet carrying rise_finish_min_frf_N_per_kg
  /// (the seat has let him go), finishes the rise whatever his CoM: the rise's controller is
  /// whole again; the CoM test (rise_finish_margin_m) is for a rise finished without a unit
  bool rise_fault_link_finishes = true;
  /// ... once he is at least this far up (RiseHeightFraction): below it the way down is
  /// the shorter one (link-rise.yaml, B2 + B2: finished from rise + 0.6 s, decided about
  /// 15 % up, a shank went onto the chair and he fell; lowered from + 1.0 s, about 33 % up,
  /// he fell onto it at 0.62-0.75 m/s; each the other way ends standing / seated), [0, 1]
  float rise_finish_link_min_height_fraction = 0.25F;

  // --- phase 0's safe state and its runaway check (session 11; docs/safety.md) ------------
  /// a fault in phase 0 holds him seated (Reaction::kHold): the knees keep the spring's
  /// cancellation, the seated hold goes on with its angles frozen, the hips stay free, only
  /// a unit at fault (or a joint with no angle) is switched off; a failed self-test still
  /// enables nothing. False: every unit off (TORQUE_OFF), as before session 11; with the
  /// suit's knee spring that lets the spring straighten his knees off the seat
  bool seated_fault_hold = true;
  /// in phase 0 bit 5 (runaway) only with the unit's own torque behind the fast motion (as
  /// runaway_needs_unit_torque in every phase): a hip the firmware does not drive, swung at
  /// 3-5 rad/s by his own trunk as he leans to convey a stand-up, is no runaway (22 of 50
  /// population wearers tripped it; docs/closed-loop-status.md, Session 11). False: any joint
  /// faster than joint_speed_limit_rad_s, as in the other phases
  bool seated_runaway_needs_unit_torque = true;
  /// bit 13's alignment timeout (trunk_align_timeout_s) counts only the time in which the
  /// pots were at rest (the pot chain within trunk_align_pots_spread_max_rad for
  /// trunk_align_window_s): a wearer who keeps moving gives the accelerometer no window to
  /// align in, which is no evidence against it (no start without the alignment either:
  /// condition (1')). False: all the time seated or standing counts (8 of 32 population
  /// wearers, always moving in phase 0, latched bit 13 at 5.0 s; Session 11)
  bool trunk_align_timeout_at_rest = true;
};

/// The default parameter set (paper's values where it gives them, ours elsewhere).
Params DefaultParams();

/// Result of ValidateParams.
enum class ParamStatus : uint8_t {
  kOk = 0,          ///< the set is acceptable
  kOutOfRange = 1,  ///< `field` (element `index`) has `value` outside [min, max]
  kInconsistent = 2,///< `field` violates a relation with another field; [min, max] is the
                    ///< range allowed given the other fields
};

/// Outcome of a validation: the first offending field, its value and the allowed range.
struct ParamCheck {
  ParamStatus status = ParamStatus::kOk;
  const char* field = "";  ///< the field's name in Params (string literal)
  int index = -1;          ///< array element, -1 for a scalar
  float value = 0.0F;      ///< the offending value
  float min = 0.0F;        ///< allowed minimum
  float max = 0.0F;        ///< allowed maximum
  uint32_t field_number = 0;  ///< 1-based ordinal of the failed check (telemetry), 0 if OK
};

/// Rejects an unsafe or inconsistent parameter set. Returns kOk, or the first failing field
/// with its allowed range. Pure, no allocation; cheap enough to call every period.
[[nodiscard]] ParamCheck ValidateParams(const Params& params);

}  // namespace halemu::fw
