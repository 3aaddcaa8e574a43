"""Fitting the high-level value function V̂(s) = θᵀφ(s) (paper section IV-B, IV-C).

Three fits, all returning a `ValueFit` with θ in the ORIGINAL (raw) feature space:

- `fit_qp` / `ValueQP`: the paper's partially supervised QP, eq. 10::

      max_{θ, δ}  δ − β Σ_{distinct s_i} (θᵀφ(s_i) − R*_i − γ θᵀφ(s'*_i))² − α ‖θ_z‖²
      s.t.        R*_i + γ θᵀφ(s'*_i) − R_i − γ θᵀφ(s'_i) ≥ δ,   i = 1..m

  with s'* = F(s, a*), R* = R(s, a*), s' = F(s, a), R = R(s, a). Solved with cvxpy + Clarabel.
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
labelled alternatives does not count 40 times in the Bellman error.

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
    info: {solver: CLARABEL, solve_time_s: 0.01, ...}
"""

from __future__ import annotations

import math
import numbers
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import cvxpy as cp
import numpy as np

from quadclimb.config import ConfigError

ARTIFACT_KIND = "value_weights"
METHODS = ("qp", "bellman", "td")
MARGIN_TOL = 1e-7
"""Reward units: a margin counts as meeting δ when it is at least δ − MARGIN_TOL (solver
tolerance); it must also be > 0 for eq. 8 to hold."""

_CONSTANT_RTOL = 1e-12  # a column whose std is below this fraction of its magnitude is constant
_SAME_STATE_RTOL, _SAME_STATE_ATOL = 1e-9, 1e-12


class ValueFitError(RuntimeError):
    """A fit that produced no usable θ: the solver failed, reported an unbounded or inaccurate
    problem, or TD diverged. `str()` is one line saying what happened and what to change."""


# --------------------------------------------------------------------------------------------
# Data


def _as_matrix(name: str, value: Any) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.ndim != 2:
        raise ValueError(f"ValueDataset.{name}: expected a 2-d (m, F) array, got shape {arr.shape}")
    return arr


def _as_vector(owner: str, name: str, value: Any, m: int, dtype: type = float) -> np.ndarray:
    arr = np.array(value, dtype=dtype)
    if arr.shape != (m,):
        raise ValueError(f"{owner}.{name}: expected shape ({m},), got {arr.shape}")
    return arr


def _check_finite(owner: str, name: str, arr: np.ndarray) -> None:
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        where = tuple(int(i) for i in bad)
        raise ValueError(f"{owner}.{name}: expected finite numbers, got {arr[where]} at index {where}")


def _freeze(obj: Any, name: str, arr: np.ndarray) -> None:
    arr.setflags(write=False)
    object.__setattr__(obj, name, arr)


class BellmanRows(NamedTuple):
    """One row per distinct state (sorted by `state_id`): the inputs of the Bellman term."""

    state_id: np.ndarray  # (n,) int
    phi_s: np.ndarray  # (n, F) φ(s)
    phi_next_opt: np.ndarray  # (n, F) φ(F(s, a*))
    r_opt: np.ndarray  # (n,) R(s, a*), reward units


