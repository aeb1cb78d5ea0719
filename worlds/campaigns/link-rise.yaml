# The link lost for 200 ms mid-rise (issue 21; docs/safety.md, "The link lost in the rise"):
# link-resume.yaml's rise rows, a babbling node (B9) and both command frames lost (B2 pair)
# at rise + 0.2 .. 1.4 s. Until session 11, + 1.0 s (both) and B9 + 1.4 s fell onto the chair
# at 0.60-0.78 m/s: lowered from high with his CoM going behind his heels (and B9's knees
# switched off for a speed the link's gap made). ~1 min on 2 cores.
# Run: halemu campaign worlds/campaigns/link-rise.yaml --jobs 2
name: link-rise
description: 200 ms of lost link at rise + 0.2 .. 1.4 s
scenarios:
  - file: ../faults/rise.yaml
    triggers:
      [{on_phase: 1, after_s: 0.2}, {on_phase: 1, after_s: 0.6}, {on_phase: 1, after_s: 1.0},
       {on_phase: 1, after_s: 1.2}, {on_phase: 1, after_s: 1.4}]
seeds: [1]
nominal: false
nominal_only_verdicts: [seated_at_end, standing_reached_by_s]
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: B9, target: ankle_r, duration_s: 0.2}
pairs:
  - [{id: B2, target: cmd_l, duration_s: 0.2}, {id: B2, target: cmd_r, duration_s: 0.2}]
