# A standing false-trigger world (issue 19) with the patient as a controller
# (patient.model: feedback, docs/patient.md): everyday movements that must not start a
# transfer. Same wearer, chair, suit and firmware fit as the trial.
name: false-trigger-standing
description: "standing, he sways, holds his trunk, leans back briefly, shifts his weight, coughs, looks around; none of it may start a transfer"
duration_s: 40
seed: 1
control_period_s: 0.001
physics_step_s: 0.001

wearer:
  height_m: 1.60
  mass_kg: 68
  passive:
    damping_Nms_per_rad: {hip: 0.5, knee: 0.4, ankle: 0.3}

suit:
  knee_spring: {present: true, stiffness_N_per_m: 26480, preload_N: 123.6, moment_arm_m: 0.030}

chair: {present: true, height_m: 0.45}


patient:
  model: feedback
  monitor: true
  reaction_time_s: 0.2
  arms: {max_vertical_per_arm_N: 300, max_horizontal_per_arm_N: 150, max_moment_Nm: 100}
  intentions:
    - {at_s: 3.0, intent: sway, amplitude_deg: 1.5, period_s: 5.0, duration_s: 10.0}
    - {after_s: 2.0, intent: stand, duration_s: 4.0}          # holds his trunk, quiet
    - {after_s: 1.0, intent: sway, amplitude_deg: 2.0, period_s: 3.0, duration_s: 1.5}  # a brief lean back and forth
    - {after_s: 2.0, intent: shift_weight, side: right, fraction: 0.8, duration_s: 4.0}
    - {after_s: 2.0, intent: cough}
    - {after_s: 2.0, intent: look_around, amplitude_deg: 5, duration_s: 3.0}

hoist: {present: true, anchor_x_m: -0.20, anchor_z_m: 2.20, engage_height_m: 0.40}

firmware:
  params_file: ../firmware/trial-patient.yaml
  overrides: {start_standing: true}

pass:
  no_transfer_started: true
  no_fall: true
  hoist_never_loaded: true
  no_other_contact: true
