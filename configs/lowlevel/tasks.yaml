# Single-foot moves for PEGASUS policy search (paper section III-A). Format: quadclimb/lowlevel/tasks.py.
# Step faces are at x = 0.10 m; nominal feet sit at body x +-0.075 m, y +-0.132 m.
# Training sees only `flat` and `step2_6cm` (DESIGN.md "Training and test obstacles"; issue 11):
# nominal-stance moves on both, and the crawl starts `crawl_step2_6cm_handset_*`, the posture
# before each footstep of results/crawl_sources/step2_6cm_handset (a plan made with the hand-set
# controller, pitch term 300, so no trained controller's experience enters), made by
#   python scripts/make_crawl_tasks.py results/crawl_sources/step2_6cm_handset --out FILE
schema_version: 1
kind: lowlevel_tasks
description: 'training tasks: flat and step2_6cm only'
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
  body: {x: 0.03}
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
- name: lr_up_2_6
  obstacle: step2_6cm
  body: {x: 0.145}
  foot: lr
  goal: [0.06, 0.0]
- name: rr_flat_to_face_2_6
  obstacle: step2_6cm
  body: {x: 0.1}
  foot: rr
  goal: [0.04, 0.0]
- name: rf_up_2_6_after_lf
  obstacle: step2_6cm
  body: {x: -0.005}
  stance:
    lf: [0.06, 0.0]
  foot: rf
  goal: [0.06, 0.0]
- name: lf_up_2_6_after_rf
  obstacle: step2_6cm
  body: {x: -0.005}
  stance:
    rf: [0.06, 0.0]
  foot: lf
  goal: [0.06, 0.0]
- name: lr_up_2_6_after_rr
  obstacle: step2_6cm
  body: {x: 0.145}
  stance:
    rr: [0.06, 0.0]
  foot: lr
  goal: [0.06, 0.0]
- name: rr_up_2_6_after_lr
  obstacle: step2_6cm
  body: {x: 0.145}
  stance:
    lr: [0.06, 0.0]
  foot: rr
  goal: [0.06, 0.0]
- name: rf_top_2_6_stride
  obstacle: step2_6cm
  body: {x: 0.22}
  foot: rf
  goal: [0.04, 0.0]
- name: crawl_step2_6cm_handset_00
  obstacle: step2_6cm
  posture:
    body: [0.0, 2.0e-06, 0.074987]
    rpy_deg: [-0.0001, 0.0, 0.0]
    joints: [-0.250997, 0.23291, 1.71603, 0.251001, 0.232924, 1.715977, 0.250997, 0.232909, 1.716029, -0.251001, 0.232922, 1.715975]
    targets: [-0.251003, 0.232871, 1.715957, 0.251003, 0.232871, 1.715957, 0.251003, 0.232871, 1.715957, -0.251003, 0.232871, 1.715957]
  foot: lf
  goal: [0.010001, 3.0e-06]
- name: crawl_step2_6cm_handset_01
  obstacle: step2_6cm
  posture:
    body: [-0.006431, -0.006872, 0.074825]
    rpy_deg: [-1.2463, 0.0332, -0.123]
    joints: [-0.377329, 0.261703, 1.599526, 0.369097, 0.193477, 1.757349, 0.161325, 0.270829, 1.663034, -0.184487, 0.217653, 1.822792]
    targets: [-0.377327, 0.262001, 1.599654, 0.369254, 0.193096, 1.755389, 0.161281, 0.270532, 1.661143, -0.184435, 0.217465, 1.822855]
  foot: rr
  goal: [0.023314, 0.008057]
- name: crawl_step2_6cm_handset_02
  obstacle: step2_6cm
  posture:
    body: [0.013516, 0.006378, 0.075822]
    rpy_deg: [0.3366, 0.3918, 1.0976]
    joints: [-0.237046, 0.217065, 1.836806, 0.022469, 0.223853, 1.628403, 0.405128, 0.19125, 1.693489, -0.162998, 0.230036, 1.762333]
    targets: [-0.236949, 0.217335, 1.837309, 0.022336, 0.223064, 1.627604, 0.405271, 0.191047, 1.691652, -0.162485, 0.229801, 1.762334]
  foot: rf
  goal: [0.045908, -0.007657]
- name: crawl_step2_6cm_handset_03
  obstacle: step2_6cm
  posture:
    body: [0.016139, 0.041026, 0.068955]
    rpy_deg: [6.0721, 0.8788, -2.7977]
    joints: [-0.235706, -0.011102, 2.096468, 0.425292, 0.539029, 1.111946, 0.800653, 0.069427, 1.982226, -0.046036, 0.393619, 1.354737]
    targets: [-0.235909, -0.010896, 2.093456, 0.425324, 0.539573, 1.110907, 0.801234, 0.069259, 1.983057, -0.04576, 0.391722, 1.357356]
  foot: lr
  goal: [0.0809, 0.018148]
