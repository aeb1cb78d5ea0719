# Partial torque loss (issue 21; docs/safety.md, bit 25): the right knee, or the left hip,
# delivering half its command (A3 fraction 0.5: its torque and its current both halved)
# from the same trigger times as link-resume.yaml. Until session 9 half a knee from seat-off
# went unseen for 23 s (bit 6 judges the difference against 30 % of the rating, 18 N m:
# a command under 36 N m hides half of it); bit 25 judges it against the command itself.
# Session 11 adds 30 % and 80 % and the loss past the current sensor (the motion's channel):
# 60 runs, ~6 min on 2 cores. Run: halemu campaign worlds/campaigns/partial-torque.yaml --jobs 2
name: partial-torque
description: a knee or a hip at half torque through the transfer
scenarios:
  - file: ../faults/rise.yaml
    triggers:
      [{on_phase: 1, after_s: 0.0}, {on_phase: 1, after_s: 0.6}, {on_phase: 1, after_s: 1.4},
       {on_phase: 2, after_s: 2.0}]
  - file: ../clinical-trial.yaml
    triggers: [{on_phase: 3, after_s: 1.0}, {on_phase: 3, after_s: 6.0}]
seeds: [1]
nominal: false
# the reaction's end state is judged, not the trial's own end (held half-way, he is not seated)
nominal_only_verdicts: [seated_at_end, standing_reached_by_s]
run_args: [--max-deadline-misses, "1000", --answer-timeout-ms, "20000",
           --firmware-arg=--sync-timeout-ms=20000, --firmware-arg=--watchdog-ms=20000,
           --stop-grace-ms, "20000"]  # the wall-clock allowances of a shared machine
faults:
  - {id: A3, target: [knee_r, hip_l], fraction: 0.5}
  # (session 11) the current's channel at 30 % and 80 % (80 %: inside the tolerance, no bit)
  - {id: A3, target: [knee_r, hip_l], fraction: [0.3, 0.8]}
  # (session 11) the torque lost past the current sensor (a slipping transmission): the
  # current reads the command, only the achieved motion shows it (hips and ankles)
  - {id: A3, target: [hip_l, ankle_r], fraction: [0.3, 0.5], current: commanded}
