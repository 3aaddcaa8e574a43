name: flat
description: Flat ground, no boxes; success is walking the whole robot past x = 0.12 m.
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}   # body centre on the ground, nominal stance
goal: {x: 0.12}                          # success: all four feet AND the CG beyond x = 0.12 m
friction: 1.0
boxes: []
