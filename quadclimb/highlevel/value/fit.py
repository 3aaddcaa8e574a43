"""The fits of V̂ = θᵀφ: the QP of eq. 10, Bellman-only ridge regression and TD(0), and the
`ValueFit` they return (package docstring: the maths, standardisation, DPP)."""

from __future__ import annotations

import math
import numbers
import time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import cvxpy as cp
import numpy as np

from quadclimb.highlevel.value.dataset import (
    Transitions,
    ValueDataset,
    feature_scale,
    freeze_array,
)
from quadclimb.schema import ConfigError, check_number

METHODS = ("qp", "bellman", "td")
MARGIN_TOL = 1e-7
"""Reward units: a margin counts as meeting δ when it is at least δ − MARGIN_TOL (solver
tolerance); it must also be > 0 for eq. 8 to hold."""


class ValueFitError(RuntimeError):
    """A fit that produced no usable θ: the solver failed, reported an unbounded or inaccurate
    problem, or TD diverged. `str()` is one line saying what happened and what to change."""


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
    return (data.r_opt - data.r_sub) + gamma * ((data.future_next_opt - data.future_next_sub) @ theta)


def bellman_residuals(theta: np.ndarray, data: ValueDataset, gamma: float) -> np.ndarray:
    """(n_states,) θᵀφ(s) − R* − γ θᵀφ(s'*) over the distinct states, reward units."""
    rows = data.distinct()
    return rows.phi_s @ theta - rows.r_opt - gamma * (rows.future_next_opt @ theta)


def _count_satisfied(margins: np.ndarray, delta: float) -> int:
    return int(np.count_nonzero((margins >= delta - MARGIN_TOL) & (margins > 0.0)))


def _free(data: ValueDataset) -> np.ndarray:
    """(m,) bool: the tuples whose margin θ can change (all of them if none can)."""
    free = ~data.fixed_by_reward
    return free if free.any() else np.ones(data.m, dtype=bool)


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
        freeze_array(self, "theta", theta)
        freeze_array(self, "scale", scale)
        if self.margins is not None:
            margins = np.array(self.margins, dtype=float)
            if margins.shape != (self.n_tuples,):
                raise ValueError(f"ValueFit.margins: expected shape ({self.n_tuples},), got {margins.shape}")
            freeze_array(self, "margins", margins)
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
        """V̂ = θᵀφ for raw feature rows `phi (..., F)`; reward units, shape (...).

        Row by row, not a BLAS matrix-vector product: OpenBLAS's result for a row changes in the
        last bit with the number of rows and the row's place among them (measured: 3,403 of
        6,000 random batches of rows of 28 features differed from the same rows in one batch), so
        a state's V̂, and a beam's ranking on near ties, would depend on which other states share
        its batch (the beam search's deferred checks leave some in that would otherwise fail)."""
        return np.einsum("...j,j->...", np.asarray(phi, dtype=float), self.theta)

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
    free = _free(data)
    if delta is None:
        delta = float(margins[free].min())
    rmse = float(np.sqrt(np.mean(bellman_residuals(theta, data, gamma) ** 2)))
    held = _count_satisfied(margins[free], delta) + int(np.count_nonzero(margins[~free] > 0.0))
    info = {**info, "n_fixed_by_reward": int(np.count_nonzero(~free))}
    return ValueFit(
        theta, scale, method, alpha, beta, gamma, float(delta), margins, data.m, held, rmse, status, info,
    )  # fmt: skip


def _check_number(name: str, value: Any, lo: float, hi: float = math.inf, hi_open: bool = False) -> float:
    """A weight passed in code (not read from a file): ValueError with `schema`'s rule and words."""
    try:
        return check_number(value, "<argument>", name, lo, None if hi == math.inf else hi, high_open=hi_open)
    except ConfigError as error:
        raise ValueError(f"{name}: expected {error.expected}") from None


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
        diff_next = (data.future_next_opt - data.future_next_sub) / self.scale  # (m, F); terminal successors: 0
        reward_gap = data.r_opt - data.r_sub  # (m,)

        self.alpha = cp.Parameter(nonneg=True, name="alpha")
        self.beta = cp.Parameter(nonneg=True, name="beta")
        self.gamma = cp.Parameter(nonneg=True, name="gamma")
        self.theta_z = cp.Variable(data.n_features, name="theta_z")
        self.delta = cp.Variable(name="delta")
        # Bellman residual per distinct state, through a variable so beta * sum_squares stays DPP.
        self.residual = cp.Variable(rows.r_opt.size, name="bellman_residual")

        free = _free(data)
        margin_lhs = reward_gap[free] + self.gamma * (diff_next[free] @ self.theta_z)
        v_s = (rows.phi_s / self.scale) @ self.theta_z  # V̂(s) per distinct state
        v_next = (rows.future_next_opt / self.scale) @ self.theta_z  # V̂(F(s, a*)), 0 past a terminal one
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
    design = (rows.phi_s - g * rows.future_next_opt) / scale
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


