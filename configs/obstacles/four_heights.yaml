name: four_heights
description: Surfaces at four heights (paper Fig. 3d) - the ground, a 1.5 cm block ahead-left, a 3 cm block ahead-right, and a 4.5 cm block across the path behind them; the goal is on the highest.
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.27}                          # success: all four feet AND the CG on the 4.5 cm block
friction: 1.0
boxes:
  - name: left_1_5cm
    center: [0.175, 0.20, 0.0075]        # m: x 0.10..0.25, y 0..0.40
    size: [0.15, 0.40, 0.015]
    yaw_deg: 0.0
  - name: right_3cm
    center: [0.175, -0.20, 0.015]        # m: x 0.10..0.25, y -0.40..0
    size: [0.15, 0.40, 0.03]
    yaw_deg: 0.0
  - name: far_4_5cm
    center: [0.40, 0.0, 0.0225]          # m: x 0.25..0.55, y -0.40..0.40
    size: [0.30, 0.80, 0.045]
    yaw_deg: 0.0
