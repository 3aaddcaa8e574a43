schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method bellman --alpha 0.001 --beta
    1 --gamma 0.9 --out results/ablations/values/bellman.yaml
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-12T09:10:13Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 59d3e1e6d143e415d6a793efce9e5c657122bc3889079f0ee755b4b7e3d774c3}
method: bellman
alpha: 0.001
beta: 1.0
gamma: 0.9
delta: -1.9072174173243113
weights: {cg_to_goal: 1.4688543011225212, feet_to_goal_mean: 0.862530905502452, one_minus_cos_roll: 347.8687979328913,
  one_minus_cos_pitch: 1257.0231879498292, one_minus_cos_yaw: -419.36848634156246, max_knee: 1.0694663965849587,
  roughness_lf: 0.17488915262384763, roughness_rf: -0.5057615829488095, roughness_lr: -1.9123488175604388e-15,
  roughness_rr: 0.35758673978579997, curvature_lf: -0.011943021271674294, curvature_rf: -0.03239179926588999,
  curvature_lr: -5.662224848872748e-18, curvature_rr: -0.010080195319299913, foot_height_range: 1.080747284698609,
  support_area: 33.27390715430185, support_inradius: 27.448734400550812, dist_lf_rf: 23.110152304878884,
  dist_lf_lr: 5.086738971653141, dist_lf_rr: 20.86992255529139, dist_rf_lr: 9.66512512927699, dist_rf_rr: 4.7085120115470165,
  dist_lr_rr: 9.072460561793697, next_lf: -0.4400623539178295, next_rf: 0.3197823134855354, next_lr: -0.09504211051535533,
  next_rr: 0.2702526704581208, bias: 0.023784423103505682}
scale: {cg_to_goal: 0.09956397858413579, feet_to_goal_mean: 0.0861759554258683, one_minus_cos_roll: 0.0009174471395802392,
  one_minus_cos_pitch: 0.0001351433890061485, one_minus_cos_yaw: 0.0010172399064021474, max_knee: 0.2584954565083014,
  roughness_lf: 0.31743680930530294, roughness_rf: 0.23352046213826438, roughness_lr: 0.24310726541764455,
  roughness_rr: 0.43463277504121794, curvature_lf: 15.066935903436038, curvature_rf: 11.445206841829952,
  curvature_lr: 6.621672741885501, curvature_rr: 20.598894267228957, foot_height_range: 0.011949907048291407,
  support_area: 0.005252326003990155, support_inradius: 0.009661056522858934, dist_lf_rf: 0.013550242865958703,
  dist_lf_lr: 0.046793163464298154, dist_lf_rr: 0.02625473240021003, dist_rf_lr: 0.029046590552000554,
  dist_rf_rr: 0.05153930141418448, dist_lr_rr: 0.033305541657483076, next_lf: 0.4240732024848526, next_rf: 0.44126979666266947,
  next_lr: 0.40396235806655956, next_rr: 0.45588205040070345, bias: 1.0}
diagnostics: {status: closed_form, n_tuples: 224, n_satisfied: 196, bellman_rmse: 0.00011352102825677576}
info: {standardize: true}
