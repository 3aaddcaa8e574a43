schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:36:07Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.001
beta: 0.0
gamma: 0.9
delta: -0.027632645505053854
weights: {cg_to_goal: 100.06008643446269, feet_to_goal_mean: -2.6711647617100844, one_minus_cos_roll: 25.46014430889031,
  one_minus_cos_pitch: 106.29218595268384, one_minus_cos_yaw: 11.108276962927565, max_knee: 0.03858535145850031,
  roughness_lf: 0.288969099847805, roughness_rf: 0.06690910973696378, roughness_lr: -0.06770728208591939,
  roughness_rr: 1.3003246708688313e-05, curvature_lf: -0.009743435897346152, curvature_rf: -0.0004860479349390707,
  curvature_lr: -0.0052594954315947975, curvature_rr: -0.0006294915322850546, foot_height_range: 11.757187202978926,
  support_area: -384.780173615692, support_inradius: 290.0051618763232, dist_lf_rf: -28.470411457608268,
  dist_lf_lr: -12.455282264227954, dist_lf_rr: 27.314127492140205, dist_rf_lr: 27.473268459093976, dist_rf_rr: -11.360489206792813,
  dist_lr_rr: -6.566552051094789, next_lf: 2.9615460632560944, next_rf: -5.694236390954658e-08, next_lr: 8.089552317374001e-10,
  next_rr: 0.8173798581620779, bias: 0.7079874642142792}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 453, bellman_rmse: 2.5294169934535438}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.03668893199937884, standardize: true, objective: -0.13260390379651213, bellman_term: 115.16310588188816,
  ridge_term: 104.97125829145828, n_fixed_by_reward: 19}
