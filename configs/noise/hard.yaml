# Hard noise: every number of mild.yaml doubled (the friction and mass ranges' half-widths, the
# torque cap's loss, each sigma and each terrain bound). Format: docs/noise_levels.md.
schema_version: 1
kind: noise_level
name: hard
description: Friction x U(0.6, 1.4) per contact pair, masses x U(0.9, 1.1), 4 mrad servo noise, torque cap x U(0.8, 1.0), 4 mm / 1 deg / 2 mrad state estimates, boxes off by up to 6 mm.
friction_scale: [0.6, 1.4]          # each contact pair's coefficient x U(low, high), drawn once
mass_scale: [0.9, 1.1]              # body and each leg link, inertia with it
torque_cap_scale: [0.8, 1.0]        # each servo's torque cap (0.294 N m nominal)
servo_noise_rad: 0.004              # Gaussian std on every servo target sent
state_estimate:                     # Gaussian std of what the controller sees
  position_sigma_m: 0.004           # body position, per axis
  orientation_sigma_deg: 1.0        # roll, pitch and yaw, each
  joint_sigma_rad: 0.002            # each joint encoder
terrain_error:                      # each box of the robot's world against the planner's file
  max_height_offset_m: 0.006        # top face moved by U(-0.006, 0.006)
  max_position_offset_m: 0.006      # box moved along x and along y by U(-0.006, 0.006) each
