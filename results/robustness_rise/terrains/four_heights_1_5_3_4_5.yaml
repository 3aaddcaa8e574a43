# quadclimb terrain (written by quadclimb.config.dump_terrain)
name: four_heights_1_5_3_4_5
description: 'Four heights: ground, 1.5 cm ahead-left, 3 cm ahead-right, 4.5 cm behind them (generated).'
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.27}
friction: 1.0
boxes:
- name: left_1_5cm
  center: [0.175, 0.2, 0.0075]
  size: [0.15, 0.4, 0.015]
  yaw_deg: 0.0
- name: right_3cm
  center: [0.175, -0.2, 0.015]
  size: [0.15, 0.4, 0.03]
  yaw_deg: 0.0
- name: far_4_5cm
  center: [0.4, 0.0, 0.0225]
  size: [0.3, 0.8, 0.045]
  yaw_deg: 0.0
