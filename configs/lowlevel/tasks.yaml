# Single-foot moves for PEGASUS policy search (paper section III-A). Format: quadclimb/lowlevel/tasks.py.
# Step faces are at x = 0.10 m; nominal feet sit at body x +-0.075 m, y +-0.132 m.
schema_version: 1
kind: lowlevel_tasks
description: training tasks
tasks:
- name: lf_flat_30
  obstacle: flat
  foot: lf
  goal: [0.03, 0.0]
- name: rf_flat_50
  obstacle: flat
  foot: rf
  goal: [0.05, 0.0]
- name: lr_flat_40
  obstacle: flat
  foot: lr
  goal: [0.04, 0.0]
- name: rr_flat_30
  obstacle: flat
  foot: rr
  goal: [0.03, 0.0]
- name: rr_flat_50_after_lf
  obstacle: flat
  stance:
    lf: [0.04, 0.0]
  foot: rr
  goal: [0.05, 0.0]
- name: rf_flat_40_after_lf_rr
  obstacle: flat
  stance:
    lf: [0.04, 0.0]
    rr: [0.04, 0.0]
  foot: rf
  goal: [0.04, 0.0]
- name: lr_flat_50_after_three
  obstacle: flat
  body: {x: 0.03}    # the body has followed the three feet that already stepped 4 cm: LR lags
  stance:
    lf: [0.01, 0.0]
    rr: [0.01, 0.0]
    rf: [0.01, 0.0]
    lr: [-0.03, 0.0]
  foot: lr
  goal: [0.05, 0.0]
- name: lf_flat_20_back
  obstacle: flat
  stance:
    lf: [0.02, 0.0]
  foot: lf
  goal: [-0.02, 0.0]
- name: lf_side_out_20
  obstacle: flat
  foot: lf
  goal: [0.0, 0.02]
- name: rr_side_in_15
  obstacle: flat
  foot: rr
  goal: [0.0, 0.015]
- name: rf_diag_30
  obstacle: flat
  foot: rf
  goal: [0.03, -0.015]
- name: lf_up_2_6
  obstacle: step2_6cm
  body: {x: -0.005}
  foot: lf
  goal: [0.06, 0.0]
- name: rf_up_2_6
  obstacle: step2_6cm
  body: {x: -0.005}
  foot: rf
  goal: [0.06, 0.0]
- name: lf_up_4
  obstacle: step4cm
  body: {x: -0.005}
  foot: lf
  goal: [0.06, 0.0]
- name: rf_up_4_after_lf
  obstacle: step4cm
  body: {x: -0.005}
  stance:
    lf: [0.06, 0.0]
  foot: rf
  goal: [0.06, 0.0]
- name: lf_up_6
  obstacle: step6cm
  body: {x: -0.005}
  foot: lf
  goal: [0.06, 0.0]
- name: rf_up_6_after_lf
  obstacle: step6cm
  body: {x: 0.0}
  stance:
    lf: [0.055, 0.0]
  foot: rf
  goal: [0.06, 0.0]
- name: lr_up_2_6
  obstacle: step2_6cm
  body: {x: 0.145}
  foot: lr
  goal: [0.06, 0.0]
- name: rr_up_4
  obstacle: step4cm
  body: {x: 0.145}
  foot: rr
  goal: [0.06, 0.0]
- name: lr_up_4_after_rr
  obstacle: step4cm
  body: {x: 0.145}
  stance:
    rr: [0.06, 0.0]
  foot: lr
  goal: [0.06, 0.0]
- name: rr_up_6
  obstacle: step6cm
  body: {x: 0.145}
  foot: rr
  goal: [0.06, 0.0]
- name: rf_top_4_stride
  obstacle: step4cm
  body: {x: 0.22}
  foot: rf
  goal: [0.04, 0.0]
- name: rf_up_irregular_6
  obstacle: irregular_6_3
  body: {x: -0.005}
  foot: rf
  goal: [0.06, 0.0]
- name: lf_up_irregular_3
  obstacle: irregular_6_3
  body: {x: -0.005}
  foot: lf
  goal: [0.06, 0.0]
- name: lf_up_angled_4
  obstacle: angled_step4cm_20deg
  body: {x: -0.03}
  foot: lf
  goal: [0.06, 0.0]
- name: rr_flat_to_face_2_6
  obstacle: step2_6cm
  body: {x: 0.1}
  foot: rr
  goal: [0.04, 0.0]
