# Fault-injection world for standing with his hands off the bars (transfer-sweep.yaml):
# rise.yaml's patient, who, 1 s after he is stood up, lets go of the bars (no bracing, no
# unloading): what a unit that stops holding costs when no arm can catch him. Judged as
# rise.yaml. Format: docs/scenarios.md.
name: faults-rise-hands-off
description: stood up from the 45 cm chair, standing with his hands off the bars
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
    - {after_s: 1.0, action: release_bars}
    - {after_s: 0.0, action: unload, fraction: 0.0, duration_s: 0.5}
firmware:
  # the suit fitted to this wearer: his segment figures, not the paper's Table 1
  params_file: ../firmware/trial-patient.yaml

pass:
  no_fall: true
  hoist_never_loaded: true
  joints_within_stops: true
  no_other_contact: true