@dataclass(frozen=True, eq=False)
class ValueDataset:
    """The labelled training set of eq. 10: m tuples (s_i, a*_i, a_i), as feature arrays.

    Attributes (read-only float64 copies):
        phi_s: (m, F) φ(s_i).
        phi_next_opt: (m, F) φ(F(s_i, a*_i)), the state the (assumed) optimal action reaches.
        r_opt: (m,) R(s_i, a*_i), reward units.
        phi_next_sub: (m, F) φ(F(s_i, a_i)), the state a suboptimal action reaches.
        r_sub: (m,) R(s_i, a_i).
        state_id: (m,) int; tuples with the same s_i share an id and must agree on φ(s_i),
            φ(F(s_i, a*_i)) and R(s_i, a*_i).

    Raises ValueError on an empty set, mismatched shapes, non-finite values, non-integer ids,
    tuples of one state that disagree, or a "suboptimal" outcome identical to the optimal one
    (same features and reward: eq. 8 could never hold for it, so it is a labelling error).
    """

    phi_s: np.ndarray
    phi_next_opt: np.ndarray
    r_opt: np.ndarray
    phi_next_sub: np.ndarray
    r_sub: np.ndarray
    state_id: np.ndarray

    def __post_init__(self) -> None:
        owner = "ValueDataset"
        phi_s = _as_matrix("phi_s", self.phi_s)
        m, n_features = phi_s.shape
        if m == 0:
            raise ValueError(f"{owner}: expected at least one tuple (s, a*, a), got m = 0")
        if n_features == 0:
            raise ValueError(f"{owner}: expected at least one feature, got F = 0")
        mats = {"phi_s": phi_s}
        for name in ("phi_next_opt", "phi_next_sub"):
            arr = _as_matrix(name, getattr(self, name))
            if arr.shape != (m, n_features):
                raise ValueError(f"{owner}.{name}: expected shape ({m}, {n_features}) like phi_s, got {arr.shape}")
            mats[name] = arr
        vecs = {name: _as_vector(owner, name, getattr(self, name), m) for name in ("r_opt", "r_sub")}
        for name, arr in {**mats, **vecs}.items():
            _check_finite(owner, name, arr)
        raw_id = np.asarray(self.state_id)
        if raw_id.shape != (m,):
            raise ValueError(f"{owner}.state_id: expected shape ({m},), got {raw_id.shape}")
        if raw_id.dtype.kind not in "iu":
            # Accept integral floats (arrays built with np.repeat of floats); reject 1.5.
            if raw_id.dtype.kind != "f" or not np.all(np.isfinite(raw_id)) or np.any(raw_id != np.round(raw_id)):
                raise ValueError(f"{owner}.state_id: expected integers, got dtype {raw_id.dtype}")
        state_id = raw_id.astype(np.int64)

        # Tuples of one state must agree on everything that defines the Bellman term.
        _, first, inverse = np.unique(state_id, return_index=True, return_inverse=True)
        ref = first[inverse]
        for name, arr in (("phi_s", mats["phi_s"]), ("phi_next_opt", mats["phi_next_opt"]), ("r_opt", vecs["r_opt"])):
            close = np.isclose(arr, arr[ref], rtol=_SAME_STATE_RTOL, atol=_SAME_STATE_ATOL)
            row_ok = close if close.ndim == 1 else close.all(axis=1)
            if not row_ok.all():
                i = int(np.flatnonzero(~row_ok)[0])
                raise ValueError(
                    f"{owner}.{name}: tuple {i} has state_id {state_id[i]} but a different {name} than tuple "
                    f"{ref[i]} of the same state; tuples of one state must share phi_s, phi_next_opt and r_opt"
                )
        same = np.all(mats["phi_next_sub"] == mats["phi_next_opt"], axis=1) & (vecs["r_sub"] == vecs["r_opt"])
        if same.any():
            i = int(np.flatnonzero(same)[0])
            raise ValueError(
                f"{owner}: tuple {i}: the suboptimal action's outcome (phi_next_sub, r_sub) equals the optimal one; "
                "eq. 8 can never hold for it (a labelling error)"
            )
        for name, arr in {**mats, **vecs}.items():
            _freeze(self, name, arr)
        _freeze(self, "state_id", state_id)

    @property
    def m(self) -> int:
        """Number of tuples (margin constraints)."""
        return int(self.phi_s.shape[0])

    @property
    def n_features(self) -> int:
        return int(self.phi_s.shape[1])

    @property
    def n_states(self) -> int:
        """Number of distinct states (Bellman terms)."""
        return int(np.unique(self.state_id).size)

    def distinct(self) -> BellmanRows:
        """The per-state rows of the Bellman term (footnote 8: distinct s_i only), sorted by id."""
        ids, first = np.unique(self.state_id, return_index=True)
        return BellmanRows(ids, self.phi_s[first], self.phi_next_opt[first], self.r_opt[first])

    def all_phi(self) -> np.ndarray:
        """(3m, F) every feature row of the data: φ(s), φ(s'*), φ(s'). The standardisation
        statistic is taken over these."""
        return np.vstack([self.phi_s, self.phi_next_opt, self.phi_next_sub])


@dataclass(frozen=True, eq=False)
class Transitions:
    """Unlabelled experience for TD(0): n tuples (φ(s), r, φ(s'), done).

    Attributes (read-only copies): `phi_s (n, F)`, `reward (n,)` reward units, `phi_next (n, F)`,
    `done (n,)` bool — True when s' is terminal (goal reached or the move failed), so no value
    is bootstrapped from it.
    """

    phi_s: np.ndarray
    reward: np.ndarray
    phi_next: np.ndarray
    done: np.ndarray

    def __post_init__(self) -> None:
        owner = "Transitions"
        phi_s = np.array(self.phi_s, dtype=float)
        if phi_s.ndim != 2 or phi_s.shape[0] == 0 or phi_s.shape[1] == 0:
            raise ValueError(f"{owner}.phi_s: expected a non-empty (n, F) array, got shape {phi_s.shape}")
        n = phi_s.shape[0]
        phi_next = np.array(self.phi_next, dtype=float)
        if phi_next.shape != phi_s.shape:
            raise ValueError(f"{owner}.phi_next: expected shape {phi_s.shape} like phi_s, got {phi_next.shape}")
        reward = _as_vector(owner, "reward", self.reward, n)
        raw_done = np.asarray(self.done)
        if raw_done.shape != (n,) or raw_done.dtype.kind not in "bui":
            raise ValueError(f"{owner}.done: expected ({n},) booleans, got shape {raw_done.shape} dtype {raw_done.dtype}")
        if raw_done.dtype.kind != "b" and not np.all((raw_done == 0) | (raw_done == 1)):
            raise ValueError(f"{owner}.done: expected booleans (0/1), got values {np.unique(raw_done)}")
        for name, arr in (("phi_s", phi_s), ("phi_next", phi_next), ("reward", reward)):
            _check_finite(owner, name, arr)
            _freeze(self, name, arr)
        _freeze(self, "done", raw_done.astype(bool))

    @property
    def n(self) -> int:
        return int(self.phi_s.shape[0])


