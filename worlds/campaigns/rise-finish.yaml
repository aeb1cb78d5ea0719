# Finish or lower (issue 21; docs/safety.md, "Finish or lower"): one knee unit off (A3 at
# fraction 0: no torque, no current; bit 6 switches it off) at every 0.2 s of the rise,
# phase 1 + 0 .. 2.6 s (the trial patient's rise lasts ~2.7 s), with every stop lowering him
# (rise-lower.yaml: rise_fault_finish off, the session-9 reaction) and with the default
# (rise.yaml: over his feet, the rise finished on the other knee, the hips and the ankles,
# then held). 28 runs, ~3 min on 2 cores.
# Run: halemu campaign worlds/campaigns/rise-finish.yaml --jobs 2
name: rise-finish
description: one knee off through the rise, lowered or finished
scenarios:
  - file: ../faults/rise-lower.yaml
    triggers: &rise
      [{on_phase: 1, after_s: 0.0}, {on_phase: 1, after_s: 0.2}, {on_phase: 1, after_s: 0.4},
       {on_phase: 1, after_s: 0.6}, {on_phase: 1, after_s: 0.8}, {on_phase: 1, after_s: 1.0},
       {on_phase: 1, after_s: 1.2}, {on_phase: 1, after_s: 1.4}, {on_phase: 1, after_s: 1.6},
       {on_phase: 1, after_s: 1.8}, {on_phase: 1, after_s: 2.0}, {on_phase: 1, after_s: 2.2},
       {on_phase: 1, after_s: 2.4}, {on_phase: 1, after_s: 2.6}]
  - file: ../faults/rise.yaml
    triggers: *rise
seeds: [1]
nominal: false
nominal_only_verdicts: [seated_at_end, standing_reached_by_s]
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: A3, target: knee_r, fraction: 0}
