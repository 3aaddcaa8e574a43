schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method td --alpha 0.001 --beta
    1 --gamma 0.9 --td-lr 0.002 --out results/ablations/values/td_lr0.002.yaml
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-12T09:16:42Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 59d3e1e6d143e415d6a793efce9e5c657122bc3889079f0ee755b4b7e3d774c3}
method: td
alpha: 0.0
beta: 0.0
gamma: 0.9
delta: -50.52519674973822
weights: {cg_to_goal: 135.6719450512811, feet_to_goal_mean: 281.8832563595773, one_minus_cos_roll: 4455.538077992448,
  one_minus_cos_pitch: -10007.578628850588, one_minus_cos_yaw: -677.6030088275913, max_knee: -13.441806838399948,
  roughness_lf: 2.234659450281297, roughness_rf: -6.598551919247222, roughness_lr: 0.0, roughness_rr: 18.385964774440858,
  curvature_lf: 0.09433541282435287, curvature_rf: -0.10610552607187938, curvature_lr: 0.0, curvature_rr: 0.15580134277013707,
  foot_height_range: 543.3455985330858, support_area: -1044.4493602557664, support_inradius: -32.985584166872975,
  dist_lf_rf: -795.3509976749799, dist_lf_lr: -101.49794061973766, dist_lf_rr: -420.37125470545715, dist_rf_lr: 468.79548450747683,
  dist_rf_rr: 55.51671827450349, dist_lr_rr: 51.572889448958875, next_lf: -8.025242310767126, next_rf: 6.22683367714635,
  next_lr: -5.546408360617728, next_rr: 7.146202129834407, bias: 0.21448800631995346}
scale: {cg_to_goal: 0.04525716927854037, feet_to_goal_mean: 0.03876592894501611, one_minus_cos_roll: 0.0005673107181553643,
  one_minus_cos_pitch: 0.0003392153025112457, one_minus_cos_yaw: 0.0006059281646006036, max_knee: 0.2379221536812597,
  roughness_lf: 0.8105997093220343, roughness_rf: 0.30693025086248793, roughness_lr: 1.0, roughness_rr: 0.23340602701234173,
  curvature_lf: 27.529005641389084, curvature_rf: 17.443388813623987, curvature_lr: 1.0, curvature_rr: 8.250768308716562,
  foot_height_range: 0.011552163503280153, support_area: 0.004487265446232877, support_inradius: 0.00875211842335071,
  dist_lf_rf: 0.015935559553058774, dist_lf_lr: 0.03407379972907615, dist_lf_rr: 0.022780780169140938,
  dist_rf_lr: 0.018931926907187535, dist_rf_rr: 0.0343887960383562, dist_lr_rr: 0.018075553796977773,
  next_lf: 0.4359185584345686, next_rf: 0.4300266837899074, next_lr: 0.4030289317986023, next_rr: 0.4564544744152051,
  bias: 1.0}
diagnostics: {status: completed, n_tuples: 224, n_satisfied: 152, bellman_rmse: 27.117684042497075}
info: {alpha_lr: 0.002, epochs: 200, n_transitions: 98, standardize: true, td_error_rms: 50.30331910815027,
  last_epoch_max_change: 2.1807321335068197}
