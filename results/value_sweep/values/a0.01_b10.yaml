schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:48:10Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.01
beta: 10.0
gamma: 0.9
delta: -0.6604605884696223
weights: {cg_to_goal: 65.58014183988502, feet_to_goal_mean: -33.09847569480662, one_minus_cos_roll: 27.135085951320413,
  one_minus_cos_pitch: 163.12479039803952, one_minus_cos_yaw: -23.937111979037113, max_knee: -0.09968092523678529,
  roughness_lf: -0.4024826770067601, roughness_rf: -0.7741445415891507, roughness_lr: -0.006546661834449737,
  roughness_rr: -0.09545905236128212, curvature_lf: 0.0027908902055976295, curvature_rf: -0.03255359397381924,
  curvature_lr: -0.019883940385402758, curvature_rr: 0.00019624668567189328, foot_height_range: 31.995570475975903,
  support_area: -137.65412620542625, support_inradius: 92.65707733291985, dist_lf_rf: -78.90863471958042,
  dist_lf_lr: -31.868251580375592, dist_lf_rr: 56.33019055900215, dist_rf_lr: 80.596868161176, dist_rf_rr: -20.69386159943817,
  dist_lr_rr: -36.027218117937885, next_lf: 0.7319998873724431, next_rf: 1.5382147773671642, next_lr: -0.08822807005027461,
  next_rr: 0.763586074408095, bias: 0.5677816804596483}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 410, bellman_rmse: 0.013573921564663093}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.00974058100109687, standardize: true, objective: -1.3108232995627787, bellman_term: 0.003316524239584357,
  ridge_term: 61.71974686973128, n_fixed_by_reward: 19}
