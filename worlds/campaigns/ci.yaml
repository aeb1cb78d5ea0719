# The fault campaign CI runs (tools/test via CTest, label faults): a few dozen seated
# (phase 0) runs of rows whose reaction the firmware on main meets as docs/safety.md states,
# two seeds each, plus fault-free runs (no false stops). A few minutes on 2 cores.
# The full matrix with the known gaps is catalogue.yaml (docs/faults.md).
name: ci
scenarios: [../faults/seated.yaml]
seeds: [1, 2]
nominal: true
triggers:
  - {at_s: 1.0}
run_args: [--answer-timeout-ms, "20000", --firmware-arg=--sync-timeout-ms=20000,
           --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: S2, target: [hip_l, knee_r], offset_deg: 15}
  - {id: S5, mode: [open, short, dropout], target: knee_r}
  - {id: S7, target: shoe_r, offset_N: 80}
  - {id: S8, target: shoe_l}
  - {id: S9, mode: dropout, target: accel}
  - {id: A1, target: knee_l}
  - {id: A2, target: ankle_r}
  - {id: A5, target: hip_l}
  - {id: B1, target: knee_l, count: [2, 10]}
  - {id: B2, target: [hip_r, estop]}
  - {id: B5, target: [ankle_l, shoe_r]}
  - {id: S6, mode: saturated, target: shoe_l, pad: heel}
  - {id: B4, mode: reorder, target: knee_r}
  - {id: B7, target: accel, dlc: 0}
  - {id: B10, target: cmd_l}
  - {id: P2}
  - {id: W2, target: knees, torque_Nm: -30, duration_s: 0.5}
  - {id: W3}
pairs:
  - [{id: S1, target: knee_l}, {id: B2, target: shoe_l}]
