# quadclimb terrain (written by quadclimb.config.dump_terrain)
name: irregular_2_4
description: 'An irregular step: 2 cm on the right half, 4 cm on the left (generated).'
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.12}
friction: 1.0
boxes:
- name: right_2cm
  center: [0.25, -0.2, 0.01]
  size: [0.3, 0.4, 0.02]
  yaw_deg: 0.0
- name: left_4cm
  center: [0.25, 0.2, 0.02]
  size: [0.3, 0.4, 0.04]
  yaw_deg: 0.0
