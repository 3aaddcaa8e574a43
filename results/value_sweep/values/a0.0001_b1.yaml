schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:31:47Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.0001
beta: 1.0
gamma: 0.9
delta: -0.13093359769706925
weights: {cg_to_goal: 99.63032598455244, feet_to_goal_mean: -71.55059660696026, one_minus_cos_roll: 49.42556427917695,
  one_minus_cos_pitch: 61.024270323524725, one_minus_cos_yaw: 103.09443212372972, max_knee: -0.4298408217855319,
  roughness_lf: -0.48479069447488027, roughness_rf: -0.734997313703208, roughness_lr: -0.3692791873933764,
  roughness_rr: 0.01624902908994456, curvature_lf: -0.0004532341631266934, curvature_rf: -0.03008042406102021,
  curvature_lr: -0.03410420668168462, curvature_rr: -0.0009526511681268327, foot_height_range: 59.869076577025766,
  support_area: -612.9690160629049, support_inradius: 374.745035472809, dist_lf_rf: -133.45051573701244,
  dist_lf_lr: -71.67973993860414, dist_lf_rr: 141.34630729592942, dist_rf_lr: 158.72991331532174, dist_rf_rr: -63.6191001042958,
  dist_lr_rr: -101.85033176264649, next_lf: -4.894057215567382, next_rf: -5.00939000452851, next_lr: -6.580985542383462,
  next_rr: -6.042910331728884, bias: -4.205417343405549}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 460, bellman_rmse: 0.049646962995338585}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.023671123999520205, standardize: true, objective: -0.19961302606064119, bellman_term: 0.044366776823887774,
  ridge_term: 243.12651539684157, n_fixed_by_reward: 19}
