# Every catalogue row (../../shared/spec/faults.md, docs/faults.md) the emulator injects, in
# every phase where it applies. Run: halemu campaign worlds/campaigns/catalogue.yaml --jobs 2
# Result table: docs/faults.md ("Catalogue campaign").
name: catalogue
description: every implemented fault row, seated (phase 0)
scenarios: [../faults/seated.yaml]
seeds: [1]
nominal: true
triggers:
  - {at_s: 1.0}
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: S1, target: knee_l}
  - {id: S2, target: [hip_l, knee_r], offset_deg: [5, 15]}
  - {id: S3, target: knee_l, rate_deg_per_s: 5, scenarios: [../faults/seated-long.yaml]}
  - {id: S4, mode: noise, target: knee_l, noise_counts: 20}
  - {id: S4, mode: spike, target: hip_r, probability: 0.01}
  - {id: S4, mode: bitflip, target: ankle_l, probability: 0.005}
  - {id: S5, mode: [open, short, dropout], target: knee_r}
  - {id: S5, mode: slow, target: hip_l, period_ms: 20}
  - {id: S6, mode: [saturated, zero], target: shoe_l, pad: heel}
  - {id: S7, target: shoe_r, offset_N: [40, 80]}
  - {id: S8, target: shoe_l}
  - {id: S9, mode: [stuck, noise, dropout], target: accel}
  - {id: S9, mode: bias, target: accel, bias_g: [0.3, 0.5], scenarios: [../faults/seated-long.yaml]}
  # ignores_disable: true is a known gap (docs/safety.md limits: needs a hardware STO)
  - {id: A1, target: [knee_l, hip_r], ignores_disable: [false, true]}
  - {id: A2, target: ankle_r}
  - {id: A3, target: knee_l}
  - {id: A4, mode: direction, target: knee_l, at_s: 0}
  # known gap: a wrong gear ratio is invisible seated (docs/safety.md limits, residual risk)
  - {id: A4, mode: gear, target: knee_r, at_s: 0}
  - {id: A5, target: hip_l, boot_ms: 200}
  - {id: A6, target: knee_r}
  - {id: B1, target: [knee_l, shoe_r], count: [2, 10]}
  - {id: B1, target: cmd_l, count: 60}
  - {id: B2, target: [hip_r, shoe_l, accel, estop]}
  - {id: B3, target: knee_l, delay_ms: 3}
  - {id: B4, mode: [duplicate, reorder, stale], target: knee_r}
  - {id: B5, target: [ankle_l, shoe_r], bits: [1, 3]}
  - {id: B5, target: cmd_r, bits: 1}
  - {id: B6, target: hip_l, as: knee_l}
  - {id: B7, target: accel, dlc: [0, 12]}
  - {id: B8, target: [knee_l, shoe_r]}
  - {id: B9, target: ankle_r}
  - {id: B10, target: cmd_l}
  - {id: P1, torque_fraction: 0.5, duration_s: 0.5, brownout: true}
  - {id: P2}
  - {id: P4, off_ms: 300}
  - {id: W1, force_N: 150, duration_s: 1.0}
  - {id: W2, target: [knee_l, knees], torque_Nm: [-30, 30], duration_s: 0.5}
  - {id: W3}
pairs:
  - [{id: S1, target: knee_l}, {id: B2, target: shoe_l}]
  - [{id: A3, target: knee_r}, {id: P1, torque_fraction: 0.5}]
  - [{id: S6, mode: zero, target: shoe_r}, {id: W1, force_N: 150}]
  - [{id: B5, target: hip_l}, {id: W3}]
