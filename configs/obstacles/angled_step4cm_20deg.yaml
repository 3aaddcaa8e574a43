name: angled_step4cm_20deg
description: A 4 cm step yawed 20 deg; its face crosses y = 0 at x = 0.10 m and runs from x = 0.052 (left feet, y = +0.132) to x = 0.148 (right feet, y = -0.132). The robot starts 5 cm back so its left front foot is 2.7 cm from the face.
start: {x: -0.05, y: 0.0, yaw_deg: 0.0}  # back from x = 0: at x = 0 the LF foot (0.075, 0.132) would be on the step
goal: {x: 0.18}                          # beyond the face for every |y| <= 0.219 m, so all feet past it stand on the step
friction: 1.0
boxes:
  - name: step
    center: [0.287939, 0.068404, 0.02]   # m: (0.10, 0) + Rz(20 deg) (0.20, 0): near face through (0.10, 0)
    size: [0.40, 0.80, 0.04]             # 0.40 deep so the whole robot fits on top past the goal
    yaw_deg: 20.0
