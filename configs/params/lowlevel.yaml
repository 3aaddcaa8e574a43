schema_version: 1
kind: lowlevel_params
provenance:
  command: quadclimb train-lowlevel --tasks configs/lowlevel/tasks.yaml --initial configs/params/lowlevel_initial.yaml
    --scenarios 5 --iterations 25 --coords 4 --workers 2 --backend local --seed 0 --out configs/params/lowlevel.yaml
    --pitch-weight 300.0 --surface-distance signed
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-16T08:13:55Z'
  configs:
    tasks: {path: configs/lowlevel/tasks.yaml, sha256: f15511d2f1c18cc5e749ef06ee53b5f07a1f9ae91b0682e867b6fd85880bcc41}
    initial_params: {path: configs/params/lowlevel_initial.yaml, sha256: 07e41b53ae285fbfd0ac369a06013dc1e83c0ee8b850f71ba97b189d288cb6f9}
  scenarios: 5
  workers: 2
  iterations: 25
  objective: -1.6397211446074422
  success_rate: 0.96875
  wall_s_this_invocation: 1696.1
  wall_s_total: 1695.9
  learning_curve: lowlevel.curve.csv
params: {rho1: 41.45453902685866, rho2: 0.34028465048490747, rho3: 100.00000000000004, rho4: 2114.0642691561393,
  rho5: 0.6, rho6: 149.99999999999997, rho7: 3566.5706822688226, rho8: 0.02, rho9: 100.00000000000004,
  rho10: 79.34533621050741, rho11: 90.0, rho12: 5999.999999999995, rho13: 30.000000000000004, rho14: 440.80742339170774,
  rho15: 0.02, rho16: 0.0033680000000000003, lambda1: 0.0035000000000000005, lambda2: 0.015, tau1: 0,
  tau2: 49}
pitch_weight: 300.0
surface_distance: signed
