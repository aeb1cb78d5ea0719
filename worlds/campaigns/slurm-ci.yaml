# The campaign of the Slurm test (tests/emulator/faults/slurm_campaign_test.sh, CTest label
# slurm, docs/cluster.md): 20 short seated runs (nominal and nine phase-0 faults the firmware
# on main answers as docs/safety.md states, two seeds), run once locally with --jobs 2 and
# once as a job array on a throwaway single-node cluster; the tables must agree.
name: slurm-ci
scenarios: [../faults/seated.yaml]
seeds: [1, 2]
nominal: true
triggers:
  - {at_s: 1.0}
run_args: [--answer-timeout-ms, "20000", --firmware-arg=--sync-timeout-ms=20000,
           --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000", --startup-timeout-ms, "60000"]  # a shared machine's allowances
faults:
  - {id: S2, target: hip_l, offset_deg: 15}
  - {id: S5, mode: open, target: knee_r}
  - {id: S7, target: shoe_r, offset_N: 80}
  - {id: S8, target: shoe_l}
  - {id: S9, mode: dropout, target: accel}
  - {id: A1, target: knee_l}
  - {id: A2, target: ankle_r}
  - {id: B2, target: hip_r}
  - {id: W3}
