# Fault-injection world: the trial patient seated on the 45 cm chair for 3 s, leaning
# slightly, hands on the bars, no intention to stand. Faults in phase 0 (sitting) are
# injected into it from the command line or a campaign (docs/faults.md); the firmware
# must raise the fault, hold him seated (phase 0's safe state: the knees cancelling the
# spring, a faulty unit off; docs/safety.md) and never start a transfer.
# Format: docs/scenarios.md.
name: faults-seated
description: seated 3 s, no intention to stand (phase-0 fault world)
duration_s: 3
seed: 1
control_period_s: 0.001
physics_step_s: 0.001

wearer: {height_m: 1.60, mass_kg: 68}
chair: {present: true, height_m: 0.45}
start: {posture: seated, knee_deg: 90, trunk_deg: 0, settle_s: 1.0}

patient:
  script:
    - {at_s: 0.5, action: lean_forward, angle_deg: 10, duration_s: 1.0}

hoist: {present: true, anchor_x_m: -0.20, anchor_z_m: 2.20, engage_height_m: 0.40}

firmware:
  # the suit fitted to this wearer: his segment figures, not the paper's Table 1
  params_file: ../firmware/trial-patient.yaml

pass:
  no_fall: true
  joints_within_stops: true
  hoist_never_loaded: true
  no_transfer_started: true
