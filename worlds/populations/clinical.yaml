# The adults a clinic would put in this suit (docs/patient.md, "A population"): the wearers
# sampled by `halemu population worlds/populations/clinical.yaml --n N`. Each parameter is a
# fixed value, uniform: [min, max], or normal: [mean, sd] with bounds: [min, max].
# Sources:
# - Stature: HAL sizes cover ~150-185 cm; ReWalk 160-188 cm, Ekso 157-188 cm, Indego
#   155-191 cm (device labels). ReWalk trainees averaged 176 cm.
# - Mass: exoskeleton limits ReWalk/Ekso <= 100 kg; BMI in SCI spreads widely (SCIMS,
#   n = 2346: ~7 % under 18.5, ~21 % over 30): normal 25.5 +- 5, bounded 18..34.
# - Chair height as a fraction of the lower-leg length: the trial's 100 %; a chair 20 % off
#   degrades the rise (spec/wearer-and-physics.md): 0.90..1.10.
# - Seat position along the floor (+ forward): the trial's edge -0.08 m, +-3 cm placement.
# - Feet position: the seated knee angle the therapist sets, 85..95 deg (the trial's 90).
# - Arm strength: no source gives paraplegics' bar forces (spec/patient.md): x 0.6..1.4 of
#   the model's 150 N pull/push, 300 N up per arm.
# - Delays: Peterka 2002 / Pasma 2017 (lumped 0.1-0.18 s); visual ~0.2-0.3 s with the display.
# - Passive legs: SCI knees stiffer and more damped than controls (Amankwah 2004): damping
#   x 0.7..2; end stops 200..600 N m/rad.
# - Spasticity: 0-1 random extensor bursts per minute, up to 20-40 N m at the knee.
name: clinical
description: adults with a complete thoracic SCI fitted to the suit, on the intention trial
scenario: ../intent/clinical-trial.yaml
mass_kg: [45, 100]
parameters:
  height_m: {uniform: [1.50, 1.88]}
  bmi: {normal: [25.5, 5.0], bounds: [18.0, 34.0]}
  arm_strength: {uniform: [0.6, 1.4]}
  proprioceptive_delay_s: {uniform: [0.08, 0.15]}
  vestibular_delay_s: {uniform: [0.10, 0.20]}
  visual_delay_s: {uniform: [0.20, 0.35]}
  reaction_time_s: {uniform: [0.15, 0.30]}
  noise_scale: {uniform: [0.5, 2.0]}
  feet_belief_sd_m: {uniform: [0.01, 0.05]}
  seat_offset_m: {uniform: [-0.03, 0.03]}
  knee_deg: {uniform: [85, 95]}
  chair_height_fraction: {uniform: [0.90, 1.10]}
  passive_damping_scale: {uniform: [0.7, 2.0]}
  stop_stiffness_Nm_per_rad: {uniform: [200, 600]}
  spasm_rate_per_min: {uniform: [0.0, 1.0]}
  spasm_torque_max_Nm: {uniform: [20, 40]}
