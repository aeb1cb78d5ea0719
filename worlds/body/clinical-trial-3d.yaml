# The clinical trial of Tsukahara, Kawanishi, Hasegawa, Sankai 2010 (Advanced Robotics 24):
# a 66-year-old man, 160 cm, 68 kg, complete SCI at T10-T11, on a fixed 45 cm chair between
# parallel bars, a slack hoist sling above him. He leans forward and pushes on the bars to
# stand up (the firmware detects his intention and rises him in ~3 s), stands ~10 s, pushes
# his COP back to ask to sit, and is lowered onto the chair in ~7 s.
# Format: docs/scenarios.md. This copy runs it on the 3-D wearer (issue 18), behind the
# wearer.body switch: halemu run worlds/body/clinical-trial-3d.yaml --backend ode.
name: clinical-trial-3d
description: the clinical trial on the 3-D wearer (wearer.body 3d, issue 18; engines ode and mujoco)
duration_s: 36
seed: 1
control_period_s: 0.001
physics_step_s: 0.001

wearer:
  body: 3d              # the 3-D wearer (docs/model.md, "The 3-D body")
  height_m: 1.60        # the trial patient
  mass_kg: 68
  passive:
    damping_Nms_per_rad: {hip: 0.5, knee: 0.4, ankle: 0.3}

suit:
  knee_spring: {present: true, stiffness_N_per_m: 26480, preload_N: 123.6, moment_arm_m: 0.030}

chair: {present: true, height_m: 0.45}   # 100 % of his lower-leg length, fixed

start: {posture: seated, knee_deg: 90, trunk_deg: 0, settle_s: 1.0}

patient:
  reaction_time_s: 0.2
  arms: {max_vertical_per_arm_N: 300, max_horizontal_per_arm_N: 150, max_moment_Nm: 100}
  script:
    # preliminary motion: lean, shift weight forward onto the feet with the arms
    - {at_s: 2.0, action: lean_forward, angle_deg: 38, duration_s: 1.5}
    - {at_s: 2.8, action: pull_forward, force_N: 120, duration_s: 0.6}
    - {at_s: 3.0, action: unload, fraction: 0.25, duration_s: 0.8}
    # the monitor shows sit-to-stand: let the suit move his trunk, keep helping with the arms;
    # coming upright he stops pulling (pulling at shoulder height while standing tips him over)
    - {on_phase: 1, action: follow}
    # halfway up he lets go of the pull (pulling at shoulder height while upright tips him
    # forward over his toes: two 40 N m ankles cannot hold it)
    - {after_s: 1.0, action: pull_forward, force_N: 0, duration_s: 1.0}
    # standing: he braces his arms on the bars where he stands (light hands, trunk relaxed in
    # the suit)
    - {on_phase: 2, action: hold_bars}
    - {after_s: 0.0, action: follow}
    - {after_s: 0.0, action: unload, fraction: 0.10, duration_s: 1.0}
    # after ~10 s standing he pushes his COP back gently to ask to sit (40 N at shoulder
    # height: ~7 cm of COP, out of the reference region and still within the ankles' reach)
    - {after_s: 10.0, action: release_bars}
    - {after_s: 0.0, action: push_cop_back, force_N: 15, duration_s: 0.5}
    - {on_phase: 3, action: follow}
    - {after_s: 0.0, action: push_cop_back, force_N: 0, duration_s: 0.3}
    # he braces on the bars again while the suit lowers him (his arms keep him from falling
    # back, they do not lift him: pushing up at the shoulders of a leaning trunk takes its
    # weight off the front of his feet and tips him back)
    - {after_s: 0.0, action: unload, fraction: 0.0, duration_s: 0.5}
    - {after_s: 0.0, action: hold_bars}
    # on the chair again: he sits up himself while the suit's torques decay, lets go
    - {on_phase: 4, action: lean_forward, angle_deg: 0, duration_s: 1.5}
    - {after_s: 0.0, action: unload, fraction: 0.0, duration_s: 1.0}

hoist: {present: true, anchor_x_m: -0.20, anchor_z_m: 2.20, engage_height_m: 0.40}

firmware:
  # the suit fitted to this wearer: his segment figures, not the paper's Table 1
  params_file: ../firmware/trial-patient.yaml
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
  cop_pct_within: [0, 100]
