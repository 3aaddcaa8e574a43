schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method qp --alpha 0.001 --beta
    0 --gamma 0.9 --out results/ablations/values/qp_beta0.yaml
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-12T09:09:47Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 59d3e1e6d143e415d6a793efce9e5c657122bc3889079f0ee755b4b7e3d774c3}
method: qp
alpha: 0.001
beta: 0.0
gamma: 0.9
delta: 0.07638464049538006
weights: {cg_to_goal: 62.87409167501199, feet_to_goal_mean: 12.702720889194119, one_minus_cos_roll: 264.5263036827926,
  one_minus_cos_pitch: -60.08115072429347, one_minus_cos_yaw: -26.59284880587576, max_knee: 0.5498615640121345,
  roughness_lf: -0.4271652073928787, roughness_rf: -6.792816504371086e-06, roughness_lr: -0.04055266181114293,
  roughness_rr: -1.0326629042631117, curvature_lf: -0.035483687662586035, curvature_rf: -4.027972510585441e-07,
  curvature_lr: -0.0034546226979887125, curvature_rr: -0.033494924928730456, foot_height_range: 34.063208432082725,
  support_area: -195.13968099316622, support_inradius: 251.1712882532724, dist_lf_rf: -0.3742403632156214,
  dist_lf_lr: 15.458852396125655, dist_lf_rr: -35.627835874719985, dist_rf_lr: -16.798683062694632, dist_rf_rr: 23.170911915355706,
  dist_lr_rr: 12.284123784221542, next_lf: 1.0961454354653918e-11, next_rf: 2.3966793536754937e-12, next_lr: -3.1901996147411684e-12,
  next_rr: -7.477190336769771e-12, bias: 2.364673812362925e-13}
scale: {cg_to_goal: 0.09956397858413579, feet_to_goal_mean: 0.0861759554258683, one_minus_cos_roll: 0.0009174471395802392,
  one_minus_cos_pitch: 0.0001351433890061485, one_minus_cos_yaw: 0.0010172399064021474, max_knee: 0.2584954565083014,
  roughness_lf: 0.31743680930530294, roughness_rf: 0.23352046213826438, roughness_lr: 0.24310726541764455,
  roughness_rr: 0.43463277504121794, curvature_lf: 15.066935903436038, curvature_rf: 11.445206841829952,
  curvature_lr: 6.621672741885501, curvature_rr: 20.598894267228957, foot_height_range: 0.011949907048291407,
  support_area: 0.005252326003990155, support_inradius: 0.009661056522858934, dist_lf_rf: 0.013550242865958703,
  dist_lf_lr: 0.046793163464298154, dist_lf_rr: 0.02625473240021003, dist_rf_lr: 0.029046590552000554,
  dist_rf_rr: 0.05153930141418448, dist_lr_rr: 0.033305541657483076, next_lf: 0.4240732024848526, next_rf: 0.44126979666266947,
  next_lr: 0.40396235806655956, next_rr: 0.45588205040070345, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 224, n_satisfied: 224, bellman_rmse: 1.4290749712083772}
info: {solver: CLARABEL, solve_time_s: 0.014904310999554582, standardize: true, objective: 0.024602222041545947,
  bellman_term: 20.42255273334225, ridge_term: 51.78241845383411}
