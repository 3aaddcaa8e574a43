# The robustness suite with the replans' stance limit (issue 12, session 26): the same obstacles,
# robust plans, worlds (seeds 1-10, mild and hard) and loop as configs/suites/robustness.yaml,
# except that a replan may not stretch the stance more than 1 cm past the longest stance of the
# plan it replaces (`ExecuteSettings.replan_stance_slack_m`, the `long_stance` screen). Closed
# loop only: the open-loop replays do not replan. Its cells (the plans) are copies of
# results/robustness/'s, kept as they stand, and only the runs are made; the obstacles and
# methods must stay robustness.yaml's (tests/test_suites.py checks it). Hard first: that is where
# the runs stuck behind a stretched stance are (session 25: 25 of its 28 runs out of moves).
# quadclimb bench-suite --suite configs/suites/robustness_stance.yaml --workers 2
schema_version: 1
kind: bench_suite
name: robustness_stance
description: the robustness suite's closed loop with the replans' stance limit (1 cm past the plan's longest), mild and hard, seeds 1-10
obstacles:
  - {family: step, height_cm: [2, 4, 6]}
  - {family: angled_step, height_cm: 4, angle_deg: [-20, 20]}
  - {family: irregular_step, split_cm: [[6, 3], [2, 4]]}
  - {family: four_heights, heights_cm: [[1.5, 3, 4.5]]}   # the shipped four_heights layout
methods:
  - {name: beam10, planner: beam, width: 10, fallback_width: 30}   # width 30 only where 10 dead-ends
  # robust10: the robust plans of robustness.yaml, whose comment says why each margin is there.
  - {name: robust10, planner: beam, width: 10, fallback_width: 30, clearance_m: 0.005, edge_clearance_m: 0.030,
     perturbed_worlds: 3, perturbed_noise: mild, slip_tolerance_m: 0.006}
replay_noise_seeds: 0
gifs: false
robustness:
  method: robust10
  noise: [hard, mild]
  seeds: 10
  modes: [closed_loop]
  execute: {replan_stance_slack_m: 0.01}