def feature_scale(phi: np.ndarray) -> np.ndarray:
    """(F,) positive divisors for standardising feature rows `phi (n, F)`.

    The standard deviation of each column; 1 for a constant column (the bias, or a feature that
    never varies in these data), which is thereby left unscaled rather than blown up by 1/0.
    """
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 2 or phi.shape[0] == 0:
        raise ValueError(f"feature_scale: expected a non-empty (n, F) array, got shape {phi.shape}")
    std = phi.std(axis=0)
    constant = std <= _CONSTANT_RTOL * np.abs(phi).max(axis=0)  # also true for an all-zero column
    return np.where(constant, 1.0, std)


# --------------------------------------------------------------------------------------------
# Results


class MarginReport(NamedTuple):
    """How a θ does on a labelled set: margins (m,) = LHS − RHS of eq. 10's constraints (reward
    units), min_margin, n_satisfied (margins > 0, i.e. eq. 8 holds), n_tuples, and the RMS of the
    Bellman residual over the distinct states."""

    margins: np.ndarray
    min_margin: float
    n_satisfied: int
    n_tuples: int
    bellman_rmse: float


def margins_for(theta: np.ndarray, data: ValueDataset, gamma: float) -> np.ndarray:
    """(m,) R*_i + γ θᵀφ(s'*_i) − R_i − γ θᵀφ(s'_i), reward units, raw features."""
    return (data.r_opt - data.r_sub) + gamma * ((data.phi_next_opt - data.phi_next_sub) @ theta)


def bellman_residuals(theta: np.ndarray, data: ValueDataset, gamma: float) -> np.ndarray:
    """(n_states,) θᵀφ(s) − R* − γ θᵀφ(s'*) over the distinct states, reward units."""
    rows = data.distinct()
    return rows.phi_s @ theta - rows.r_opt - gamma * (rows.phi_next_opt @ theta)


def _count_satisfied(margins: np.ndarray, delta: float) -> int:
    return int(np.count_nonzero((margins >= delta - MARGIN_TOL) & (margins > 0.0)))


@dataclass(frozen=True, eq=False)
class ValueFit:
    """A fitted linear value function V̂(s) = θᵀφ(s) and how it was obtained.

    Attributes:
        theta: (F,) weights on the RAW features.
        scale: (F,) standardisation divisors used during the fit (all 1 without standardisation).
        method: "qp" (eq. 10), "bellman" (eq. 9 + ridge) or "td" (TD(0)).
        alpha, beta, gamma: eq. 10's ridge weight, Bellman weight and discount. "bellman" records
            beta = 1 (its objective is Σ e² + α‖θ_z‖²); "td" records alpha = beta = 0.
        delta: the margin δ: the QP's optimal δ, or for other methods the smallest margin on the
            labelled set they were evaluated on; None when there was none.
        margins: (m,) LHS − RHS of each margin constraint, reward units; None after loading from
            a file or without a labelled set.
        n_tuples: m of the labelled set (0 without one).
        n_satisfied: tuples with margin ≥ δ − MARGIN_TOL and > 0 (eq. 8 holds); None without data.
        bellman_rmse: RMS Bellman residual over distinct states, reward units; None without data.
        status: the solver's status ("optimal"), "closed_form" or "completed" (TD).
        info: method-specific settings and numbers (solver, solve_time_s, objective pieces,
            alpha_lr, epochs, ...), plain scalars only.
        feature_names: the names of the F features when known (set by `load_value`).
    """

    theta: np.ndarray
    scale: np.ndarray
    method: str
    alpha: float
    beta: float
    gamma: float
    delta: float | None
    margins: np.ndarray | None
    n_tuples: int
    n_satisfied: int | None
    bellman_rmse: float | None
    status: str
    info: Mapping[str, Any] = field(default_factory=dict)
    feature_names: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        theta = np.array(self.theta, dtype=float)
        if theta.ndim != 1 or theta.size == 0 or not np.all(np.isfinite(theta)):
            raise ValueError(f"ValueFit.theta: expected a non-empty finite 1-d array, got shape {theta.shape}")
        scale = np.array(self.scale, dtype=float)
        if scale.shape != theta.shape or not np.all(np.isfinite(scale)) or np.any(scale <= 0):
            raise ValueError(f"ValueFit.scale: expected {theta.shape} finite positive divisors")
        if self.method not in METHODS:
            raise ValueError(f"ValueFit.method: expected one of {METHODS}, got {self.method!r}")
        _freeze(self, "theta", theta)
        _freeze(self, "scale", scale)
        if self.margins is not None:
            margins = np.array(self.margins, dtype=float)
            if margins.shape != (self.n_tuples,):
                raise ValueError(f"ValueFit.margins: expected shape ({self.n_tuples},), got {margins.shape}")
            _freeze(self, "margins", margins)
        if self.feature_names is not None:
            names = tuple(self.feature_names)
            if len(names) != theta.size:
                raise ValueError(f"ValueFit.feature_names: expected {theta.size} names, got {len(names)}")
            object.__setattr__(self, "feature_names", names)
        object.__setattr__(self, "info", dict(self.info))

    @property
    def n_features(self) -> int:
        return int(self.theta.size)

    def value(self, phi: np.ndarray) -> np.ndarray:
        """V̂ = θᵀφ for raw feature rows `phi (..., F)`; reward units, shape (...)."""
        return np.asarray(phi, dtype=float) @ self.theta

    def evaluate_margins(self, data: ValueDataset) -> MarginReport:
        """How many of `data`'s margin constraints this θ satisfies (with this fit's γ)."""
        if data.n_features != self.n_features:
            raise ValueError(f"evaluate_margins: data has {data.n_features} features, this fit {self.n_features}")
        margins = margins_for(self.theta, data, self.gamma)
        residual = bellman_residuals(self.theta, data, self.gamma)
        return MarginReport(
            margins=margins,
            min_margin=float(margins.min()),
            n_satisfied=int(np.count_nonzero(margins > 0.0)),
            n_tuples=data.m,
            bellman_rmse=float(np.sqrt(np.mean(residual**2))),
        )


