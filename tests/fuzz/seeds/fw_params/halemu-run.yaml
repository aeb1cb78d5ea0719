# firmware configuration written by halemu run from worlds/clinical-trial.yaml (firmware.params_file + firmware.overrides)
control_period_us: 1000
