# quadclimb terrain (written by quadclimb.config.dump_terrain)
name: four_heights_2_3_5_5
description: 'Four heights: ground, 2 cm ahead-left, 3.5 cm ahead-right, 5 cm behind them (generated).'
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.27}
friction: 1.0
boxes:
- name: left_2cm
  center: [0.175, 0.2, 0.01]
  size: [0.15, 0.4, 0.02]
  yaw_deg: 0.0
- name: right_3_5cm
  center: [0.175, -0.2, 0.0175]
  size: [0.15, 0.4, 0.035]
  yaw_deg: 0.0
- name: far_5cm
  center: [0.4, 0.0, 0.025]
  size: [0.3, 0.8, 0.05]
  yaw_deg: 0.0
