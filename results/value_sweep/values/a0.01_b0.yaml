schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:44:39Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.01
beta: 0.0
gamma: 0.9
delta: -0.36042077402953887
weights: {cg_to_goal: 42.03630453861122, feet_to_goal_mean: 7.38190892521876, one_minus_cos_roll: 37.169853337870514,
  one_minus_cos_pitch: -378.3658122405555, one_minus_cos_yaw: -13.619054584418768, max_knee: -0.049273683682894406,
  roughness_lf: 4.02102864096093e-09, roughness_rf: 0.1603517381864276, roughness_lr: 0.08974953552130675,
  roughness_rr: -0.010639721727173377, curvature_lf: -3.6651733395420394e-10, curvature_rf: -0.007004759545050409,
  curvature_lr: -0.006775572419868121, curvature_rr: 0.0018521213048551884, foot_height_range: 30.100846311274008,
  support_area: 23.7129607740016, support_inradius: 62.46405319422394, dist_lf_rf: -32.045557882516036,
  dist_lf_lr: -17.77178533212265, dist_lf_rr: 37.359712185702335, dist_rf_lr: 46.0797256271033, dist_rf_rr: -11.41531236932413,
  dist_lr_rr: -30.603032046438795, next_lf: 0.2635663630175745, next_rf: -7.071113032842094e-09, next_lr: 5.873706172201114e-11,
  next_rr: 9.445584548562037e-09, bias: 0.04854883423155015}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 431, bellman_rmse: 0.7906280433915845}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.013286510999023449, standardize: true, objective: -0.5688725990760184, bellman_term: 11.251668653949697,
  ridge_term: 20.84518250464795, n_fixed_by_reward: 19}
