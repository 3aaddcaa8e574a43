# The robustness suite with the replans' rise clearance (issue 12, session 27): the same
# obstacles, robust plans and loop as configs/suites/robustness.yaml, on seeds 1-20 of `hard` and
# `mild`, except that a replan's foothold keeps 20 mm from the foot of a riser instead of the
# plan's 30 mm (`ExecuteSettings.replan_rise_clearance_m`; on top of a box the 30 mm from its rim
# still hold). Closed loop only: an open-loop replay does not replan. It measures that setting,
# which stays opt-in until it has all 320 worlds: compare its runs with those of
# results/robustness/ (seeds 1-10) and results/robustness_seeds11_20/ (seeds 11-20), the same
# worlds without it. Its cells (the plans) are copies of results/robustness/'s, kept as they
# stand, and only the runs are made; the obstacles and methods must stay robustness.yaml's
# (tests/test_suites.py checks it). Its committed runs are session 30's loop (the partner
# back-step and the map corrected by touch included; remade then, 2 workers, an AMD EPYC Zen 5).
# Finished runs are kept, so the same command continues it:
# quadclimb bench-suite --suite configs/suites/robustness_rise.yaml --workers 2
schema_version: 1
kind: bench_suite
name: robustness_rise
description: the robustness suite's closed loop with the replans' rise clearance (20 mm from the foot of a riser), hard and mild, seeds 1-20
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
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
  modes: [closed_loop]
  execute: {replan_rise_clearance_m: 0.02}