def _fit_from_theta(
    theta: np.ndarray,
    scale: np.ndarray,
    data: ValueDataset | None,
    *,
    method: str,
    alpha: float,
    beta: float,
    gamma: float,
    status: str,
    info: Mapping[str, Any],
    delta: float | None = None,
) -> ValueFit:
    """A ValueFit with the diagnostics on `data` filled in; δ defaults to the smallest margin."""
    if data is None:
        return ValueFit(theta, scale, method, alpha, beta, gamma, None, None, 0, None, None, status, info)
    margins = margins_for(theta, data, gamma)
    if delta is None:
        delta = float(margins.min())
    rmse = float(np.sqrt(np.mean(bellman_residuals(theta, data, gamma) ** 2)))
    return ValueFit(
        theta, scale, method, alpha, beta, gamma, float(delta), margins, data.m,
        _count_satisfied(margins, delta), rmse, status, info,
    )  # fmt: skip


def _check_number(name: str, value: Any, lo: float, hi: float = math.inf, hi_open: bool = False) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    v = float(value)
    if v < lo or v > hi or (hi_open and v >= hi):
        interval = f"[{lo}, {hi})" if hi_open else f"[{lo}, {hi}]"
        raise ValueError(f"{name}: expected a number in {interval}, got {v}")
    return v


def _check_weights(alpha: Any, beta: Any, gamma: Any) -> tuple[float, float, float]:
    a = _check_number("alpha", alpha, 0.0)
    b = _check_number("beta", beta, 0.0)
    g = _check_number("gamma", gamma, 0.0, 1.0, hi_open=True)
    if b == 0.0 and a == 0.0:
        raise ValueError(
            "alpha: expected alpha > 0 when beta = 0: max delta alone is unbounded (scaling theta up grows every margin)"
        )
    return a, b, g


# --------------------------------------------------------------------------------------------
# The QP of eq. 10


