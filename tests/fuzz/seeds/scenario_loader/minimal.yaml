name: seed
duration_s: 1
start: {posture: seated, settle_s: 0.2}
patient:
  script:
    - {at_s: 0.5, action: lean_forward, angle_deg: 20, duration_s: 0.3}
    - {on_phase: 1, action: follow}
firmware: {overrides: {start_hip_rad: 1.9}}
pass: {no_fall: true}
