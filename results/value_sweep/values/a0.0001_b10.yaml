schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:33:39Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.0001
beta: 10.0
gamma: 0.9
delta: -0.23194182109519743
weights: {cg_to_goal: 98.43561034499142, feet_to_goal_mean: -71.16396843693903, one_minus_cos_roll: 59.490674113931604,
  one_minus_cos_pitch: 58.99930298811624, one_minus_cos_yaw: 109.03146838574118, max_knee: -0.36919073520345647,
  roughness_lf: -0.4814179762536205, roughness_rf: -0.35911068929257456, roughness_lr: -0.3864512178438265,
  roughness_rr: 0.03146049228810083, curvature_lf: -0.0032010089541512758, curvature_rf: -0.02349395552610678,
  curvature_lr: -0.037002864363849, curvature_rr: -0.0018449678031384126, foot_height_range: 69.30090769324333,
  support_area: -535.5581655622062, support_inradius: 323.0530069132306, dist_lf_rf: -133.51059964142308,
  dist_lf_lr: -72.82381675927105, dist_lf_rr: 138.2482762297851, dist_rf_lr: 157.74653107730393, dist_rf_rr: -61.415482352013726,
  dist_lr_rr: -102.55687187771574, next_lf: -3.630525552579671, next_rf: -3.6287044458974718, next_lr: -5.267111127455888,
  next_rr: -4.647176594900851, bias: -3.202092412327558}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 459, bellman_rmse: 0.006878015295761065}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.04010269100035657, standardize: true, objective: -0.26232240997197276, bellman_term: 0.0008515276993567255,
  ridge_term: 218.653118832081, n_fixed_by_reward: 19}
