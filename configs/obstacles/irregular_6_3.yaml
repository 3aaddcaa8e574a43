name: irregular_6_3
description: An irregular step (paper Fig. 4), 6 cm high on the right half (y < 0) and 3 cm high on the left half (y > 0); face at x = 0.10 m.
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.12}                          # success: all four feet AND the CG beyond x = 0.12 m
friction: 1.0
boxes:
  - name: right_6cm
    center: [0.25, -0.20, 0.03]          # m: x 0.10..0.40, y -0.40..0
    size: [0.30, 0.40, 0.06]
    yaw_deg: 0.0
  - name: left_3cm
    center: [0.25, 0.20, 0.015]          # m: x 0.10..0.40, y 0..0.40
    size: [0.30, 0.40, 0.03]
    yaw_deg: 0.0
