# Section IV-C's comparisons: the value function (full QP vs beta = 0 vs Bellman-only vs TD),
# the beam width, and one-step greedy (eq. 7) vs beam search.
schema_version: 1
kind: bench_suite
name: ablations
description: value-function variants, beam widths, greedy vs beam
obstacles:
  - {obstacle: four_heights, methods: [qp_w2, beta0_w2, bellman_w2, td_w2]}
  - {obstacle: step4cm, methods: [qp_w2, beta0_w2, bellman_w2, td_w2, greedy, beam1, beam5, beam10]}
methods:
  - {name: qp_w2, planner: beam, width: 2}
  - {name: beta0_w2, planner: beam, width: 2, value: {method: qp, beta: 0}}
  - {name: bellman_w2, planner: beam, width: 2, value: {method: bellman}}
  - {name: td_w2, planner: beam, width: 2, value: {method: td, lr: 0.002}}
  - {name: greedy, planner: greedy}
  - {name: beam1, planner: beam, width: 1}
  - {name: beam5, planner: beam, width: 5}
  - {name: beam10, planner: beam, width: 10}
replay_noise_seeds: 10
