schema_version: 1
kind: value_weights
provenance:
  command: quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method td --alpha 0.001 --beta
    1 --gamma 0.9 --td-lr 0.002 --out results/ablations/values/td_lr0.002.yaml
  seed: 0
  package_version: 0.1.0
  created_utc: '2026-12-16T09:21:52Z'
  configs:
    labels: {path: configs/labels/step2_6cm.yaml, sha256: 22c8459041368025637a7dc869a0435138909b05a4824ad44569490f0849a77b}
method: td
alpha: 0.0
beta: 0.0
gamma: 0.9
delta: -86.95852544292049
weights: {cg_to_goal: -68.63126075235832, feet_to_goal_mean: -14.970000696803346, one_minus_cos_roll: -9.706697389550383,
  one_minus_cos_pitch: -2962.157744794152, one_minus_cos_yaw: 5743.610575009523, max_knee: -47.620897041819426,
  roughness_lf: 1.5345036640700276, roughness_rf: 0.522232468069478, roughness_lr: 0.0, roughness_rr: 0.0,
  curvature_lf: -0.31168246461495414, curvature_rf: -0.047895096421934916, curvature_lr: 0.0, curvature_rr: 0.0,
  foot_height_range: -305.7155342535632, support_area: 876.7288759075126, support_inradius: 569.5574107760456,
  dist_lf_rf: 149.65671104825444, dist_lf_lr: -96.20373006639178, dist_lf_rr: 563.968141922405, dist_rf_lr: -195.94163357719938,
  dist_rf_rr: -128.00476800495235, dist_lr_rr: -229.76634573746574, next_lf: 5.468701466030251, next_rf: -9.460826883061353,
  next_lr: 14.191116155295123, next_rr: -5.813225995833522, bias: 0.42897422713010597}
scale: {cg_to_goal: 0.03062111383047353, feet_to_goal_mean: 0.027407996902187304, one_minus_cos_roll: 0.002704240912005274,
  one_minus_cos_pitch: 0.00016914494537518358, one_minus_cos_yaw: 0.0010700718830443017, max_knee: 0.19767092070689685,
  roughness_lf: 0.891448750086939, roughness_rf: 0.590271332268282, roughness_lr: 1.0, roughness_rr: 1.0,
  curvature_lf: 25.65446195411824, curvature_rf: 29.91099068827983, curvature_lr: 1.0, curvature_rr: 1.0,
  foot_height_range: 0.01239737542912723, support_area: 0.004271237697890076, support_inradius: 0.008213596267648626,
  dist_lf_rf: 0.014830908102289698, dist_lf_lr: 0.03212163756319582, dist_lf_rr: 0.021396627100353262,
  dist_rf_lr: 0.0204194362013186, dist_rf_rr: 0.03648690570660336, dist_lr_rr: 0.014902977666144726, next_lf: 0.43160226660961654,
  next_rf: 0.4344049965280982, next_lr: 0.4098421537709798, next_rr: 0.4520822469395651, bias: 1.0}
diagnostics: {status: completed, n_tuples: 486, n_satisfied: 365, bellman_rmse: 45.75904907326178}
info: {feature_scaling: 'standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises
    theta_z); weights = theta_z / scale apply to the raw features, V = weights . phi', alpha_lr: 0.002,
  epochs: 200, n_transitions: 103, standardize: true, td_error_rms: 48.30216684840874, last_epoch_max_change: 2.351829008997972,
  n_fixed_by_reward: 19}
