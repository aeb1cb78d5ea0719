# A quick look at the phases on his feet: 11 rows mid-rise (phase 1 + 0.4 s) and standing
# (phase 2 + 2 s), 23 runs, ~2.5 min on 2 cores (docs/faults.md, "Phases 1 and 2").
name: phases-quick
scenarios:
  - {file: ../faults/rise.yaml, triggers: [{on_phase: 1, after_s: 0.4}, {on_phase: 2, after_s: 2.0}]}
seeds: [1]
nominal: true
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: S1, target: knee_l}
  - {id: S2, target: knee_r, offset_deg: 15}
  - {id: S5, mode: open, target: knee_r}
  - {id: S8, target: shoe_l}
  - {id: A1, target: knee_l}
  - {id: A3, target: knee_r}
  - {id: B2, target: hip_r}
  - {id: B10, target: cmd_l}
  - {id: P2}
  - {id: W1, force_N: 150, duration_s: 1.0}
  - {id: W3}
