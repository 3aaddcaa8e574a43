name: step4cm
description: A single 4 cm step across the path (paper Fig. 3). Face at x = 0.10 m, 2.5 cm ahead of the front feet.
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}   # body centre on the ground, nominal stance
goal: {x: 0.12}                          # success: all four feet AND the CG beyond x = 0.12 m
friction: 1.0
boxes:
  - name: step
    center: [0.25, 0.0, 0.02]   # m: face at x = 0.10, 0.30 deep, 0.80 wide
    size: [0.30, 0.80, 0.04]
    yaw_deg: 0.0
