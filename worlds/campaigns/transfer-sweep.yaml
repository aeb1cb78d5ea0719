# Every applicable catalogue fault swept through the whole transfer (issue 21): triggers
# seated (at 1.0 s and 2.5 s, before he starts), every 0.2 s of the rise (phase 1 + 0 .. 2.6 s;
# the trial patient's rise lasts ~2.7 s), standing at phase 2 + 0.5, 2 and 5 s with his hands
# on the bars (rise.yaml) and at + 2 and 5 s with them off (rise-hands-off.yaml: he lets go
# 1 s after standing), every 0.2 s of the descent (phase 3 + 0 .. 9.6 s, clinical-trial.yaml:
# the descent lasts ~9.7 s, his hands off the bars, as the trial's patient lets go before
# it) and at phase 4 + 1 s. Hands on the bars during the descent is not in it: no shipped
# world holds the bars while sitting down (a patient script would have to; docs/faults.md).
# Rows not swept: A4 and W5 act from power-on (catalogue.yaml, phases.yaml have them), F1, F2,
# W4 cannot be injected (docs/faults.md). Bus silence is B9 (a babbling node starves every
# frame behind it, commands included) for 0.2 s and to the end; A7 pairs show the same with
# the units' watchdog back to safe torque off (the suit without docs/safety.md's default).
# 3,908 runs: hours on 2 cores. A stratified sample: --shard 1/29 (the matrix index mod 29,
# coprime to every world's trigger count, so each fault meets a spread of trigger times);
# the CI subset is transfer-sweep-ci.yaml. The report's heat map is fault x trigger.
# Run: halemu campaign worlds/campaigns/transfer-sweep.yaml --jobs 2 [--shard 1/29]
name: transfer-sweep
description: every catalogue fault at every 0.2 s of the rise and the descent, standing and seated
scenarios:
  - file: ../faults/rise.yaml
    triggers:
      [{at_s: 1.0}, {at_s: 2.5}, {on_phase: 1, after_s: 0.0}, {on_phase: 1, after_s: 0.2},
       {on_phase: 1, after_s: 0.4}, {on_phase: 1, after_s: 0.6}, {on_phase: 1, after_s: 0.8},
       {on_phase: 1, after_s: 1.0}, {on_phase: 1, after_s: 1.2}, {on_phase: 1, after_s: 1.4},
       {on_phase: 1, after_s: 1.6}, {on_phase: 1, after_s: 1.8}, {on_phase: 1, after_s: 2.0},
       {on_phase: 1, after_s: 2.2}, {on_phase: 1, after_s: 2.4}, {on_phase: 1, after_s: 2.6},
       {on_phase: 2, after_s: 0.5}, {on_phase: 2, after_s: 2.0}, {on_phase: 2, after_s: 5.0}]
  - file: ../faults/rise-hands-off.yaml
    triggers: [{on_phase: 2, after_s: 2.0}, {on_phase: 2, after_s: 5.0}]
  - file: ../clinical-trial.yaml
    triggers:
      [{on_phase: 3, after_s: 0.0}, {on_phase: 3, after_s: 0.2}, {on_phase: 3, after_s: 0.4},
       {on_phase: 3, after_s: 0.6}, {on_phase: 3, after_s: 0.8}, {on_phase: 3, after_s: 1.0},
       {on_phase: 3, after_s: 1.2}, {on_phase: 3, after_s: 1.4}, {on_phase: 3, after_s: 1.6},
       {on_phase: 3, after_s: 1.8}, {on_phase: 3, after_s: 2.0}, {on_phase: 3, after_s: 2.2},
       {on_phase: 3, after_s: 2.4}, {on_phase: 3, after_s: 2.6}, {on_phase: 3, after_s: 2.8},
       {on_phase: 3, after_s: 3.0}, {on_phase: 3, after_s: 3.2}, {on_phase: 3, after_s: 3.4},
       {on_phase: 3, after_s: 3.6}, {on_phase: 3, after_s: 3.8}, {on_phase: 3, after_s: 4.0},
       {on_phase: 3, after_s: 4.2}, {on_phase: 3, after_s: 4.4}, {on_phase: 3, after_s: 4.6},
       {on_phase: 3, after_s: 4.8}, {on_phase: 3, after_s: 5.0}, {on_phase: 3, after_s: 5.2},
       {on_phase: 3, after_s: 5.4}, {on_phase: 3, after_s: 5.6}, {on_phase: 3, after_s: 5.8},
       {on_phase: 3, after_s: 6.0}, {on_phase: 3, after_s: 6.2}, {on_phase: 3, after_s: 6.4},
       {on_phase: 3, after_s: 6.6}, {on_phase: 3, after_s: 6.8}, {on_phase: 3, after_s: 7.0},
       {on_phase: 3, after_s: 7.2}, {on_phase: 3, after_s: 7.4}, {on_phase: 3, after_s: 7.6},
       {on_phase: 3, after_s: 7.8}, {on_phase: 3, after_s: 8.0}, {on_phase: 3, after_s: 8.2},
       {on_phase: 3, after_s: 8.4}, {on_phase: 3, after_s: 8.6}, {on_phase: 3, after_s: 8.8},
       {on_phase: 3, after_s: 9.0}, {on_phase: 3, after_s: 9.2}, {on_phase: 3, after_s: 9.4},
       {on_phase: 3, after_s: 9.6}, {on_phase: 4, after_s: 1.0}]
