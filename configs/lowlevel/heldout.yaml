# Single-foot moves for PEGASUS policy search (paper section III-A). Format: quadclimb/lowlevel/tasks.py.
# Step faces are at x = 0.10 m; nominal feet sit at body x +-0.075 m, y +-0.132 m.
# Held out: disjoint from tasks.yaml; every obstacle but flat and step2_6cm is one training never sees.
schema_version: 1
kind: lowlevel_tasks
description: held-out tasks, disjoint from tasks.yaml
tasks:
- name: lf_flat_45
  obstacle: flat
  foot: lf
  goal: [0.045, 0.0]
- name: rf_flat_25
  obstacle: flat
  foot: rf
  goal: [0.025, 0.0]
- name: lr_flat_30
  obstacle: flat
  foot: lr
  goal: [0.03, 0.0]
- name: rr_flat_40
  obstacle: flat
  foot: rr
  goal: [0.04, 0.0]
- name: rr_flat_35_after_lf
  obstacle: flat
  stance:
    lf: [0.03, 0.0]
  foot: rr
  goal: [0.035, 0.0]
- name: lr_flat_35_after_three
  obstacle: flat
  body: {x: 0.02}
  stance:
    lf: [0.01, 0.0]
    rr: [0.01, 0.0]
    rf: [0.01, 0.0]
    lr: [-0.02, 0.0]
  foot: lr
  goal: [0.035, 0.0]
- name: rf_side_out_15
  obstacle: flat
  foot: rf
  goal: [0.0, -0.015]
- name: lr_side_in_15
  obstacle: flat
  foot: lr
  goal: [0.0, -0.015]
- name: lf_diag_35
  obstacle: flat
  foot: lf
  goal: [0.035, 0.015]
- name: rf_up_2_6_close
  obstacle: step2_6cm
  body: {x: 0.005}
  foot: rf
  goal: [0.05, 0.0]
- name: lf_up_2_6_far
  obstacle: step2_6cm
  body: {x: -0.012}
  foot: lf
  goal: [0.07, 0.0]
- name: rf_up_4
  obstacle: step4cm
  body: {x: -0.005}
  foot: rf
  goal: [0.06, 0.0]
- name: lf_up_4_after_rf
  obstacle: step4cm
  body: {x: -0.005}
  stance:
    rf: [0.06, 0.0]
  foot: lf
  goal: [0.055, 0.0]
- name: rf_up_6
  obstacle: step6cm
  body: {x: -0.005}
  foot: rf
  goal: [0.06, 0.0]
- name: lf_up_5_onto_6
  obstacle: step6cm
  body: {x: 0.0}
  foot: lf
  goal: [0.05, 0.0]
- name: rr_up_2_6
  obstacle: step2_6cm
  body: {x: 0.145}
  foot: rr
  goal: [0.06, 0.0]
- name: lr_up_4
  obstacle: step4cm
  body: {x: 0.145}
  foot: lr
  goal: [0.06, 0.0]
- name: rr_up_4_after_lr
  obstacle: step4cm
  body: {x: 0.145}
  stance:
    lr: [0.06, 0.0]
  foot: rr
  goal: [0.055, 0.0]
- name: lr_up_6
  obstacle: step6cm
  body: {x: 0.145}
  foot: lr
  goal: [0.06, 0.0]
- name: lf_top_4_stride
  obstacle: step4cm
  body: {x: 0.22}
  foot: lf
  goal: [0.04, 0.0]
- name: lf_up_irregular_3_after_rf
  obstacle: irregular_6_3
  body: {x: -0.005}
  stance:
    rf: [0.06, 0.0]
  foot: lf
  goal: [0.06, 0.0]
- name: rr_up_irregular_6
  obstacle: irregular_6_3
  body: {x: 0.145}
  foot: rr
  goal: [0.06, 0.0]
- name: rf_up_angled_4
  obstacle: angled_step4cm_20deg
  body: {x: 0.0}
  foot: rf
  goal: [0.06, 0.0]
- name: lf_up_four_heights
  obstacle: four_heights
  body: {x: -0.005}
  foot: lf
  goal: [0.06, 0.0]
- name: rf_up_four_heights
  obstacle: four_heights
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
