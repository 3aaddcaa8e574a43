# Mild noise (DESIGN.md "Noise, and the world the robot meets"): a careful build of the robot,
# a tape-measured course, a camera array and an IMU. Format: docs/noise_levels.md.
schema_version: 1
kind: noise_level
name: mild
description: Friction x U(0.8, 1.2) per contact pair, masses x U(0.95, 1.05), 2 mrad servo noise, torque cap x U(0.9, 1.0), 2 mm / 0.5 deg / 1 mrad state estimates, boxes off by up to 3 mm.
friction_scale: [0.8, 1.2]          # each contact pair's coefficient x U(low, high), drawn once
mass_scale: [0.95, 1.05]            # body and each leg link, inertia with it
torque_cap_scale: [0.9, 1.0]        # each servo's torque cap (0.294 N m nominal)
servo_noise_rad: 0.002              # Gaussian std on every servo target sent
state_estimate:                     # Gaussian std of what the controller sees
  position_sigma_m: 0.002           # body position, per axis
  orientation_sigma_deg: 0.5        # roll, pitch and yaw, each
  joint_sigma_rad: 0.001            # each joint encoder
terrain_error:                      # each box of the robot's world against the planner's file
  max_height_offset_m: 0.003        # top face moved by U(-0.003, 0.003)
  max_position_offset_m: 0.003      # box moved along x and along y by U(-0.003, 0.003) each
