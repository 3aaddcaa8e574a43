schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:46:34Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.01
beta: 1.0
gamma: 0.9
delta: -0.5293009813314732
weights: {cg_to_goal: 56.35770027192174, feet_to_goal_mean: -23.38080643212885, one_minus_cos_roll: 34.98081807835582,
  one_minus_cos_pitch: -47.92832222322668, one_minus_cos_yaw: 4.693574626872622, max_knee: -0.4284548804398344,
  roughness_lf: -0.4440294583833519, roughness_rf: -1.4671121471219655, roughness_lr: 0.0363575276868919,
  roughness_rr: -0.049490247617676356, curvature_lf: 0.0017725247159674452, curvature_rf: -0.036658159796900194,
  curvature_lr: -0.016015893449771914, curvature_rr: -0.00013958072371861053, foot_height_range: 31.17874416242503,
  support_area: -118.24495205475553, support_inradius: 90.02105334706229, dist_lf_rf: -64.93454151736708,
  dist_lf_lr: -23.96593325787252, dist_lf_rr: 46.17898877012896, dist_rf_lr: 69.36278036579449, dist_rf_rr: -13.320541004696842,
  dist_lr_rr: -31.86204783507874, next_lf: 0.7366158959379676, next_rf: 1.271425304770615, next_lr: -0.08484501114006414,
  next_rr: 0.7352380825829778, bias: 0.5121709113424855}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 419, bellman_rmse: 0.08823557963752264}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.017417396000382723, standardize: true, objective: -1.1028920788043757, bellman_term: 0.14013931525144754,
  ridge_term: 43.3451782221455, n_fixed_by_reward: 19}
