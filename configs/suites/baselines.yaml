# The paper's RRT comparison (section V): an RRT over the robot's state space that extends with
# the simulator (the same footstep MDP and low-level controller), given 10x the beam planner's
# wall time on the same obstacle.
schema_version: 1
kind: bench_suite
name: baselines
description: RRT with 10x the beam planner's time
obstacles:
  - {obstacle: step4cm, methods: [beam10, rrt_vs_beam10]}
  - {obstacle: four_heights, methods: [beam2, rrt_vs_beam2]}
  - {obstacle: irregular_6_3, methods: [beam10, rrt_vs_beam10]}
methods:
  - {name: beam10, planner: beam, width: 10}
  - {name: beam2, planner: beam, width: 2}
  - {name: rrt_vs_beam10, planner: rrt, budget: {factor: 10, of: beam10}}
  - {name: rrt_vs_beam2, planner: rrt, budget: {factor: 10, of: beam2}}
replay_noise_seeds: 10
