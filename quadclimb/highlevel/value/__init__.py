"""Fitting the high-level value function V̂(s) = θᵀφ(s) (paper section IV-B, IV-C).

Three fits, all returning a `ValueFit` with θ in the ORIGINAL (raw) feature space:

- `fit_qp` / `ValueQP`: the paper's partially supervised QP, eq. 10::

      max_{θ, δ}  δ − β Σ_{distinct s_i} (θᵀφ(s_i) − R*_i − γ θᵀφ(s'*_i))² − α ‖θ_z‖²
      s.t.        R*_i + γ θᵀφ(s'*_i) − R_i − γ θᵀφ(s'_i) ≥ δ,   i = 1..m

  with s'* = F(s, a*), R* = R(s, a*), s' = F(s, a), R = R(s, a). Solved with cvxpy + Clarabel.
  A terminal successor (the goal reached, or the move failed: `ValueDataset.done_opt`,
  `done_sub`) has no future, as in the search, which scores it by its reward alone: its γθᵀφ
  term is 0 in the constraints and in the Bellman residual.
  β = 0 is the supervised-only (SVM-like) variant; α > 0 is then required, because δ grows
  linearly and ‖θ‖² quadratically with the size of θ, which is what bounds the problem.
  No slack variables (footnote 9: unnecessary in the paper's application); if the data are not
  separable by a linear V̂ the optimum simply has δ ≤ 0 and `n_satisfied < m` says so.
- `fit_bellman_only`: eq. 9 plus the same ridge term, min Σ (Bellman residual)² + α‖θ_z‖², a
  ridge regression solved in closed form.
- `fit_td`: TD(0) with linear function approximation on unlabelled experience (the paper's
  baseline that "failed to produce a good value function").

Units: features are in their own SI units (m, rad, m², ...), rewards in the reward function's
units (one footstep's reward); V̂, δ, margins and Bellman residuals are in reward units.

Data (footnote 8): the m tuples (s_i, a*_i, a_i) share states — the paper has 400 tuples over 16
distinct states. Tuples with the same `state_id` must carry the same φ(s), φ(F(s, a*)) and R*;
the Bellman term sums over distinct states only (`ValueDataset.distinct`), so a state with 40
labelled alternatives does not count 40 times in the Bellman error. A tuple whose two successors
are both terminal (the last labelled state: a* reaches the goal, and so does the alternative, or
it fails) has the margin R* - R whatever θ is (`ValueDataset.fixed_by_reward`): the QP's δ is
taken over the other tuples only, since such a pair would otherwise fix δ for every θ (on the
2.6 cm labels, three alternatives reach the goal with more reward than a*; δ was -2.03 at every
α and β). Its margin is still reported, and counted as held only when R* > R.

Feature standardisation (`standardize=True`, the default). The features differ in scale by
orders of magnitude (a distance to the goal of 0.3 m, a foot-height spread of 0.005 m, a support
triangle area of 0.003 m²), so a ridge term on raw θ would shrink the small-scale features'
weights far more than the others, and a solver sees a badly conditioned problem. Each feature is
divided by its standard deviation over every φ row of the data (φ(s), φ(s'*), φ(s')); a constant
column (the `bias`) is left unscaled (divisor 1). The QP and the ridge term live in the scaled
space z = φ / scale, θ_z = θ · scale; the result is mapped back, θ = θ_z / scale, so
V̂(s) = θᵀφ(s) with raw features, and `ValueFit.scale` records the divisors. Standardisation
makes a fit invariant to the units of a feature (multiply a feature by 1000 and its weight
drops by 1000, V̂ is unchanged). We only scale, never centre: centring would move the constant
part of V̂ between the features and the bias in the Bellman term.

The constant `bias` feature. In the margin constraints it cancels (γθ_b − γθ_b), so only the
Bellman term and the ridge term fix it. We regularise it like every other weight, as eq. 10's
‖θ‖² does: that keeps the problem strictly convex in θ (with β = 0 an unregularised bias would be
undetermined), and a constant offset of V̂ never changes which action or which beam node wins.

DPP (so a sweep over α, β, γ reuses one compiled problem). α, β, γ are `cp.Parameter`s. γ
multiplies θ in the constraints, which DPP allows because it multiplies a parameter-free affine
expression (γ · (D @ θ_z)). The Bellman term would break DPP as β · sum_squares(A θ − γ B θ − r)
(a parameter times a convex expression that itself contains a parameter), so the residual goes
through an auxiliary variable e with the equality constraint e = A θ − γ B θ − r, and the
objective uses β · sum_squares(e). `ValueQP.__init__` asserts `problem.is_dpp()`.

Files: `save_value` / `load_value` write and read a `value_weights` YAML artifact::

    schema_version: 1
    kind: value_weights
    provenance: {command: ..., seed: ..., package_version: ..., configs: {...}}
    method: qp
    alpha: 0.01
    beta: 1.0
    gamma: 0.9
    delta: 0.0123
    weights: {cg_goal_distance: -3.1, ...}      # feature order, raw-feature weights
    scale: {cg_goal_distance: 0.05, ...}        # the standardisation divisors used
    diagnostics: {status: optimal, n_tuples: 400, n_satisfied: 400, bellman_rmse: 0.01}
    info: {feature_scaling: "standardised: ...", solver: CLARABEL, solve_time_s: 0.01, ...}
"""
from quadclimb.highlevel.value.dataset import (
    BellmanRows,
    Transitions,
    ValueDataset,
    feature_scale,
)
from quadclimb.highlevel.value.fit import (
    MARGIN_TOL,
    METHODS,
    MarginReport,
    ValueFit,
    ValueFitError,
    ValueQP,
    bellman_residuals,
    fit_bellman_only,
    fit_qp,
    fit_td,
    margins_for,
)
from quadclimb.highlevel.value.io import (
    ARTIFACT_KIND,
    load_value,
    read_value_artifact,
    save_value,
    value_fit_from_dict,
    value_fit_to_dict,
)

__all__ = [
    "ARTIFACT_KIND",
    "MARGIN_TOL",
    "METHODS",
    "BellmanRows",
    "MarginReport",
    "Transitions",
    "ValueDataset",
    "ValueFit",
    "ValueFitError",
    "ValueQP",
    "bellman_residuals",
    "feature_scale",
    "fit_bellman_only",
    "fit_qp",
    "fit_td",
    "load_value",
    "margins_for",
    "read_value_artifact",
    "save_value",
    "value_fit_from_dict",
    "value_fit_to_dict",
]
