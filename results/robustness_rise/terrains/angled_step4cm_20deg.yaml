# quadclimb terrain (written by quadclimb.config.dump_terrain)
name: angled_step4cm_20deg
description: A 4 cm step yawed 20 deg; face through (x = 0.1, y = 0) (generated).
start: {x: -0.05, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.18}
friction: 1.0
boxes:
- name: step
  center: [0.287939, 0.068404, 0.02]
  size: [0.4, 0.8, 0.04]
  yaw_deg: 20.0
