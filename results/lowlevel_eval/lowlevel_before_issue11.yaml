schema_version: 1
kind: lowlevel_params
provenance:
  command: quadclimb train-lowlevel --tasks configs/lowlevel/tasks.yaml --initial configs/params/lowlevel_initial.yaml
    --scenarios 5 --iterations 25 --coords 4 --workers 2 --seed 0 --out configs/params/lowlevel.yaml --pitch-weight
    300.0
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-12T07:57:50Z'
  configs:
    tasks: {path: configs/lowlevel/tasks.yaml, sha256: 2ba93a74db3304847680c23c57bacee363a09d1ef6554e0d1c71b68cf259b99f}
    initial_params: {path: configs/params/lowlevel_initial.yaml, sha256: 07e41b53ae285fbfd0ac369a06013dc1e83c0ee8b850f71ba97b189d288cb6f9}
  scenarios: 5
  workers: 2
  iterations: 25
  objective: -3.431479685655455
  success_rate: 0.8962962962962963
  wall_s_this_invocation: 2021.0
  wall_s_total: 2020.7
  learning_curve: lowlevel.curve.csv
params: {rho1: 32.35593226299358, rho2: 0.3, rho3: 113.42821682830258, rho4: 2999.9999999999977, rho5: 1.028575027824105,
  rho6: 156.96067465935351, rho7: 2768.220073519374, rho8: 0.02, rho9: 75.43038560838977, rho10: 127.7160793733931,
  rho11: 90.0, rho12: 2501.1721180710488, rho13: 71.96625881901298, rho14: 513.7948690885239, rho15: 0.02,
  rho16: 0.0342992, lambda1: 0.0035000000000000005, lambda2: 0.015, tau1: 11, tau2: 90}
pitch_weight: 300.0