class ValueQP:
    """Eq. 10 for one dataset, compiled once; `solve(alpha, beta, gamma)` for each setting.

    The problem is built in the standardised feature space (see the module docstring) with α, β,
    γ as non-negative `cp.Parameter`s; it is DPP, so cvxpy canonicalises it on the first solve
    and only refills the parameters afterwards. Named pieces of the objective are in `pieces`
    ("margin" δ, "bellman" Σ e², "ridge" ‖θ_z‖²).
    """

    def __init__(self, data: ValueDataset, standardize: bool = True) -> None:
        self.data = data
        self.standardize = bool(standardize)
        self.scale = feature_scale(data.all_phi()) if standardize else np.ones(data.n_features)
        rows = data.distinct()
        diff_next = (data.phi_next_opt - data.phi_next_sub) / self.scale  # (m, F)
        reward_gap = data.r_opt - data.r_sub  # (m,)

        self.alpha = cp.Parameter(nonneg=True, name="alpha")
        self.beta = cp.Parameter(nonneg=True, name="beta")
        self.gamma = cp.Parameter(nonneg=True, name="gamma")
        self.theta_z = cp.Variable(data.n_features, name="theta_z")
        self.delta = cp.Variable(name="delta")
        # Bellman residual per distinct state, through a variable so beta * sum_squares stays DPP.
        self.residual = cp.Variable(rows.r_opt.size, name="bellman_residual")

        margin_lhs = reward_gap + self.gamma * (diff_next @ self.theta_z)
        v_s = (rows.phi_s / self.scale) @ self.theta_z  # V̂(s) per distinct state
        v_next = (rows.phi_next_opt / self.scale) @ self.theta_z  # V̂(F(s, a*))
        constraints = [
            margin_lhs >= self.delta,
            self.residual == v_s - self.gamma * v_next - rows.r_opt,
        ]
        self.pieces: dict[str, cp.Expression] = {
            "margin": self.delta,
            "bellman": cp.sum_squares(self.residual),
            "ridge": cp.sum_squares(self.theta_z),
        }
        objective = cp.Maximize(
            self.pieces["margin"] - self.beta * self.pieces["bellman"] - self.alpha * self.pieces["ridge"]
        )
        self.problem = cp.Problem(objective, constraints)
        assert self.problem.is_dpp(), "eq. 10 must stay DPP so a sweep reuses the compiled problem"

    def solve(self, alpha: float, beta: float, gamma: float) -> ValueFit:
        """Solve eq. 10 for these weights with Clarabel.

        Args:
            alpha: ridge weight on ‖θ_z‖² (≥ 0; > 0 when beta = 0). Larger → smaller weights,
                smaller δ, smoother V̂.
            beta: weight of the squared Bellman error (≥ 0). Larger → V̂ closer to satisfying the
                Bellman equation on the labelled sequence, possibly at the cost of margin.
            gamma: discount, [0, 1).

        Raises:
            ValueError: weights out of range.
            ValueFitError: the solver failed or reported anything but "optimal" (unbounded —
                e.g. alpha = 0 with more features than states —, inaccurate, ...). The problem
                is never infeasible in exact arithmetic (δ is free), so "infeasible" means
                numerical trouble.
        """
        a, b, g = _check_weights(alpha, beta, gamma)
        self.alpha.value, self.beta.value, self.gamma.value = a, b, g
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                # cvxpy warns on an inaccurate status; we raise on it below instead.
                warnings.filterwarnings("ignore", message="Solution may be inaccurate")
                self.problem.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            raise ValueFitError(f"eq. 10 (alpha={a}, beta={b}, gamma={g}): Clarabel failed: {_first_line(exc)}") from None
        wall = time.perf_counter() - start
        status = self.problem.status
        if status != cp.OPTIMAL:
            hint = {
                cp.UNBOUNDED: "unbounded: increase alpha (with alpha = 0 a direction of theta with zero Bellman "
                "residual but positive margin grows without limit)",
                cp.UNBOUNDED_INACCURATE: "unbounded (inaccurate): increase alpha",
            }.get(status, f"status {status!r}: try standardize=True or a larger alpha")
            raise ValueFitError(f"eq. 10 (alpha={a}, beta={b}, gamma={g}): {hint}")
        theta = np.asarray(self.theta_z.value, dtype=float) / self.scale
        info = {
            "solver": "CLARABEL",
            "solve_time_s": wall,
            "standardize": self.standardize,
            "objective": float(self.problem.value),
            "bellman_term": float(self.pieces["bellman"].value),
            "ridge_term": float(self.pieces["ridge"].value),
        }
        return _fit_from_theta(
            theta, self.scale, self.data, method="qp", alpha=a, beta=b, gamma=g, status=status,
            info=info, delta=float(self.delta.value),
        )  # fmt: skip


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def fit_qp(data: ValueDataset, alpha: float, beta: float, gamma: float, standardize: bool = True) -> ValueFit:
    """Eq. 10 once (see `ValueQP.solve`); for a sweep build one `ValueQP` and call `solve`."""
    return ValueQP(data, standardize).solve(alpha, beta, gamma)


# --------------------------------------------------------------------------------------------
# Baselines


