# The paper's RRT comparison (section V): an RRT over the robot's state space that extends with
# the simulator, given 10x the beam planner's wall time on the same obstacle.
schema_version: 1
kind: bench_suite
name: baselines
description: RRT with 10x the beam planner's time
obstacles:
  - {obstacle: step4cm}
methods:
  - {name: beam10, planner: beam, width: 10}
  - {name: rrt, planner: rrt, budget: {factor: 10, of: beam10}}
replay_noise_seeds: 10
