# The catalogue rows in the phases on his feet (docs/faults.md): while he is stood up
# (phase 1 + 0.4 s), standing (phase 2 + 2 s), and while he is sat down (phase 3 + 1 s), plus
# the chair moved / missing during the descent (W5, standing start). Needs a firmware that
# stands the trial patient up (on main before the closed-loop fix lands, every phase trigger
# here stays unfired and its run fails `fault_applied:`, by design: a fault that was not
# applied proves nothing). Run: halemu campaign worlds/campaigns/phases.yaml --jobs 2
name: phases
description: faults while rising, standing and sitting down
scenarios:
  - {file: ../faults/rise.yaml, triggers: [{on_phase: 1, after_s: 0.4}, {on_phase: 2, after_s: 2.0}]}
  - {file: ../clinical-trial.yaml, triggers: [{on_phase: 3, after_s: 1.0}]}
seeds: [1]
nominal: true
# A fault run is judged by the safety verdicts (no fall, hoist, stops, contact, CoM, torque
# within rating, no false start, no automatic resume, detection within its time) and by its
# reaction's end state, not by what only the nominal transfer promises: a stop in phases
# 1-3 is a hold (docs/safety.md), he ends held on his feet, neither seated nor "standing by
# 10 s". Every row still shows these verdicts' outcome (report: "not judged"); docs/faults.md
nominal_only_verdicts: [seated_at_end, standing_reached_by_s]
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: S1, target: knee_l}
  - {id: S2, target: knee_r, offset_deg: 15}
  - {id: S3, target: hip_l, rate_deg_per_s: 5}
  - {id: S4, mode: spike, target: knee_l, probability: 0.01}
  - {id: S5, mode: [open, dropout], target: knee_r}
  - {id: S6, mode: [saturated, zero], target: shoe_l, pad: heel}
  - {id: S7, target: shoe_r, offset_N: 80}
  - {id: S8, target: shoe_l}
  - {id: S9, mode: [bias, dropout], target: accel}
  - {id: A1, target: knee_l}
  - {id: A2, target: ankle_r}
  - {id: A3, target: knee_r}
  - {id: A5, target: hip_l}
  - {id: A6, target: knee_l}
  - {id: B1, target: knee_l, count: [2, 10]}
  - {id: B2, target: [hip_r, shoe_l, accel, estop]}
  - {id: B4, mode: duplicate, target: knee_r}
  - {id: B5, target: [ankle_l, cmd_r]}
  - {id: B8, target: knee_l}
  - {id: B9, target: ankle_r}
  - {id: B10, target: cmd_l}
  - {id: P1, torque_fraction: 0.5, duration_s: 1.0}
  - {id: P2}
  - {id: W1, force_N: 150, duration_s: 1.0}
  - {id: W2, target: knees, torque_Nm: [-30, 30], duration_s: 0.5}
  - {id: W3}
  # (with the firmware's seat evidence on: seat_evidence_required, docs/faults.md W5)
  - {id: W5, mode: [missing, moved], at_s: 0, scenarios: [../faults/stand-to-sit-seat-evidence.yaml]}
pairs:
  - [{id: S1, target: knee_l}, {id: B2, target: shoe_l}]
  - [{id: A3, target: knee_r}, {id: P1, torque_fraction: 0.5}]
  - [{id: S6, mode: zero, target: shoe_r}, {id: W1, force_N: 150}]
  - [{id: A1, target: hip_l}, {id: W3}]
