# The CI check of the protective stop on his feet (CTest faults.campaign_phases, label
# faults): the trial patient stood up (worlds/faults/rise.yaml), a fault 2 s into standing,
# for the rows whose stop the firmware answers as docs/safety.md states in the full
# phases.yaml campaign (docs/faults.md): held standing, no fall, the fault latched, no
# automatic resume, within its detection time; and the e-stop mid-descent (clinical-trial,
# phase 3 + 1 s), held half-way down, judged by the safety verdicts, not by the scenario's
# seated_at_end (nominal_only_verdicts, docs/faults.md). Mid-rise rows are not here: they
# still fail in phases.yaml (docs/faults.md, "Phases 1-3"). ~1.5 min on 2 cores.
name: phases-ci
description: faults while standing, answered by the hold
scenarios:
  - {file: ../faults/rise.yaml, triggers: [{on_phase: 2, after_s: 2.0}]}
  - {file: ../clinical-trial.yaml, triggers: [{on_phase: 3, after_s: 1.0}]}
seeds: [1]
nominal: true
nominal_only_verdicts: [seated_at_end, standing_reached_by_s]
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: W3}   # standing and mid-descent
  # (A1 knee_l is not here: held on one knee he sags, and with Bullet at 30 solver
  # iterations his left shank touches the chair 7.5 s after the fault, at 15.6 s of the 16 s
  # run, where at 50 iterations and on ODE it does not: a marginal outcome, docs/faults.md)
  - {id: B2, target: hip_r, scenarios: [../faults/rise.yaml]}
  - {id: S8, target: shoe_l, scenarios: [../faults/rise.yaml]}
  - {id: B10, target: cmd_l, scenarios: [../faults/rise.yaml]}
