schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method qp --alpha 0.001 --beta
    1.0 --gamma 0.9 --out configs/params/value.yaml --td-episodes 20 --td-epochs 200 --td-lr 0.01 --seed
    0
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-12T08:13:24Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 59d3e1e6d143e415d6a793efce9e5c657122bc3889079f0ee755b4b7e3d774c3}
method: qp
alpha: 0.001
beta: 1.0
gamma: 0.9
delta: -0.007989316172704682
weights: {cg_to_goal: 56.21183038710574, feet_to_goal_mean: -5.7264580920901595, one_minus_cos_roll: 570.3149791906316,
  one_minus_cos_pitch: 785.5296728295039, one_minus_cos_yaw: -50.88345847596242, max_knee: -3.781220466316259,
  roughness_lf: -1.051715631804722, roughness_rf: -1.0510917915803124, roughness_lr: -0.10331269733929166,
  roughness_rr: -0.34236013763595385, curvature_lf: 0.028860101041997332, curvature_rf: -0.06731774467303941,
  curvature_lr: 0.0013372444924400046, curvature_rr: -0.024609282522046146, foot_height_range: 37.821271668819016,
  support_area: -538.8236542244143, support_inradius: 357.6541231780339, dist_lf_rf: -7.982304182209873,
  dist_lf_lr: -6.994806969612212, dist_lf_rr: 4.218268369394513, dist_rf_lr: 22.559964211709712, dist_rf_rr: -4.699749272670809,
  dist_lr_rr: -2.6281312977566884, next_lf: 0.529317775233705, next_rf: -0.30671914510599263, next_lr: -0.46254426186287134,
  next_rr: 1.5024238287624565, bias: 0.27223328711591005}
scale: {cg_to_goal: 0.09956397858413579, feet_to_goal_mean: 0.0861759554258683, one_minus_cos_roll: 0.0009174471395802392,
  one_minus_cos_pitch: 0.0001351433890061485, one_minus_cos_yaw: 0.0010172399064021474, max_knee: 0.2584954565083014,
  roughness_lf: 0.31743680930530294, roughness_rf: 0.23352046213826438, roughness_lr: 0.24310726541764455,
  roughness_rr: 0.43463277504121794, curvature_lf: 15.066935903436038, curvature_rf: 11.445206841829952,
  curvature_lr: 6.621672741885501, curvature_rr: 20.598894267228957, foot_height_range: 0.011949907048291407,
  support_area: 0.005252326003990155, support_inradius: 0.009661056522858934, dist_lf_rf: 0.013550242865958703,
  dist_lf_lr: 0.046793163464298154, dist_lf_rr: 0.02625473240021003, dist_rf_lr: 0.029046590552000554,
  dist_rf_rr: 0.05153930141418448, dist_lr_rr: 0.033305541657483076, next_lf: 0.4240732024848526, next_rf: 0.44126979666266947,
  next_lr: 0.40396235806655956, next_rr: 0.45588205040070345, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 224, n_satisfied: 209, bellman_rmse: 0.017374703729834608}
info: {solver: CLARABEL, solve_time_s: 0.01489800300078059, standardize: true, objective: -0.06647822210781652,
  bellman_term: 0.003018803296995279, ridge_term: 55.47010263811656}
