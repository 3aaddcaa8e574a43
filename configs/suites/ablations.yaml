# Section IV-C's comparisons: the value function (full QP vs beta = 0 vs Bellman-only vs TD) as
# success rates over four four-height layouts (left, right, far in cm; the first is the shipped
# `four_heights`) and beam widths 2, 3 and 5; and on the 4 cm step the beam width and one-step
# greedy (eq. 7) vs beam search. Issue 11: one invented layout at one width was not a result.
schema_version: 1
kind: bench_suite
name: ablations
description: value-function variants over four-height layouts and beam widths, greedy vs beam
obstacles:
  - family: four_heights
    heights_cm: [[1.5, 3, 4.5], [3, 1.5, 4.5], [2, 3.5, 5], [1, 2.5, 3.5]]
    methods: [qp_w2, beta0_w2, bellman_w2, td_w2, qp_w3, beta0_w3, bellman_w3, td_w3, qp_w5, beta0_w5, bellman_w5, td_w5]
  - {obstacle: step4cm, methods: [qp_w2, beta0_w2, bellman_w2, td_w2, greedy, beam1, beam5, beam10]}
methods:
  - {name: qp_w2, planner: beam, width: 2}
  - {name: beta0_w2, planner: beam, width: 2, value: {method: qp, beta: 0}}
  - {name: bellman_w2, planner: beam, width: 2, value: {method: bellman}}
  - {name: td_w2, planner: beam, width: 2, value: {method: td, lr: 0.002}}
  - {name: qp_w3, planner: beam, width: 3}
  - {name: beta0_w3, planner: beam, width: 3, value: {method: qp, beta: 0}}
  - {name: bellman_w3, planner: beam, width: 3, value: {method: bellman}}
  - {name: td_w3, planner: beam, width: 3, value: {method: td, lr: 0.002}}
  - {name: qp_w5, planner: beam, width: 5}
  - {name: beta0_w5, planner: beam, width: 5, value: {method: qp, beta: 0}}
  - {name: bellman_w5, planner: beam, width: 5, value: {method: bellman}}
  - {name: td_w5, planner: beam, width: 5, value: {method: td, lr: 0.002}}
  - {name: greedy, planner: greedy}
  - {name: beam1, planner: beam, width: 1}
  - {name: beam5, planner: beam, width: 5}
  - {name: beam10, planner: beam, width: 10}
# Planning success is what the ablation compares; 3 noisy replays per climb keep the suite to
# about an hour on 2 cores.
replay_noise_seeds: 3
