schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method qp --alpha 0.001 --beta
    10.0 --gamma 0.9 --out configs/params/value.yaml --td-episodes 20 --td-epochs 200 --td-lr 0.01 --seed
    0
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-16T08:54:39Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: qp
alpha: 0.001
beta: 10.0
gamma: 0.9
delta: -0.2694637097857098
weights: {cg_to_goal: 95.22772528004661, feet_to_goal_mean: -67.3541841919631, one_minus_cos_roll: 53.55575048963045,
  one_minus_cos_pitch: 64.70081815155403, one_minus_cos_yaw: 80.74309387660337, max_knee: -0.1823044003222211,
  roughness_lf: -0.5007219567871188, roughness_rf: -0.9131154395261801, roughness_lr: -0.30666866253240144,
  roughness_rr: 0.02727403273942487, curvature_lf: -0.0023684549515756333, curvature_rf: -0.029524636540016587,
  curvature_lr: -0.033693469224214956, curvature_rr: -0.001599009470497288, foot_height_range: 63.30873194403057,
  support_area: -386.559413961448, support_inradius: 227.6575281095005, dist_lf_rf: -101.41020269348469,
  dist_lf_lr: -52.352477339081624, dist_lf_rr: 102.65149363929639, dist_rf_lr: 120.43580854507401, dist_rf_rr: -43.10373891485362,
  dist_lr_rr: -76.65510412081613, next_lf: -1.8124667063643445, next_rf: -1.811260780407237, next_lr: -3.3807385095192517,
  next_rr: -2.7677356977338414, bias: -1.8173619562784602}
scale: {cg_to_goal: 0.09629984864016193, feet_to_goal_mean: 0.0920205882857498, one_minus_cos_roll: 0.003950795811022479,
  one_minus_cos_pitch: 0.00034054961007445585, one_minus_cos_yaw: 0.0043639363784033726, max_knee: 0.21459204663357745,
  roughness_lf: 0.976988178094281, roughness_rf: 0.23801400374167286, roughness_lr: 0.24772369970047586,
  roughness_rr: 1.0548994880724953, curvature_lf: 23.91322110871277, curvature_rf: 14.124923126358803,
  curvature_lr: 12.73714001384168, curvature_rr: 13.50085718941344, foot_height_range: 0.012074082074475414,
  support_area: 0.004386887063964166, support_inradius: 0.008012201767373002, dist_lf_rf: 0.014837793348597934,
  dist_lf_lr: 0.034921922297291824, dist_lf_rr: 0.02030506300062743, dist_rf_lr: 0.026865962859275196,
  dist_rf_rr: 0.03305849279192981, dist_lr_rr: 0.026641126779001798, next_lf: 0.4291848752677025, next_rf: 0.438978908941769,
  next_lr: 0.415739709641553, next_rr: 0.44583781735009137, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 486, n_satisfied: 458, bellman_rmse: 0.006613676195690371}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', solver: CLARABEL,
  solve_time_s: 0.45054671199977747, standardize: true, objective: -0.4421209508803675, bellman_term: 0.0007873328307858411,
  ridge_term: 164.78391278679925, n_fixed_by_reward: 19}
