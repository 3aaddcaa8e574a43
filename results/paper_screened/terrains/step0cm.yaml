# quadclimb terrain (written by quadclimb.config.dump_terrain)
name: step0cm
description: A 0 cm step across the path, face at x = 0.1 m (generated).
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.12}
friction: 1.0
boxes: []
