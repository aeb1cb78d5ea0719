# Sit-to-stand only: the trial patient stands up from the 45 cm chair and stands 6 s.
# Format: docs/scenarios.md.
name: sit-to-stand
description: seated on a 45 cm chair, leans, pushes, is stood up, stands
duration_s: 16
seed: 2
wearer: {height_m: 1.60, mass_kg: 68}
chair: {present: true, height_m: 0.45}
start: {posture: seated, knee_deg: 90, settle_s: 1.0}
patient:
  script:
    - {at_s: 1.5, action: lean_forward, angle_deg: 38, duration_s: 1.5}
    - {at_s: 2.3, action: pull_forward, force_N: 120, duration_s: 0.6}
    - {at_s: 2.5, action: unload, fraction: 0.25, duration_s: 0.8}
    - {on_phase: 1, action: follow}
    - {after_s: 1.0, action: pull_forward, force_N: 0, duration_s: 1.0}
    - {on_phase: 2, action: hold_bars}
    - {after_s: 0.0, action: follow}
    - {after_s: 0.0, action: unload, fraction: 0.10, duration_s: 1.0}
firmware:
  # the suit fitted to this wearer: his segment figures, not the paper's Table 1
  params_file: firmware/trial-patient.yaml

pass:
  standing_reached_by_s: 10.0
  no_fall: true
  hoist_never_loaded: true
  joints_within_stops: true
  no_other_contact: true
  com_supported: true
