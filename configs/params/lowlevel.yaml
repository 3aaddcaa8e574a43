schema_version: 1
kind: lowlevel_params
provenance:
  command: quadclimb train-lowlevel --tasks configs/lowlevel/tasks.yaml --initial configs/params/lowlevel_initial.yaml
    --scenarios 5 --iterations 25 --coords 4 --workers 2 --seed 0 --out configs/params/lowlevel.yaml --pitch-weight
    300.0
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-12T06:16:03Z'
  configs:
    tasks: {path: configs/lowlevel/tasks.yaml, sha256: d28300427e89b064ef81f10a0d787d2bf546fdd655eeb214c2130e4fa7ce92be}
    initial_params: {path: configs/params/lowlevel_initial.yaml, sha256: 07e41b53ae285fbfd0ac369a06013dc1e83c0ee8b850f71ba97b189d288cb6f9}
  scenarios: 5
  workers: 2
  iterations: 25
  objective: -2.9047357867794745
  success_rate: 0.9307692307692308
  wall_s_this_invocation: 868.0
  wall_s_total: 867.8
  learning_curve: lowlevel.curve.csv
params: {rho1: 30.000000000000004, rho2: 0.3, rho3: 100.00000000000004, rho4: 2999.9999999999977, rho5: 0.6,
  rho6: 149.99999999999997, rho7: 3100.6275947623426, rho8: 0.02216, rho9: 100.00000000000004, rho10: 90.0,
  rho11: 90.0, rho12: 5999.999999999995, rho13: 45.569442973331064, rho14: 463.5935035985948, rho15: 0.02093312,
  rho16: 0.0223328, lambda1: 0.005300000000000001, lambda2: 0.015, tau1: 6, tau2: 255}
pitch_weight: 300.0
