# rise.yaml with rise_fault_finish off: every stop in the rise lowers him, as until session 10
# (the before half of worlds/campaigns/rise-finish.yaml).
# Fault-injection world for the phases on his feet: sit-to-stand.yaml's patient (leans,
# pushes, is stood up, stands), judged only on what must hold whatever the fault: no fall,
# no hoist load, within the stops, no other contact. Standing by 10 s is not asked: a fault
# during the rise is answered by a hold, not by finishing the rise. Format: docs/scenarios.md.
name: faults-rise-lower
description: rise.yaml with every stop in the rise lowering him (rise_fault_finish off)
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
  params_file: ../firmware/trial-patient.yaml
  # a fault late in the rise is lowered too (docs/safety.md, "Finish or lower")
  overrides: {rise_fault_finish: false}

pass:
  no_fall: true
  hoist_never_loaded: true
  joints_within_stops: true
  no_other_contact: true
