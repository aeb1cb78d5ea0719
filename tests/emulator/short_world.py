# SPDX-License-Identifier: MIT
"""The 0.3 s seated world the process-level Python tests run against the stand-in controller
(run_fake_controller): cli_output_check.py, view_folders_check.py. scenario(name) is its
YAML text with the scenario named `name`."""


def scenario(name):
    return f"""name: {name}
duration_s: 0.3
seed: 5
start: {{posture: seated, settle_s: 0.1}}
patient:
  script:
    - {{at_s: 0.05, action: lean_forward, angle_deg: 10, duration_s: 0.2}}
pass: {{no_fall: true, joints_within_stops: true}}
"""
