# Every obstacle the paper reports (section V), climbed with the shipped artifacts (trained on
# the 2.6 cm step only). `make reproduce` runs it: quadclimb bench-suite --suite configs/suites/paper.yaml
schema_version: 1
kind: bench_suite
name: paper
description: steps of 0-6 cm, steps at +-10/20/30 deg, irregular steps, the four-height obstacle
obstacles:
  - {family: step, height_cm: [0, 1, 2, 3, 4, 5, 6], methods: [beam10]}
  - {family: angled_step, height_cm: 4, angle_deg: [-30, -20, -10, 10, 20, 30], methods: [beam10]}
  - {family: irregular_step, split_cm: [[6, 3], [3, 6], [4, 2], [2, 4]], methods: [beam10]}
  - {obstacle: four_heights, methods: [beam2]}
methods:
  - {name: beam10, planner: beam, width: 10, fallback_width: 30}   # width 30 only where 10 dead-ends
  - {name: beam2, planner: beam, width: 2}
replay_noise_seeds: 10
gifs: true
max_height: {low_cm: 6, high_cm: 10, tolerance_cm: 0.5, method: beam10}
