schema_version: 1
kind: value_weights
provenance:
  command: python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml
    --alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep
  seed: null
  package_version: 0.1.0
  created_utc: '2026-12-16T08:39:56Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.001
beta: 1.0
gamma: 0.9
delta: -0.17453709995809435
weights: {cg_to_goal: 93.88304774057848, feet_to_goal_mean: -65.740893748446, one_minus_cos_roll: 52.38481955230696,
  one_minus_cos_pitch: -0.0323894500501293, one_minus_cos_yaw: 90.56280746990986, max_knee: -0.3033174947225358,
  roughness_lf: -0.4936814004799531, roughness_rf: -0.8635024793024815, roughness_lr: -0.29969821465611757,
  roughness_rr: 0.025086373055009912, curvature_lf: -0.0009450133864401627, curvature_rf: -0.0306553086832613,
  curvature_lr: -0.03132021686743216, curvature_rr: -0.0014707675226141377, foot_height_range: 58.90353317939785,
  support_area: -459.990480939996, support_inradius: 279.5543173373529, dist_lf_rf: -108.27631686328151,
  dist_lf_lr: -56.51060459208646, dist_lf_rr: 109.98699883028472, dist_rf_lr: 130.1583459996631, dist_rf_rr: -47.88483288266678,
  dist_lr_rr: -83.79278620612989, next_lf: -2.5534030169246473, next_rf: -2.6223300040696174, next_lr: -4.1372545561497445,
  next_rr: -3.478905027728748, bias: -2.3822531779266054}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 456, bellman_rmse: 0.04874926173486887}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.021750629999587545, standardize: true, objective: -0.3908211525636628, bellman_term: 0.04277682935450159,
  ridge_term: 173.50722325106682, n_fixed_by_reward: 19}
