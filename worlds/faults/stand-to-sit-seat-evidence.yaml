# The W5 rows of worlds/campaigns/phases.yaml: worlds/stand-to-sit.yaml with the firmware's
# seat evidence switched on (seat_evidence_required: the torques decay only once the seat
# carries him; docs/faults.md, W5), run 17 s (the seat found, then the 2 s decay).
# Stand-to-sit only: the trial patient starts standing in the suit in front of the chair,
# braced on the bars; after 3 s he lets go, pushes his COP back and is lowered onto it. The
# firmware starts in its standing phase (firmware setting start_standing, below).
# Format: docs/scenarios.md.
name: stand-to-sit-seat-evidence
description: starts standing, pushes his COP back, is lowered onto the 45 cm chair
duration_s: 17
seed: 3
wearer: {height_m: 1.60, mass_kg: 68}
chair: {present: true, height_m: 0.45}
start: {posture: standing}
patient:
  script:
    # standing braced on the bars, light hands, his trunk relaxed in the suit; after 3 s he
    # lets go and pushes his COP back gently (15 N at shoulder height: out of the reference
    # region; 40 N would tip him back over the heels the ankles cannot push him off)
    - {at_s: 0.0, action: unload, fraction: 0.10, duration_s: 0.5}
    - {at_s: 0.0, action: follow}
    - {at_s: 0.0, action: hold_bars}
    - {at_s: 3.0, action: release_bars}
    - {after_s: 0.0, action: push_cop_back, force_N: 15, duration_s: 0.5}
    - {on_phase: 3, action: follow}
    - {after_s: 0.0, action: push_cop_back, force_N: 0, duration_s: 0.3}
    # lowered: he braces on the bars against falling back, he does not lift himself
    - {after_s: 0.0, action: unload, fraction: 0.0, duration_s: 0.5}
    - {after_s: 0.0, action: hold_bars}
    # on the chair: he sits up himself while the suit's torques decay, and lets go of the bars
    - {on_phase: 4, action: lean_forward, angle_deg: 0, duration_s: 1.5}
    - {after_s: 0.0, action: release_bars}
firmware:
  # the suit fitted to this wearer: his segment figures, not the paper's Table 1
  params_file: ../firmware/trial-patient.yaml
  # switched on with him standing in the bars: the firmware starts in its standing phase
  overrides: {start_standing: true, seat_evidence_required: true}

pass:
  seated_at_end: true
  no_fall: true
  hoist_never_loaded: true
  joints_within_stops: true
  no_other_contact: true
  com_supported: true
