# `mild` with only its state-estimate noise (the noise ablation, `make noise-ablation`,
# scripts/noise_ablation.py); every other factor off.
# The draws of a seed are those of `mild` for the same factor (each factor has its own stream).
schema_version: 1
kind: noise_level
name: mild_estimate
description: mild's state-estimate noise alone.
friction_scale: [1.0, 1.0]
mass_scale: [1.0, 1.0]
torque_cap_scale: [1.0, 1.0]
servo_noise_rad: 0.0
state_estimate:
  position_sigma_m: 0.002
  orientation_sigma_deg: 0.5
  joint_sigma_rad: 0.001
terrain_error:
  max_height_offset_m: 0.0
  max_position_offset_m: 0.0
