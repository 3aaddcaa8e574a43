schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method bellman --alpha 0.001 --beta
    1 --gamma 0.9 --out results/ablations/values/bellman.yaml
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-16T09:21:37Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: bellman
alpha: 0.001
beta: 1.0
gamma: 0.9
delta: -4.8971019342158915
weights: {cg_to_goal: 19.344261672630076, feet_to_goal_mean: 15.7976265653602, one_minus_cos_roll: -24.879727461205388,
  one_minus_cos_pitch: 1301.1307039428843, one_minus_cos_yaw: -173.7315884630691, max_knee: -2.9536562974790157,
  roughness_lf: -0.5263163634623329, roughness_rf: -1.663654745770317, roughness_lr: -0.3128896907499863,
  roughness_rr: -0.07856288789044984, curvature_lf: 0.013494062591664907, curvature_rf: -0.05426178086256327,
  curvature_lr: 0.018208290207712252, curvature_rr: 0.004605943472052933, foot_height_range: 1.6121020452480255,
  support_area: -33.23584138897063, support_inradius: 93.82458269231856, dist_lf_rf: -34.05939833586531,
  dist_lf_lr: 12.480668172750224, dist_lf_rr: 35.72404646021779, dist_rf_lr: 7.818393356795676, dist_rf_rr: 15.236388693985761,
  dist_lr_rr: -2.5529262573451375, next_lf: -0.07638278871404836, next_rf: 1.4311510642469472, next_lr: 0.7112069515115496,
  next_rr: -0.49257067792221726, bias: 0.28673239445768955}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: closed_form, n_tuples: 486, n_satisfied: 380, bellman_rmse: 0.0013251511416690746}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', standardize: true,
  n_fixed_by_reward: 19}
