schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:28:08Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.0001
beta: 0.0
gamma: 0.9
delta: -0.010180070598625331
weights: {cg_to_goal: 110.46711901045613, feet_to_goal_mean: 6.5195633015333865, one_minus_cos_roll: 2.4056336224651003,
  one_minus_cos_pitch: -38.19437496879471, one_minus_cos_yaw: 13.264558001946208, max_knee: 0.2419145420788156,
  roughness_lf: 0.38516339854632, roughness_rf: 0.21904640388635058, roughness_lr: -0.10938486441068386,
  roughness_rr: 0.024816945866414336, curvature_lf: -0.014543745057754116, curvature_rf: -0.0011013940532356079,
  curvature_lr: -0.007854329219248005, curvature_rr: -0.0014552294338618303, foot_height_range: 2.7633314533026985,
  support_area: -347.0284054487779, support_inradius: 319.7570704845047, dist_lf_rf: -17.434255876488535,
  dist_lf_lr: -7.255030047278136, dist_lf_rr: 0.4979658156534008, dist_rf_lr: 5.374857686501718, dist_rf_rr: -5.696335853691096,
  dist_lr_rr: 3.0885849957229325, next_lf: 8.361694621337854, next_rf: -1.0491323912667846e-08, next_lr: -2.4638523904012794e-09,
  next_rr: 6.682640893415347, bias: 2.8685388946965613}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 455, bellman_rmse: 5.510814267064722}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.048469460001797415, standardize: true, objective: -0.025467130991655033, bellman_term: 546.6433299495133,
  ridge_term: 152.870603930297, n_fixed_by_reward: 19}
