# Default tolerances of `halemu compare` (docs/engines.md, "Tolerances"): how far two physics
# engines' runs of one scenario may be apart and still count as the same result. Every key is
# required here; a scenario's `compare: {tolerances: ...}` and `--tolerances FILE` override
# single entries in the same format. Degrees in this file, radians in comparison.json.
#
# A difference is also accepted below the floor: floor_factor x (bullet's + ode's own
# dt vs dt/2 difference), the error each engine makes by stepping at all (Richardson: an
# engine's distance to the continuous solution is ~2 |x(h) - x(h/2)|). What the numbers rest
# on, per quantity, is in docs/engines.md.
floor_factor: 2
# event mean times may differ by this many standard errors of the difference of the means,
# over and above events.time_s (contact sequences are chaotic: compare distributions)
spread_sigmas: 2
events:
  time_s: 0.10          # a phase change, seat-off, seat contact: half a reaction time
signals:
  # rms: over the whole run; max: the worst instant
  joint_angle_deg: {rms: 1.0, max: 3.0}    # goniometer-grade agreement
  torque_Nm:       {rms: 2.0, max: 10.0}   # 3 % / 15 % of the 60-70 N m hip and knee rating
  cop_m:           {rms: 0.010, max: 0.030}  # 1 / 3 cm of a 0.23 m heel-toe pad span
  pad_force_N:     {rms: 15.0, max: 80.0}  # ~2 % / 10 % of body weight (823 N) per pad
  seat_force_N:    {rms: 15.0, max: 80.0}  # the same on the seat
  trunk_angle_deg: {rms: 1.0, max: 3.0}
  com_m:           {rms: 0.005, max: 0.015}
