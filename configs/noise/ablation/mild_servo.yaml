# `mild` with only its servo-target noise (the noise ablation, `make noise-ablation`,
# scripts/noise_ablation.py); every other factor off. The state-estimate sigmas
# are 1e-9, not 0: any sigma above 0 keeps the leg odometry the controller runs on at every noisy
# level (with every sigma 0, as at `none`, it works from the raw readings instead).
# The draws of a seed are those of `mild` for the same factor (each factor has its own stream).
schema_version: 1
kind: noise_level
name: mild_servo
description: mild's servo-target noise alone.
friction_scale: [1.0, 1.0]
mass_scale: [1.0, 1.0]
torque_cap_scale: [1.0, 1.0]
servo_noise_rad: 0.002
state_estimate:
  position_sigma_m: 1.0e-9
  orientation_sigma_deg: 1.0e-9
  joint_sigma_rad: 1.0e-9
terrain_error:
  max_height_offset_m: 0.0
  max_position_offset_m: 0.0
