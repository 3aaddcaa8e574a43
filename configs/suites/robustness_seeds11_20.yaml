# The robustness suite's worlds beyond its own seeds (issue 12): the same obstacles and robust
# plans as configs/suites/robustness.yaml, at `mild`, seeds 11-20, so that its closed-loop rate
# at `mild` (seeds 1-10) can be told from one draw of ten worlds per obstacle. Its cells (the
# plans) are copies of results/robustness/'s, made there: copied, they are kept here as they
# stand (the same terrain, method and artifacts), and only the runs are made.
# quadclimb bench-suite --suite configs/suites/robustness_seeds11_20.yaml --workers 2
schema_version: 1
kind: bench_suite
name: robustness_seeds11_20
description: seeds 11-20 at mild of the robustness suite; steps of 2, 4, 6 cm, 4 cm steps at -20 and +20 deg, irregular 6/3 and 2/4, four heights; open vs closed loop at mild and hard
obstacles:
  - {family: step, height_cm: [2, 4, 6]}
  - {family: angled_step, height_cm: 4, angle_deg: [-20, 20]}
  - {family: irregular_step, split_cm: [[6, 3], [2, 4]]}
  - {family: four_heights, heights_cm: [[1.5, 3, 4.5]]}   # the shipped four_heights layout
methods:
  - {name: beam10, planner: beam, width: 10, fallback_width: 30}   # width 30 only where 10 dead-ends
  # Robust plans (issue 12): legs and body kept 5 mm from the terrain in every planned move, and
  # footholds 30 mm from a box's rim: the foot's 8 mm radius, mild's 3 mm box error, the 5-9 mm
  # (median-p90) a closed-loop foot lands from its target, and the 10-15 mm a support foot slides
  # while another steps up. With 12 mm a foot landing short sat on the rim, slid off it over the
  # next moves and a rear tibia met the box (session 12); with 20 mm the right rear foot, planted
  # 20-22 mm past the rim of the 4 and 6 cm steps, slid back while the left rear stepped up and its
  # tibia met the rim (6 of the 13 falls at mild; session 18).
  # Every planned move must also succeed in 3 perturbed copies of the planner's world (friction,
  # masses, torque caps and servo noise drawn from `mild`; session 14): a move that
  # only just stays under the slip limit without noise is a coin toss with it. The four-heights
  # plan made so climbed 8 of 10 closed-loop runs at mild, against 3 of 10 (ad-hoc sweep).
  # A planned move keeps every support foot within 6 mm of where it started (10 mm by default;
  # the loop's slip monitor stops a move at 15): moves planned at 7-10 mm ended in a support slip
  # in 10% of the closed-loop runs that made them at mild, those under 4 mm in 1%; replanned so,
  # the -20 deg step climbed 10 of 10 closed loop at mild (3 with 10 mm) and the irregular 2/4 step
  # 9 of 10 (5). Where no plan keeps 6 mm (the 4 cm step), the planner searches again at 10 mm
  # (session 19); where none keeps the perturbed worlds either, without them at 6 mm, then at 10
  # (session 22; before, at 10 mm at once, which lost the -20 deg step's 6 mm plan). At hard the
  # same two plans climbed 0 of 16 closed loop, their replans (which search with 6 mm too) mostly
  # out of moves: docs/robustness_history.md, "A slip tolerance for planned moves".
  # The closed loop's replans search with the same margins (the plan file's settings), but
  # judge each move by one noise-free simulation (`ExecuteSettings.replan_perturbed_worlds`).
  - {name: robust10, planner: beam, width: 10, fallback_width: 30, clearance_m: 0.005, edge_clearance_m: 0.030,
     perturbed_worlds: 3, perturbed_noise: mild, slip_tolerance_m: 0.006}
replay_noise_seeds: 0   # the noisy open-loop replays are the robustness runs' open_loop mode
gifs: false
robustness:
  method: robust10
  noise: [mild]
  seeds: [11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
  modes: [open_loop, closed_loop]
