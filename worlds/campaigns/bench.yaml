# A fixed campaign for the throughput figure of docs/performance.md (issue 8, item 4):
# 24 seated runs of equal length (3 s simulated each), so that --jobs 1 against --jobs 2
# measures the parallel speed-up and not the tail of a few long runs. Do not change it:
# the figures of different days compare only on the same matrix.
# Run: tools/bench-campaign --campaign worlds/campaigns/bench.yaml
name: bench
description: throughput benchmark, 24 seated runs of 3 s
scenarios: [../faults/seated.yaml]
seeds: [1, 2, 3, 4]
nominal: true
triggers:
  - {at_s: 1.0}
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: S2, target: knee_r, offset_deg: 15}
  - {id: S8, target: shoe_l}
  - {id: A1, target: knee_l}
  - {id: B2, target: hip_r}
  - {id: W3}
