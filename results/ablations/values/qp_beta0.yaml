schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method qp --alpha 0.001 --beta
    0 --gamma 0.9 --out results/ablations/values/qp_beta0.yaml
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-16T09:21:28Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.001
beta: 0.0
gamma: 0.9
delta: -0.02763264550505423
weights: {cg_to_goal: 100.06008643446265, feet_to_goal_mean: -2.6711647617101035, one_minus_cos_roll: 25.460144308890424,
  one_minus_cos_pitch: 106.29218595268378, one_minus_cos_yaw: 11.108276962927205, max_knee: 0.038585351458508645,
  roughness_lf: 0.28896909984781716, roughness_rf: 0.06690910973691586, roughness_lr: -0.06770728208607213,
  roughness_rr: 1.3003247258569141e-05, curvature_lf: -0.009743435897346235, curvature_rf: -0.00048604793494225646,
  curvature_lr: -0.005259495431595794, curvature_rr: -0.0006294915322855307, foot_height_range: 11.757187202978876,
  support_area: -384.78017361568885, support_inradius: 290.0051618763213, dist_lf_rf: -28.47041145760809,
  dist_lf_lr: -12.455282264227883, dist_lf_rr: 27.31412749214009, dist_rf_lr: 27.47326845909381, dist_rf_rr: -11.360489206792781,
  dist_lr_rr: -6.56655205109477, next_lf: 2.9615460632561326, next_rf: -5.6942371638450816e-08, next_lr: 8.089377478726517e-10,
  next_rr: 0.8173798581620916, bias: 0.707987464214283}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 453, bellman_rmse: 2.5294169934535624}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.03182479899987811, standardize: true, objective: -0.13260390379651232, bellman_term: 115.16310588188993,
  ridge_term: 104.97125829145808, n_fixed_by_reward: 19}
