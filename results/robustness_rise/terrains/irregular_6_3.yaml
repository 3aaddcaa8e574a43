# quadclimb terrain (written by quadclimb.config.dump_terrain)
name: irregular_6_3
description: 'An irregular step: 6 cm on the right half, 3 cm on the left (generated).'
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.12}
friction: 1.0
boxes:
- name: right_6cm
  center: [0.25, -0.2, 0.03]
  size: [0.3, 0.4, 0.06]
  yaw_deg: 0.0
- name: left_3cm
  center: [0.25, 0.2, 0.015]
  size: [0.3, 0.4, 0.03]
  yaw_deg: 0.0
