# hal-firmware parameters (fw::Params): every key optional, units in the names.
# Written by `hal-firmware --print-config`; see docs/firmware-process.md.
control_period_us: 1000
shank_mass_kg: 6.62
shank_com_m: 0.25
shank_length_m: 0.45
thigh_mass_kg: 6.64
thigh_com_m: 0.2
thigh_length_m: 0.35
hat_mass_kg: 48
hat_com_m: 0.45
suit_shank_mass_kg: 1.8
suit_shank_com_m: 0.15
suit_thigh_mass_kg: 2.6
suit_thigh_com_m: 0.12
suit_waist_mass_kg: 4.4
suit_waist_com_m: 0.15
total_mass_kg: 81
gravity_mps2: 9.81
pot_offset_counts: [2048, 2048, 2048, 2048, 2048, 2048]
pot_scale_rad_per_count: [0.001449, 0.001449, 0.001449, 0.001449, 0.001449, 0.001449]
torque_per_current_Nm_per_A: [7, 6, 4, 7, 6, 4]
pad_x_m: [0.18, 0.13, -0.05, 0.18, 0.13, -0.05]
joint_speed_cutoff_Hz: 20
cop_speed_cutoff_Hz: 5
cop_min_load_N: 30
trunk_time_constant_s: 2
trunk_accel_gate_mps2: 1.5
start_hip_rad: 1.833
start_trunk_rad: 0.175
start_cop_m: 0.03
start_frf_N_per_kg: 3
start_debounce_us: 400000
rearm_us: 1000000
stand_knee_rad: 0.14
stand_debounce_us: 100000
stand_settle_us: 1000000
sit_cop_back_m: 0.0365
sit_cop_forth_m: 0.054
sit_debounce_us: 500000
seat_knee_margin_rad: 0.175
seat_height_margin_m: 0.05
seat_debounce_us: 50000
seat_decay_us: 2000000
rise_period_s: 3
descent_period_s: 7
stand_knee_ref_rad: 0.035
descent_knee_extra_rad: 0
knee_ref_speed_max_rad_s: 1
cop_ref_m: 0.1
hip_ref_speed_max_rad_s: 0.8
ref_rom_margin_rad: 0.2
trunk_ref_min_rad: -0.1
trunk_ref_max_rad: 0.9
hip_kp_Nm_per_rad: [100, 100]
hip_kd_Nms_per_rad: [3.5, 3.5]
knee_kp_Nm_per_rad: [130, 130]
knee_kd_Nms_per_rad: [3.5, 3.5]
knee_ki_Nm_per_rad_s: 150
knee_integral_max_Nm: 20
ankle_kp_Nm_per_m: [150, 150]
ankle_kd_Nms_per_m: [100, 100]
cop_limit_margin_m: 0.02
ankle_hold_kp_Nm_per_rad: 200
ankle_hold_kd_Nms_per_rad: 5
gravity_compensation_fraction: 1
standing_load_fraction: 0.8
carried_time_constant_s: 1
load_share_rule: measured
load_share_min: 0.3
load_share_time_constant_s: 0.2
knee_spring_stiffness_N_per_m: 26480
knee_spring_preload_N: 123.6
knee_spring_arm_m: 0.03
knee_spring_compensation_fraction: 1
sit_spring_compensation_fraction: 1
torque_limit_Nm: [70, 60, 40, 70, 60, 40]
torque_rate_limit_Nm_per_s: [800, 800, 800, 800, 800, 800]
joint_min_rad: [-0.35, -0.09, -0.52]
joint_max_rad: [2.45, 2, 0.52]
joint_speed_limit_rad_s: 3
unit_timeout_us: 5000
shoe_timeout_us: 10000
accel_timeout_us: 20000
comm_error_limit: 3
pot_counts_min: 16
pot_counts_max: 4079
pot_jump_max_rad: 0.03
pot_reject_limit: 2
speed_debounce_us: 5000
torque_tracking_fraction: 0.3
torque_tracking_debounce_us: 20000
overcurrent_fraction: 1.25
overcurrent_debounce_us: 10000
unit_disabled_debounce_us: 20000
frf_pad_max_N: 990
frf_pad_min_N: -20
frf_range_debounce_us: 3000
frf_airbag_tolerance_fraction: 0.08
frf_total_max_fraction: 1.4
frf_plausibility_debounce_us: 300000
airbag_check: true
accel_magnitude_tolerance_mps2: 3
accel_magnitude_debounce_us: 200000
trunk_consistency_max_rad: 0.21
trunk_consistency_debounce_us: 500000
asymmetry_max_rad: 0.26
asymmetry_debounce_us: 200000
tracking_error_max_rad: 0.35
tracking_error_debounce_us: 500000
deadline_max_us: 3000
transfer_timeout_margin_us: 3000000
descent_overrun_rad: 0.175
self_test_us: 500000
seated_min_rad: [1.05, 1.05, -0.35]
seated_max_rad: [2.1, 1.95, 0.35]
