# Soak: the clinical trial's sit-stand-sit cycle (worlds/clinical-trial.yaml) with a shorter
# stand (4 s) and a rest on the chair, as one cycle. tools/soak repeats the script's cycle
# (between the "cycle" marks) N times into one scenario and runs it in lockstep, checking
# deadline misses, fault codes, the drift of the phase timings and the memory of halemu and
# hal-firmware (docs/reliability.md). Alone, this file is one cycle. Format: docs/scenarios.md.
name: soak
description: repeated sit-stand-sit cycles (one here; tools/soak makes N)
duration_s: 30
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

start: {posture: seated, knee_deg: 90, trunk_deg: 0, settle_s: 1.0}

patient:
  reaction_time_s: 0.2
  arms: {max_vertical_per_arm_N: 300, max_horizontal_per_arm_N: 150, max_moment_Nm: 100}
  script:
    # cycle begin (tools/soak: in the following cycles the first step is "after_s: 5.0",
    # 5 s after he began to sit up: a rest, beyond the 1 s re-arm time)
    - {at_s: 2.0, action: lean_forward, angle_deg: 38, duration_s: 1.5}
    - {after_s: 0.8, action: pull_forward, force_N: 120, duration_s: 0.6}
    - {after_s: 0.2, action: unload, fraction: 0.25, duration_s: 0.8}
    - {on_phase: 1, action: follow}
    - {after_s: 1.0, action: pull_forward, force_N: 0, duration_s: 1.0}
    - {on_phase: 2, action: hold_bars}
    - {after_s: 0.0, action: follow}
    - {after_s: 0.0, action: unload, fraction: 0.10, duration_s: 1.0}
    - {after_s: 4.0, action: release_bars}
    - {after_s: 0.0, action: push_cop_back, force_N: 15, duration_s: 0.5}
    - {on_phase: 3, action: follow}
    - {after_s: 0.0, action: push_cop_back, force_N: 0, duration_s: 0.3}
    - {after_s: 0.0, action: unload, fraction: 0.0, duration_s: 0.5}
    - {after_s: 0.0, action: hold_bars}
    # on the chair again (the monitor shows phase 4: the seat has him): he holds his trunk
    # where the suit leaves it while its torques decay and, once he feels the seat carry him
    # (0.1 s), lets go of the bars (braced after
    # sitting, his next lean loads his feet only 1.7 N/kg, under the 2.0 N/kg of start
    # condition (3); sitting up while the suit still decays pushes him back along the seat,
    # his trunk moment acting through his hands)
    - {on_phase: 4, action: hold}
    - {after_s: 0.0, action: unload, fraction: 0.0, duration_s: 1.0}
    - {after_s: 0.1, action: release_bars}
    # seated (phase 0), his hands free: he sits up slowly and rests
    - {on_phase: 0, action: lean_forward, angle_deg: 0, duration_s: 2.0}
    # cycle end

hoist: {present: true, anchor_x_m: -0.20, anchor_z_m: 2.20, engage_height_m: 0.40}

firmware:
  params_file: firmware/trial-patient.yaml
  overrides: {}

faults: []

pass:
  standing_reached_by_s: 10.0
  seated_at_end: true
  no_fall: true
  hoist_never_loaded: true
  joints_within_stops: true
  no_other_contact: true
  com_supported: true
