# A fixed campaign for the throughput figure of docs/performance.md (issue 8, item 4):
# 24 seated runs ofequal length (3 s simulated each), so that --jobs 1 against --jobs 2
# measures the parallel speed-up and not the tail of a few long runs. Do not change it:
# the figures of different days compare only on the same matrix.
# Run: tools/bench-campaign --campaign worlds/campaigns/bench.yammware-arg=--watchdog-ms=20000]
faults:
  - {id: S2, target: knee_r, offset_deg: 15}
  - {id: S8, target: shoe_l}
  - {id: A1, target: knee_l}
  - {id: B1, target: hip_r}
  - {id: W3}