- name: crawl_step2_6cm_handset_04
  obstacle: step2_6cm
  posture:
    body: [0.080175, 0.003815, 0.071202]
    rpy_deg: [-3.569, -0.3351, 6.7176]
    joints: [0.494192, 0.425617, 1.792062, -0.348572, 0.550925, 1.765489, -0.035033, 0.318637, 1.390919, -1.000069, 0.090427, 1.275875]
    targets: [0.4935, 0.424731, 1.790733, -0.34828, 0.550356, 1.764956, -0.034888, 0.318903, 1.390692, -1.0, 0.090929, 1.276001]
  foot: lf
  goal: [0.084981, 0.019861]
- name: crawl_step2_6cm_handset_05
  obstacle: step2_6cm
  posture:
    body: [0.062089, -0.0292, 0.069991]
    rpy_deg: [-8.7891, 0.2395, 0.6961]
    joints: [-0.381585, 0.557967, 1.051979, -0.004384, 0.495954, 2.303035, -0.028939, 0.220505, 0.830903, -0.999722, 0.055153, 1.744744]
    targets: [-0.382238, 0.5556, 1.053455, -0.004281, 0.49603, 2.303316, -0.028289, 0.220306, 0.831534, -1.0, 0.054754, 1.7433]
  foot: rr
  goal: [0.104137, -0.045625]
- name: crawl_step2_6cm_handset_06
  obstacle: step2_6cm
  posture:
    body: [0.129518, -0.010852, 0.063637]
    rpy_deg: [2.5401, 0.4926, -11.1169]
    joints: [0.398034, 0.483373, 1.377609, -0.566685, 0.995785, 2.062774, 0.816643, -0.040063, 0.808512, 0.124195, 0.24779, 1.131058]
    targets: [0.398223, 0.479721, 1.381704, -0.566643, 0.996147, 2.062799, 0.816747, -0.039806, 0.808603, 0.124441, 0.242207, 1.134957]
  foot: rf
  goal: [0.101731, -0.020414]
- name: crawl_step2_6cm_handset_07
  obstacle: step2_6cm
  posture:
    body: [0.101861, 0.007218, 0.067502]
    rpy_deg: [6.0834, 0.6808, 1.1144]
    joints: [-0.169764, 0.574494, 1.888958, 0.437326, 0.67741, 1.342489, 0.33854, -0.007426, 1.242571, 0.064265, 0.256581, 1.019293]
    targets: [-0.169854, 0.574464, 1.887743, 0.436522, 0.675962, 1.344557, 0.338506, -0.008284, 1.242161, 0.064932, 0.255962, 1.019612]
  foot: lr
  goal: [0.066935, -0.022051]
- name: crawl_step2_6cm_handset_08
  obstacle: step2_6cm
  posture:
    body: [0.153539, -0.00817, 0.074172]
    rpy_deg: [-0.5221, 0.1705, 4.3478]
    joints: [0.304103, 0.540075, 1.534626, -0.058612, 0.614182, 1.766426, 0.129525, 0.191045, 1.422478, -0.460965, 0.012526, 1.02683]
    targets: [0.304605, 0.539334, 1.534574, -0.058886, 0.61188, 1.770224, 0.128461, 0.189118, 1.424955, -0.460997, 0.01247, 1.026713]
  foot: lf
  goal: [0.095124, -0.013519]
- name: crawl_step2_6cm_handset_09
  obstacle: step2_6cm
  posture:
    body: [0.148021, -0.036828, 0.070745]
    rpy_deg: [-6.0337, 0.2219, 2.7102]
    joints: [-0.493206, 0.522591, 1.139153, 0.095551, 0.602068, 2.184994, 0.086163, 0.226413, 1.015243, -0.49169, 0.049738, 1.496871]
    targets: [-0.493811, 0.521395, 1.141419, 0.095519, 0.601505, 2.186374, 0.086651, 0.2255, 1.015409, -0.491863, 0.048715, 1.497738]
  foot: rr
  goal: [0.063925, 0.023478]
- name: crawl_step2_6cm_handset_10
  obstacle: step2_6cm
  posture:
    body: [0.178275, 0.007837, 0.085755]
    rpy_deg: [4.8717, 0.3345, 1.1481]
    joints: [-0.352924, 0.337385, 1.868075, -0.217008, 0.510714, 1.455939, 0.567354, -0.189776, 1.208896, -0.031676, 0.547706, 1.54796]
    targets: [-0.353177, 0.335336, 1.871146, -0.21687, 0.511475, 1.455658, 0.567414, -0.189281, 1.210942, -0.03051, 0.545483, 1.550587]
  foot: rf
  goal: [0.111859, 0.014691]
- name: crawl_step2_6cm_handset_11
  obstacle: step2_6cm
  posture:
    body: [0.192369, 0.020951, 0.081022]
    rpy_deg: [4.1891, 0.6966, -1.2356]
    joints: [-0.118562, 0.474328, 2.134598, 0.645091, 0.350148, 1.076533, 0.843995, -0.067996, 1.336421, -0.093941, 0.446088, 1.258738]
    targets: [-0.118767, 0.475139, 2.134462, 0.644792, 0.341116, 1.08317, 0.844339, -0.068879, 1.340569, -0.094123, 0.446284, 1.258626]
  foot: lr
  goal: [0.114257, 0.026099]
