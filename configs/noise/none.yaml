# No noise: the robot's world is the planner's (a closed-loop run at this level should make the
# same footsteps as the plan). Format: docs/noise_levels.md.
schema_version: 1
kind: noise_level
name: none
description: The planner's own world; every factor nominal, every sigma zero.
friction_scale: [1.0, 1.0]
mass_scale: [1.0, 1.0]
torque_cap_scale: [1.0, 1.0]
servo_noise_rad: 0.0
state_estimate:
  position_sigma_m: 0.0
  orientation_sigma_deg: 0.0
  joint_sigma_rad: 0.0
terrain_error:
  max_height_offset_m: 0.0
  max_position_offset_m: 0.0
