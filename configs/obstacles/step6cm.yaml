name: step6cm
description: A single 6 cm step across the path, the tallest the paper reports (0-6 cm). Face at x = 0.10 m, 2.5 cm ahead of the front feet.
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}   # body centre on the ground, nominal stance
goal: {x: 0.12}                          # success: all four feet AND the CG beyond x = 0.12 m
friction: 1.0
boxes:
  - name: step
    center: [0.25, 0.0, 0.03]   # m: face at x = 0.10, 0.30 deep, 0.80 wide
    size: [0.30, 0.80, 0.06]
    yaw_deg: 0.0
