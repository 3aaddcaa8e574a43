schema_version: 1
kind: lowlevel_params
provenance: {command: experiment, package_version: 0.1.0}
params: {rho1: 30.0, rho2: 0.3, rho3: 100.0, rho4: 3000.0, rho5: 0.6, rho6: 150.0, rho7: 4400.0, rho8: 0.02,
  rho9: 100.0, rho10: 90.0, rho11: 90.0, rho12: 6000.0, rho13: 30.0, rho14: 500.0, rho15: 0.02, rho16: 0.02,
  lambda1: 0.008, lambda2: 0.015, tau1: 10, tau2: 300}
pitch_weight: 300.0
