control_period_us: 4000
unit_timeout_us: 8000
torque_limit_Nm: [70, 60, 40, 70, 60, 40]
load_share_rule: half
airbag_check: false
