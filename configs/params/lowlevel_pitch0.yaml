schema_version: 1
kind: lowlevel_params
provenance:
  command: quadclimb train-lowlevel --tasks configs/lowlevel/tasks.yaml --initial configs/params/lowlevel_initial.yaml
    --scenarios 5 --iterations 25 --coords 4 --workers 2 --backend local --seed 0 --out configs/params/lowlevel_pitch0.yaml
    --pitch-weight 0.0 --surface-distance signed
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-16T08:46:04Z'
  configs:
    tasks: {path: configs/lowlevel/tasks.yaml, sha256: f15511d2f1c18cc5e749ef06ee53b5f07a1f9ae91b0682e867b6fd85880bcc41}
    initial_params: {path: configs/params/lowlevel_initial.yaml, sha256: 07e41b53ae285fbfd0ac369a06013dc1e83c0ee8b850f71ba97b189d288cb6f9}
  scenarios: 5
  workers: 2
  iterations: 25
  objective: -1.1664343056953352
  success_rate: 0.9875
  wall_s_this_invocation: 1926.2
  wall_s_total: 1926.0
  learning_curve: lowlevel_pitch0.curve.csv
params: {rho1: 42.572026457797726, rho2: 0.4257202645779771, rho3: 100.00000000000004, rho4: 2431.7527379105595,
  rho5: 0.6, rho6: 170.14232524245375, rho7: 4745.536731905726, rho8: 0.0128, rho9: 91.742540941369, rho10: 90.0,
  rho11: 63.42192807468423, rho12: 4228.1285383122795, rho13: 33.60239625912792, rho14: 499.99999999999983,
  rho15: 0.032, rho16: 0.00660032, lambda1: 0.0035000000000000005, lambda2: 0.015, tau1: 0, tau2: 224}
pitch_weight: 0.0
surface_distance: signed
