schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:42:34Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.001
beta: 10.0
gamma: 0.9
delta: -0.2694637097857818
weights: {cg_to_goal: 95.22772528004208, feet_to_goal_mean: -67.35418419195635, one_minus_cos_roll: 53.555750489608315,
  one_minus_cos_pitch: 64.70081815167138, one_minus_cos_yaw: 80.74309387654192, max_knee: -0.1823044003218066,
  roughness_lf: -0.500721956787097, roughness_rf: -0.9131154395266103, roughness_lr: -0.306668662533697,
  roughness_rr: 0.027274032737690055, curvature_lf: -0.0023684549515721257, curvature_rf: -0.029524636540024435,
  curvature_lr: -0.03369346922421662, curvature_rr: -0.0015990094706693698, foot_height_range: 63.30873194401096,
  support_area: -386.5594139613058, support_inradius: 227.6575281094159, dist_lf_rf: -101.41020269345451,
  dist_lf_lr: -52.35247733905908, dist_lf_rr: 102.65149363925563, dist_rf_lr: 120.43580854503682, dist_rf_rr: -43.10373891483368,
  dist_lr_rr: -76.65510412078201, next_lf: -1.8124667063632598, next_rf: -1.8112607804059377, next_lr: -3.380738509518134,
  next_rr: -2.7677356977325456, bias: -1.8173619562780086}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 458, bellman_rmse: 0.006613676195680484}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.04409237100117025, standardize: true, objective: -0.44212095088037084, bellman_term: 0.000787332830783629,
  ridge_term: 164.78391278675278, n_fixed_by_reward: 19}
