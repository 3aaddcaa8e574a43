# The robustness suite's worlds beyond its own seeds (issue 12): the same obstacles and robust
# plans as configs/suites/robustness.yaml, at `mild` and `hard` (from session 26), seeds 11-20,
# so that its closed-loop rates (seeds 1-10) can be told from one draw of ten worlds per
# obstacle. Its cells (the plans) are copies of results/robustness/'s, made there: copied, they
# are kept here as they stand (the same terrain, method and artifacts), and only the runs are
# made. The obstacles and methods must stay robustness.yaml's (tests/test_suites.py checks it).
# quadclimb bench-suite --suite configs/suites/robustness_seeds11_20.yaml --workers 2
schema_version: 1
kind: bench_suite
name: robustness_seeds11_20
description: the robustness suite at mild and hard on seeds 11-20; steps of 2, 4, 6 cm, 4 cm steps at -20 and +20 deg, irregular 6/3 and 2/4, four heights; open vs closed loop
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
replay_noise_seeds: 0   # the noisy open-loop replays are the robustness runs' open_loop mode
gifs: false
robustness:
  method: robust10
  noise: [mild, hard]
  seeds: [11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
  modes: [open_loop, closed_loop]
