# quadclimb terrain (written by quadclimb.config.dump_terrain)
name: step4cm
description: A 4 cm step across the path, face at x = 0.1 m (generated).
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.12}
friction: 1.0
boxes:
- name: step
  center: [0.25, 0.0, 0.02]
  size: [0.3, 0.8, 0.04]
  yaw_deg: 0.0
