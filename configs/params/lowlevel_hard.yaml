schema_version: 1
kind: lowlevel_params
provenance:
  command: quadclimb train-lowlevel --tasks configs/lowlevel/tasks.yaml --initial configs/params/lowlevel.yaml
    --scenarios 8 --iterations 20 --coords 4 --workers 2 --backend local --seed 0 --out configs/params/lowlevel_hard.yaml
    --scenario-noise hard --quiet
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-22T00:28:22Z'
  blas_kernels: openblas:SkylakeX
  configs:
    tasks: {path: configs/lowlevel/tasks.yaml, sha256: f15511d2f1c18cc5e749ef06ee53b5f07a1f9ae91b0682e867b6fd85880bcc41}
    initial_params: {path: configs/params/lowlevel.yaml, sha256: 98baf7354a6f5fad5f5f8376b5ef5279cf79463ff0f34a1961aced474123f9ca}
    scenario_noise: {path: configs/noise/hard.yaml, sha256: 56146327724ac1be5527fabe304fdb4a5780cb912a2352954ab166a32f5c5efd}
  scenarios: 8
  workers: 2
  iterations: 20
  objective: -4.469480493678508
  success_rate: 0.83984375
  wall_s_this_invocation: 2229.5
  wall_s_total: 2229.3
  learning_curve: lowlevel_hard.curve.csv
params: {rho1: 41.45453902685866, rho2: 0.34028465048490747, rho3: 100.00000000000004, rho4: 2114.0642691561393,
  rho5: 0.6, rho6: 105.70321345780702, rho7: 3566.5706822688226, rho8: 0.0128, rho9: 100.00000000000004,
  rho10: 79.34533621050741, rho11: 90.0, rho12: 5999.999999999995, rho13: 30.000000000000004, rho14: 499.99999999999983,
  rho15: 0.02093312, rho16: 0.0033680000000000003, lambda1: 0.0035000000000000005, lambda2: 0.015, tau1: 0,
  tau2: 51}
pitch_weight: 300.0
surface_distance: signed