def fit_bellman_only(data: ValueDataset, alpha: float, gamma: float, standardize: bool = True) -> ValueFit:
    """Eq. 9 with a ridge term: min_θ Σ_distinct (θᵀφ(s) − R* − γθᵀφ(s'*))² + α ‖θ_z‖².

    A ridge regression of R* on M = φ(s) − γφ(s'*), solved in closed form as the least-squares
    problem [M_z; √α I] θ_z = [R*; 0] (better conditioned than the normal equations). With
    alpha = 0 it is the minimum-norm least-squares solution (in the scaled space). The margins on
    `data` are reported; δ is their minimum. Method "bellman", beta recorded as 1.
    """
    a = _check_number("alpha", alpha, 0.0)
    g = _check_number("gamma", gamma, 0.0, 1.0, hi_open=True)
    scale = feature_scale(data.all_phi()) if standardize else np.ones(data.n_features)
    rows = data.distinct()
    design = (rows.phi_s - g * rows.phi_next_opt) / scale
    lhs = np.vstack([design, math.sqrt(a) * np.eye(data.n_features)])
    rhs = np.concatenate([rows.r_opt, np.zeros(data.n_features)])
    theta_z, *_ = np.linalg.lstsq(lhs, rhs, rcond=None)
    return _fit_from_theta(
        theta_z / scale, scale, data, method="bellman", alpha=a, beta=1.0, gamma=g, status="closed_form",
        info={"standardize": bool(standardize)},
    )  # fmt: skip


