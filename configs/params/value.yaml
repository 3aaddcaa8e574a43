schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method qp --alpha 0.001 --beta
    1.0 --gamma 0.9 --out configs/params/value.yaml --td-episodes 20 --td-epochs 200 --td-lr 0.01 --seed
    0
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-12T06:31:37Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 348edc460377808596eb1c2b6d121494bef359457bd13d101cee97c4b636f183}
method: qp
alpha: 0.001
beta: 1.0
gamma: 0.9
delta: -0.008003605833533479
weights: {cg_to_goal: 113.07802638184769, feet_to_goal_mean: -14.365297258413213, one_minus_cos_roll: 31.048768489409863,
  one_minus_cos_pitch: 300.3088049802717, one_minus_cos_yaw: -28.079190112443698, max_knee: 0.8209918170601671,
  roughness_lf: -0.10778907405283893, roughness_rf: -0.11747934031778728, roughness_lr: -4.7913954288154635e-06,
  roughness_rr: -0.8421088383830034, curvature_lf: 0.002255078193201643, curvature_rf: -0.005064585777784817,
  curvature_lr: 7.570945177835343e-08, curvature_rr: -0.01984646358548717, foot_height_range: -23.6667780411836,
  support_area: -747.9820652388158, support_inradius: 542.3164188256799, dist_lf_rf: -47.33525199215201,
  dist_lf_lr: 13.685533431018879, dist_lf_rr: -31.22250944486826, dist_rf_lr: -42.55625686270266, dist_rf_rr: 29.226759206486044,
  dist_lr_rr: 50.417410221829925, next_lf: -3.860254314598802, next_rf: -2.247529637775027, next_lr: -2.4183477185270847,
  next_rr: -3.9486792891630382, bias: -2.3390270549992307}
scale: {cg_to_goal: 0.12534373500513826, feet_to_goal_mean: 0.11361948288835698, one_minus_cos_roll: 0.004257529180594183,
  one_minus_cos_pitch: 0.00025787467738267177, one_minus_cos_yaw: 0.004685647856416549, max_knee: 0.2867544643011408,
  roughness_lf: 1.051345075896644, roughness_rf: 0.21735865220464823, roughness_lr: 0.23882442993830172,
  roughness_rr: 0.38342998305115733, curvature_lf: 18.947301199307653, curvature_rf: 12.984331031125679,
  curvature_lr: 6.636938924699562, curvature_rr: 20.40694041555952, foot_height_range: 0.012068745064734121,
  support_area: 0.006488293868803816, support_inradius: 0.012082738547588638, dist_lf_rf: 0.015973527078412424,
  dist_lf_lr: 0.05059627060842344, dist_lf_rr: 0.02731065366018001, dist_rf_lr: 0.036822273721113574,
  dist_rf_rr: 0.050874228513677316, dist_lr_rr: 0.0371535927397335, next_lf: 0.4330127018922193, next_rf: 0.4330127018922193,
  next_lr: 0.4330127018922193, next_rr: 0.4330127018922193, bias: 1.0}
diagnostics: {status: optimal, n_tuples: 264, n_satisfied: 252, bellman_rmse: 0.05590175141306442}
info: {solver: CLARABEL, solve_time_s: 0.014583979000235558, standardize: true, objective: -0.339201078189523,
  bellman_term: 0.03750006973256776, ridge_term: 293.69740262342174}
