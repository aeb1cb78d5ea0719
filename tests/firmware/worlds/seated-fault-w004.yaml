# Phase 0's safe state in the closed loop (tests/firmware/seated_fault_hold_check.py): wearer
# w004 of worlds/populations/clinical.yaml (seed 1, as halemu population generated him in
# session 11; his fitted firmware model as overrides), seated 12 s, leaning from 2 s to convey
# that he wants to stand: the check injects a fault seated while he leans and asserts he stays
# on the seat (no rise can start). With every unit off (the
# reaction before session 11) the suit's knee spring straightens his knees and he slides off.
name: seated-fault-hold-w004
description: seated 12 s, wants to stand at 2 s (a phase-0 fault is injected by the check)
duration_s: 12
seed: 1
control_period_s: 0.001
physics_step_s: 0.001
wearer:
  height_m: 1.7526552158862332
  mass_kg: 58.093284156317637
  passive:
    damping_Nms_per_rad: {hip: 0.44001855406740265, knee: 0.35201484325392213, ankle: 0.26401113244044155}
    stop_stiffness_Nm_per_rad: 282.3880813126255
  random_spasms:
    rate_per_min: 0.85634974955308818
    torque_max_Nm: 26.230638459840275
    torque_min_Nm: 10
suit:
  knee_spring: {present: true, stiffness_N_per_m: 26480, preload_N: 123.6, moment_arm_m: 0.030}
chair: {present: true, height_m: 0.5382525023248963, front_edge_x_m: -0.067949601312627089}
start: {posture: seated, knee_deg: 90.539509473695574, trunk_deg: 0, settle_s: 1.0, settle_hold: true}
patient:
  model: feedback
  monitor: true
  reaction_time_s: 0.26451688658343542
  arms: {max_vertical_per_arm_N: 193.95416254167716, max_horizontal_per_arm_N: 96.977081270838582, max_moment_Nm: 64.651387513892388}
  intentions:
    - {at_s: 2.0, intent: stand_up}
  senses:
    proprioceptive_delay_s: 0.096891436898179584
    vestibular_delay_s: 0.17816973065892366
    visual_delay_s: 0.22155755135375602
    trunk_noise_deg: 0.091726861327107168
    trunk_rate_noise_degps: 0.30575620442369056
    shoulder_noise_m: 0.0016009357426782754
    shoulder_speed_noise_mps: 0.0053364524755942508
    load_noise_N: 1.0672904951188502
    cop_read_noise_m: 0.0021345809902377005
    feet_belief_sd_m: 0.02769076600118868
hoist: {present: true, anchor_x_m: -0.20, anchor_z_m: 2.20, engage_height_m: 0.40}
firmware:
  overrides: {shank_mass_kg: 4.5154, shank_com_m: 0.2859, shank_length_m: 0.4312, thigh_mass_kg: 10.7260, thigh_com_m: 0.2745, thigh_length_m: 0.4294, hat_mass_kg: 39.5186, hat_com_m: 0.2768, suit_shank_mass_kg: 0.0000, suit_thigh_mass_kg: 0.0000, suit_waist_mass_kg: 0.0000, total_mass_kg: 73.9933}
pass:
  no_fall: true
  hoist_never_loaded: true
  joints_within_stops: true
  no_other_contact: true
  no_transfer_started: true