def fit_td(
    transitions: Transitions,
    gamma: float,
    alpha_lr: float,
    epochs: int,
    rng: np.random.Generator,
    standardize: bool = True,
    data: ValueDataset | None = None,
    theta0: np.ndarray | None = None,
) -> ValueFit:
    """TD(0) with linear function approximation, semi-gradient, constant step size.

    Each epoch visits every transition once in the order `rng.permutation(n)` (a fresh
    permutation per epoch, drawn from the given Generator: same seed → bit-identical θ) and
    applies, in the standardised space z = φ / scale (scale from `feature_scale` over φ(s) and
    φ(s') of the transitions),

        θ_z += alpha_lr · (r + γ (1 − done) θ_zᵀ z(s') − θ_zᵀ z(s)) · z(s).

    Args:
        transitions: the experience (no labels are used).
        gamma: discount, [0, 1).
        alpha_lr: step size (> 0). Each update moves V̂(s) by about alpha_lr · ‖z(s)‖² of the TD
            error, and ‖z‖² is about F for standardised features: keep alpha_lr · F well below 1,
            or TD oscillates and diverges.
        epochs: passes over the transitions (≥ 1).
        rng: the Generator that orders the updates.
        standardize: scale features as for the QP; False runs TD on raw features.
        data: an optional labelled set to report margins, δ (smallest margin) and Bellman error on.
        theta0: (F,) initial raw-feature weights; zeros by default.

    Raises ValueFitError if θ stops being finite (diverged).
    """
    g = _check_number("gamma", gamma, 0.0, 1.0, hi_open=True)
    lr = _check_number("alpha_lr", alpha_lr, 0.0)
    if lr == 0.0:
        raise ValueError("alpha_lr: expected a step size > 0, got 0.0")
    if isinstance(epochs, bool) or not isinstance(epochs, numbers.Integral) or epochs < 1:
        raise ValueError(f"epochs: expected an integer >= 1, got {epochs!r}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
    n_features = transitions.phi_s.shape[1]
    if data is not None and data.n_features != n_features:
        raise ValueError(f"data: expected {n_features} features like the transitions, got {data.n_features}")
    scale = (
        feature_scale(np.vstack([transitions.phi_s, transitions.phi_next])) if standardize else np.ones(n_features)
    )
    z_s = transitions.phi_s / scale
    # γ(1 − done) z(s') folded into one array: the bootstrap term is then a single dot product.
    z_boot = (g * (~transitions.done))[:, None] * (transitions.phi_next / scale)
    reward = transitions.reward
    if theta0 is None:
        theta_z = np.zeros(n_features)
    else:
        theta_init = np.array(theta0, dtype=float)
        if theta_init.shape != (n_features,) or not np.all(np.isfinite(theta_init)):
            raise ValueError(f"theta0: expected ({n_features},) finite weights, got shape {theta_init.shape}")
        theta_z = theta_init * scale

    last_step = math.inf
    for epoch in range(int(epochs)):
        before = theta_z.copy()
        # Sequential by nature (each update sees the previous one): a Python loop over rows.
        with np.errstate(over="ignore", invalid="ignore"):  # divergence is reported below
            for i in rng.permutation(transitions.n):
                td_error = reward[i] + z_boot[i] @ theta_z - z_s[i] @ theta_z
                theta_z += lr * td_error * z_s[i]
        if not np.all(np.isfinite(theta_z)):
            raise ValueFitError(f"TD(0) diverged in epoch {epoch + 1} (alpha_lr={lr}): lower alpha_lr")
        last_step = float(np.max(np.abs(theta_z - before)))
    td_errors = reward + z_boot @ theta_z - z_s @ theta_z
    info = {
        "alpha_lr": lr,
        "epochs": int(epochs),
        "n_transitions": transitions.n,
        "standardize": bool(standardize),
        "td_error_rms": float(np.sqrt(np.mean(td_errors**2))),
        "last_epoch_max_change": last_step,  # in θ_z; near 0 when TD has settled
    }
    return _fit_from_theta(
        theta_z / scale, scale, data, method="td", alpha=0.0, beta=0.0, gamma=g, status="completed", info=info
    )


# --------------------------------------------------------------------------------------------
# Persistence

_TOP_KEYS = ("method", "alpha", "beta", "gamma", "delta", "weights", "scale", "diagnostics", "info")
_DIAG_KEYS = ("status", "n_tuples", "n_satisfied", "bellman_rmse")


def _check_names(feature_names: Sequence[str], n_features: int) -> tuple[str, ...]:
    names = tuple(feature_names)
    if len(names) != n_features:
        raise ValueError(f"feature_names: expected {n_features} names (one per weight), got {len(names)}")
    if not all(isinstance(n, str) and n for n in names):
        raise ValueError("feature_names: expected non-empty strings")
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise ValueError(f"feature_names: expected unique names, {dup!r} appears twice")
    return names


def _plain_scalar(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    return value


def value_fit_to_dict(fit: ValueFit, feature_names: Sequence[str]) -> dict[str, Any]:
    """The fit as plain data: weights and scales as name → number in feature order, plus
    method, α, β, γ, δ, diagnostics and info. Margins are not stored (m numbers nobody reads);
    their count and minimum are (n_tuples, n_satisfied, δ)."""
    names = _check_names(feature_names, fit.n_features)
    if fit.feature_names is not None and fit.feature_names != names:
        raise ValueError("feature_names: expected the names this fit was loaded with")
    return {
        "method": fit.method,
        "alpha": float(fit.alpha),
        "beta": float(fit.beta),
        "gamma": float(fit.gamma),
        "delta": None if fit.delta is None else float(fit.delta),
        "weights": {n: float(w) for n, w in zip(names, fit.theta)},
        "scale": {n: float(s) for n, s in zip(names, fit.scale)},
        "diagnostics": {
            "status": str(fit.status),
            "n_tuples": int(fit.n_tuples),
            "n_satisfied": None if fit.n_satisfied is None else int(fit.n_satisfied),
            "bellman_rmse": None if fit.bellman_rmse is None else float(fit.bellman_rmse),
        },
        "info": {str(k): _plain_scalar(v) for k, v in fit.info.items()},
    }


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, numbers.Real) and math.isfinite(float(value))


def _exact_keys(d: Any, keys: Sequence[str], source: str | Path, where: str) -> Mapping[str, Any]:
    if not isinstance(d, Mapping):
        raise ConfigError(source, where or "<top level>", f"a mapping with keys {', '.join(keys)}")
    prefix = f"{where}." if where else ""
    for key in d:
        if key not in keys:
            raise ConfigError(source, f"{prefix}{key}", f"no such key (known: {', '.join(keys)})")
    for key in keys:
        if key not in d:
            raise ConfigError(source, f"{prefix}{key}", "this key to be present")
    return d


def _number(d: Mapping[str, Any], key: str, source: str | Path, where: str, lo: float = -math.inf, hi: float = math.inf,
            hi_open: bool = False, optional: bool = False) -> float | None:  # fmt: skip
    value = d[key]
    if value is None and optional:
        return None
    interval = "" if (lo, hi) == (-math.inf, math.inf) else (f" in [{lo}, {hi})" if hi_open else f" >= {lo}")
    expected = f"a finite number{interval}{' or null' if optional else ''}"
    if not _is_number(value):
        raise ConfigError(source, f"{where}{key}", f"{expected}, got {value!r}")
    v = float(value)
    if v < lo or v > hi or (hi_open and v >= hi):
        raise ConfigError(source, f"{where}{key}", f"{expected}, got {v!r}")
    return v


def _named_vector(
    d: Any, names: tuple[str, ...] | None, source: str | Path, key: str, positive: bool
) -> tuple[np.ndarray, tuple[str, ...]]:
    what = "weight" if key == "weights" else "scale"
    if not isinstance(d, Mapping) or len(d) == 0:
        raise ConfigError(source, key, f"a non-empty mapping of feature name -> {what}")
    if names is None:
        names = tuple(str(k) for k in d)
    for k in d:
        if k not in names:
            known = f"this value function has {len(names)}: {', '.join(names)}"
            raise ConfigError(source, f"{key}.{k}", f"no such feature ({known})")
    values = []
    for n in names:
        if n not in d:
            raise ConfigError(source, f"{key}.{n}", f"a {what} for this feature (missing)")
        v = d[n]
        if not _is_number(v) or (positive and float(v) <= 0.0):
            raise ConfigError(source, f"{key}.{n}", f"a finite number{' > 0' if positive else ''}, got {v!r}")
        values.append(float(v))
    return np.array(values), names


def value_fit_from_dict(
    d: Mapping[str, Any], feature_names: Sequence[str] | None, source: str | Path
) -> ValueFit:
    """Inverse of `value_fit_to_dict`, validating everything.

    `feature_names`: the features the caller computes, in its order; the file must have exactly
    these (any order in the file; θ is returned in the caller's order). None takes the file's.
    Raises `ConfigError(source, key, expected)` for a missing or extra key, a missing or extra
    feature, a non-numeric or non-finite number, an α/β < 0, a γ outside [0, 1), a scale ≤ 0,
    an unknown method or inconsistent diagnostics.
    """
    names = None if feature_names is None else _check_names(feature_names, len(tuple(feature_names)))
    d = _exact_keys(d, _TOP_KEYS, source, "")
    method = d["method"]
    if method not in METHODS:
        raise ConfigError(source, "method", f"one of {', '.join(METHODS)}, got {method!r}")
    alpha = _number(d, "alpha", source, "", lo=0.0)
    beta = _number(d, "beta", source, "", lo=0.0)
    gamma = _number(d, "gamma", source, "", lo=0.0, hi=1.0, hi_open=True)
    delta = _number(d, "delta", source, "", optional=True)
    theta, names = _named_vector(d["weights"], names, source, "weights", positive=False)
    scale, _ = _named_vector(d["scale"], names, source, "scale", positive=True)
    diag = _exact_keys(d["diagnostics"], _DIAG_KEYS, source, "diagnostics")
    status = diag["status"]
    if not isinstance(status, str) or not status:
        raise ConfigError(source, "diagnostics.status", f"a non-empty string, got {status!r}")
    n_tuples = diag["n_tuples"]
    if isinstance(n_tuples, bool) or not isinstance(n_tuples, int) or n_tuples < 0:
        raise ConfigError(source, "diagnostics.n_tuples", f"an integer >= 0, got {n_tuples!r}")
    n_satisfied = diag["n_satisfied"]
    if n_satisfied is not None and (
        isinstance(n_satisfied, bool) or not isinstance(n_satisfied, int) or not 0 <= n_satisfied <= n_tuples
    ):
        expected = f"an integer in [0, n_tuples = {n_tuples}] or null, got {n_satisfied!r}"
        raise ConfigError(source, "diagnostics.n_satisfied", expected)
    bellman_rmse = _number(diag, "bellman_rmse", source, "diagnostics.", lo=0.0, optional=True)
    if n_tuples > 0 and (delta is None or n_satisfied is None or bellman_rmse is None):
        raise ConfigError(source, "diagnostics", "delta, n_satisfied and bellman_rmse to be numbers when n_tuples > 0")
    info = d["info"]
    if not isinstance(info, Mapping):
        raise ConfigError(source, "info", "a mapping of plain scalars")
    for k, v in info.items():
        if not (isinstance(v, (str, bool)) or _is_number(v)):
            raise ConfigError(source, f"info.{k}", f"a string, boolean or finite number, got {v!r}")
    return ValueFit(
        theta, scale, method, alpha, beta, gamma, delta, None, n_tuples, n_satisfied, bellman_rmse, status,
        dict(info), feature_names=names,
    )  # fmt: skip


def save_value(path: str | Path, fit: ValueFit, feature_names: Sequence[str], provenance: Mapping[str, Any]) -> Path:
    """Write `fit` as a `value_weights` YAML (or JSON, by suffix) artifact, atomically.

    `provenance` says how the fit was made (`quadclimb.artifacts.provenance()` builds one: the
    command, seed, config hashes); the package version is filled in if missing.
    """
    from quadclimb import __version__
    from quadclimb.artifacts import write_artifact

    prov = dict(provenance)
    prov.setdefault("package_version", __version__)
    return write_artifact(path, ARTIFACT_KIND, value_fit_to_dict(fit, feature_names), prov)


def read_value_artifact(
    path: str | Path, feature_names: Sequence[str] | None = None
) -> tuple[ValueFit, dict[str, Any]]:
    """Read a `value_weights` file: (fit with `feature_names` set, provenance block).

    Raises `quadclimb.artifacts.ArtifactError` for an unreadable file, bad YAML/JSON, a wrong
    schema version or kind, or no provenance, and `ConfigError` for bad content (see
    `value_fit_from_dict`); both print as one line naming the file and the key.
    """
    from quadclimb.artifacts import read_artifact

    document = read_artifact(path, ARTIFACT_KIND)
    payload = {k: v for k, v in document.items() if k not in ("schema_version", "kind", "provenance")}
    return value_fit_from_dict(payload, feature_names, path), document["provenance"]


def load_value(path: str | Path, feature_names: Sequence[str] | None = None) -> ValueFit:
    """The fit stored in a `value_weights` file (see `read_value_artifact`)."""
    return read_value_artifact(path, feature_names)[0]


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