seeds: [1]
nominal: true
nominal_only_verdicts: [seated_at_end, standing_reached_by_s]
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: S1, target: [hip_l, knee_l]}
  - {id: S2, target: knee_r, offset_deg: 15}
  - {id: S3, target: hip_l, rate_deg_per_s: 5}
  - {id: S4, mode: [spike, bitflip], target: knee_l, probability: 0.01}
  - {id: S5, mode: [open, dropout], target: knee_r}
  - {id: S6, mode: [saturated, zero, frozen], target: shoe_l, pad: heel}
  - {id: S7, target: shoe_r, offset_N: 80}
  - {id: S8, target: shoe_l}
  - {id: S9, mode: [bias, dropout], target: accel}
  - {id: A1, target: [hip_l, knee_l]}
  - {id: A2, target: [knee_r, ankle_r]}
  - {id: A3, target: knee_r}
  - {id: A3, target: knee_l, fraction: 0.5}
  - {id: A5, target: [hip_l, knee_l]}
  - {id: A6, target: knee_l}
  - {id: B1, target: knee_l, count: [2, 10]}
  - {id: B2, target: [hip_r, cmd_l, shoe_l, accel, estop]}
  - {id: B3, target: knee_l, delay_ms: 3}
  - {id: B4, mode: [duplicate, reorder], target: knee_r}
  - {id: B5, target: [ankle_l, cmd_r]}
  - {id: B6, target: knee_l, as: knee_r}
  - {id: B7, target: hip_r, dlc: 0}
  - {id: B8, target: knee_l}
  - {id: B9, target: ankle_r}
  - {id: B9, target: ankle_r, duration_s: 0.2}
  - {id: B10, target: cmd_l}
  - {id: P1, torque_fraction: 0.5, duration_s: 1.0}
  - {id: P2}
  - {id: P4, off_ms: 500}
  - {id: W1, force_N: 150, duration_s: 1.0}
  - {id: W2, target: knees, torque_Nm: [-30, 30], duration_s: 0.5}
  - {id: W3}
pairs:
  - [{id: A7, target: all, at_s: 0}, {id: B9, target: ankle_r}]
  - [{id: A7, target: all, at_s: 0}, {id: B9, target: ankle_r, duration_s: 0.2}]
  - [{id: S1, target: knee_l}, {id: B2, target: shoe_l}]
  - [{id: A3, target: knee_r}, {id: P1, torque_fraction: 0.5}]
  - [{id: S6, mode: zero, target: shoe_r}, {id: W1, force_N: 150}]
  - [{id: A1, target: hip_l}, {id: W3}]
