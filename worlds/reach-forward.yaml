# A false-trigger check: seated, the patient leans forward twice to reach for something
# (trunk 35 and 40 deg) without pushing on the bars or unloading. He never means to stand:
# the firmware must not start a transfer. Format: docs/scenarios.md.
name: reach-forward
description: seated, leans forward to reach twice, never means to stand
duration_s: 14
seed: 4
wearer: {height_m: 1.60, mass_kg: 68}
chair: {present: true, height_m: 0.45}
start: {posture: seated, knee_deg: 90, settle_s: 1.0}
patient:
  script:
    - {at_s: 1.5, action: reach_forward, angle_deg: 35, duration_s: 1.5}
    - {after_s: 3.5, action: lean_forward, angle_deg: 0, duration_s: 1.5}
    - {after_s: 2.5, action: reach_forward, angle_deg: 40, duration_s: 1.2}
    - {after_s: 3.0, action: lean_forward, angle_deg: 0, duration_s: 1.5}
firmware:
  # the suit fitted to this wearer: his segment figures, not the paper's Table 1
  params_file: firmware/trial-patient.yaml

pass:
  no_transfer_started: true
  no_fall: true
  hoist_never_loaded: true
  no_other_contact: true
