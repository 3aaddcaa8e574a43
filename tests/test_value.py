"""Value fitting (paper eq. 9, 10, TD(0)): QP against an independent solver, variants, scaling,
TD on a chain MDP, dataset validation, and the value_weights artifact."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from scipy.optimize import minimize

from quadclimb.artifacts import ArtifactError
from quadclimb.highlevel.value import (
    Transitions,
    ValueDataset,
    ValueFit,
    ValueFitError,
    ValueQP,
    bellman_residuals,
    feature_scale,
    fit_bellman_only,
    fit_qp,
    fit_td,
    load_value,
    margins_for,
    read_value_artifact,
    save_value,
    value_fit_from_dict,
    value_fit_to_dict,
)
from quadclimb.schema import ConfigError

GAMMA = 0.9
THETA_TRUE = np.array([2.0, -1.0, 0.8, 0.5])  # last weight on the constant bias feature
NAMES = ("progress", "tilt", "margin", "bias")
PROV = {"command": "quadclimb fit-value --seed 3", "seed": 3, "configs": {}}


def make_separable(seed: int = 0, n_states: int = 6, n_sub: int = 5, col_scale: np.ndarray | None = None) -> ValueDataset:
    """6 states x 5 suboptimal actions, F = 4 (3 random features + bias). R* is chosen so that
    θ_true satisfies the Bellman equation exactly, R_sub so that every margin under θ_true is in
    [0.2, 1.0]: θ_true is feasible with δ = 0.2."""
    rng = np.random.default_rng(seed)

    def phi(n: int) -> np.ndarray:
        return np.column_stack([rng.normal(0.0, 1.0, size=(n, 3)), np.ones(n)])

    phi_s_k, phi_opt_k = phi(n_states), phi(n_states)
    r_opt_k = phi_s_k @ THETA_TRUE - GAMMA * (phi_opt_k @ THETA_TRUE)
    rep = np.repeat(np.arange(n_states), n_sub)
    phi_sub = phi(n_states * n_sub)
    target_margin = rng.uniform(0.2, 1.0, size=rep.size)
    r_sub = r_opt_k[rep] + GAMMA * (phi_opt_k[rep] - phi_sub) @ THETA_TRUE - target_margin
    arrays = [phi_s_k[rep], phi_opt_k[rep], phi_sub]
    if col_scale is not None:
        arrays = [a * col_scale for a in arrays]
    return ValueDataset(arrays[0], arrays[1], r_opt_k[rep], arrays[2], r_sub, rep)


@pytest.fixture(scope="module")
def data() -> ValueDataset:
    return make_separable()


# SLSQP's stopping tolerance on the objective. 1e-14 failed with "Positive directional derivative
# for linesearch" on one of these machines (AMD EPYC, AVX2) for alpha 0.01, beta 1; 1e-12 is the
# tightest that converges for every case there, still far below the 2e-5 the test compares at.
FTOL = 1e-12


def slsqp_eq10(data: ValueDataset, alpha: float, beta: float, gamma: float, scale: np.ndarray) -> tuple[np.ndarray, float]:
    """Eq. 10 solved with scipy's SLSQP on x = [θ_z, δ], written from the paper, not from the
    module: no cvxpy, no auxiliary variable, the Bellman sum over the first row of each state."""
    _, first = np.unique(data.state_id, return_index=True)
    a_mat = (data.phi_s[first] - gamma * data.phi_next_opt[first]) / scale
    r = data.r_opt[first]
    d_mat = gamma * (data.phi_next_opt - data.phi_next_sub) / scale
    dr = data.r_opt - data.r_sub
    n = data.n_features

    def neg_obj(x: np.ndarray) -> float:
        res = a_mat @ x[:n] - r
        return -(x[n] - beta * res @ res - alpha * x[:n] @ x[:n])

    def neg_grad(x: np.ndarray) -> np.ndarray:
        res = a_mat @ x[:n] - r
        return -np.concatenate([-2 * beta * a_mat.T @ res - 2 * alpha * x[:n], [1.0]])

    cons = {
        "type": "ineq",
        "fun": lambda x: dr + d_mat @ x[:n] - x[n],
        "jac": lambda x: np.column_stack([d_mat, -np.ones(len(dr))]),
    }
    x0 = np.concatenate([THETA_TRUE * scale, [0.0]])
    out = minimize(neg_obj, x0, jac=neg_grad, constraints=[cons], method="SLSQP", options={"ftol": FTOL, "maxiter": 1000})
    assert out.success, out.message
    return out.x[:n] / scale, float(out.x[n])


# ----------------------------------------------------------------------------------------------
# Dataset


def test_dataset_distinct_and_shapes(data):
    assert (data.m, data.n_features, data.n_states) == (30, 4, 6)
    rows = data.distinct()
    np.testing.assert_array_equal(rows.state_id, np.arange(6))
    np.testing.assert_array_equal(rows.phi_s, data.phi_s[::5])
    np.testing.assert_array_equal(rows.r_opt, data.r_opt[::5])
    assert not data.phi_s.flags.writeable


def _arrays(d: ValueDataset) -> dict:
    return {k: np.array(getattr(d, k)) for k in ("phi_s", "phi_next_opt", "r_opt", "phi_next_sub", "r_sub", "state_id")}


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda a: {k: v[:0] for k, v in a.items()}, "m = 0"),
        (lambda a: {**a, "phi_next_sub": np.where(np.arange(4) == 2, np.nan, a["phi_next_sub"])}, "finite"),
        (lambda a: {**a, "r_opt": a["r_opt"][:-1]}, r"r_opt: expected shape \(30,\)"),
        (lambda a: {**a, "phi_next_opt": a["phi_next_opt"][:, :3]}, "phi_next_opt: expected shape"),
        (lambda a: {**a, "state_id": a["state_id"] + 0.5}, "integers"),
        (lambda a: {**a, "state_id": np.zeros(30, dtype=int)}, "state_id 0 but a different phi_s"),
        (lambda a: {**a, "phi_next_sub": np.vstack([a["phi_next_opt"][:1], a["phi_next_sub"][1:]]),
                    "r_sub": np.concatenate([a["r_opt"][:1], a["r_sub"][1:]])}, "tuple 0: the suboptimal"),
    ],
)  # fmt: skip
def test_dataset_rejects_bad_input(data, edit, match):
    with pytest.raises(ValueError, match=match) as err:
        ValueDataset(**edit(_arrays(data)))
    assert "\n" not in str(err.value)


# ----------------------------------------------------------------------------------------------
# The QP


def test_qp_separates_and_reports_raw_space_margins(data):
    fit = fit_qp(data, alpha=0.01, beta=1.0, gamma=GAMMA)
    assert fit.method == "qp" and fit.status == "optimal" and fit.info["solver"] == "CLARABEL"
    assert fit.delta > 0.05
    assert fit.n_satisfied == data.m == fit.n_tuples
    # margins recomputed here from the returned θ with RAW features: θ was mapped back correctly
    lhs = data.r_opt + GAMMA * data.phi_next_opt @ fit.theta
    rhs = data.r_sub + GAMMA * data.phi_next_sub @ fit.theta
    np.testing.assert_allclose(fit.margins, lhs - rhs, atol=1e-12)
    assert np.all(fit.margins >= fit.delta - 1e-7)
    assert fit.margins.min() == pytest.approx(fit.delta, abs=1e-6)  # δ is active at the optimum
    # objective pieces agree with the reported numbers
    assert fit.info["objective"] == pytest.approx(
        fit.delta - 1.0 * fit.info["bellman_term"] - 0.01 * fit.info["ridge_term"], abs=1e-7
    )
    assert fit.info["bellman_term"] == pytest.approx(6 * fit.bellman_rmse**2, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("standardize", [False, True])
@pytest.mark.parametrize("alpha, beta", [(0.01, 1.0), (0.1, 0.0), (0.05, 10.0)])
def test_qp_matches_independent_slsqp(data, standardize, alpha, beta):
    fit = fit_qp(data, alpha, beta, GAMMA, standardize=standardize)
    # the test's own statistic: population std, constant columns unscaled
    allphi = np.vstack([data.phi_s, data.phi_next_opt, data.phi_next_sub])
    std = allphi.std(axis=0)
    scale = np.where(std > 1e-9, std, 1.0) if standardize else np.ones(4)
    np.testing.assert_allclose(fit.scale, scale, rtol=1e-12)
    theta, delta = slsqp_eq10(data, alpha, beta, GAMMA, scale)
    np.testing.assert_allclose(fit.theta, theta, atol=2e-5, rtol=1e-5)
    assert fit.delta == pytest.approx(delta, abs=2e-5)


def test_beta_zero_separates_by_the_value_function(data):
    # with θ = 0 (rewards alone) some suboptimal actions look better: V̂ must do the separating
    assert np.any(data.r_sub > data.r_opt)
    fit = fit_qp(data, alpha=0.05, beta=0.0, gamma=GAMMA)
    assert fit.delta > 0 and fit.n_satisfied == data.m
    with pytest.raises(ValueError, match="alpha > 0 when beta = 0"):
        fit_qp(data, alpha=0.0, beta=0.0, gamma=GAMMA)


def test_increasing_beta_lowers_bellman_error(data):
    qp = ValueQP(data)
    rmse = [qp.solve(0.01, beta, GAMMA).bellman_rmse for beta in (0.0, 0.1, 1.0, 10.0, 100.0)]
    assert all(later <= earlier + 1e-6 for earlier, later in zip(rmse, rmse[1:])), rmse
    assert rmse[-1] < 0.2 * rmse[0], rmse


def test_sweep_reuses_one_problem_and_matches_fresh_solves(data):
    qp = ValueQP(data)
    problem = qp.problem
    f1 = qp.solve(0.01, 1.0, GAMMA)
    f2 = qp.solve(1.0, 1.0, GAMMA)
    f3 = qp.solve(0.01, 1.0, 0.5)  # γ is a parameter too
    assert qp.problem is problem and problem.is_dpp()
    assert np.linalg.norm(f1.theta - f2.theta) > 1e-2
    assert np.linalg.norm(f2.theta) < np.linalg.norm(f1.theta)  # more ridge, smaller weights
    for fit, (a, b, g) in ((f2, (1.0, 1.0, GAMMA)), (f3, (0.01, 1.0, 0.5))):
        fresh = fit_qp(data, a, b, g)
        np.testing.assert_allclose(fit.theta, fresh.theta, atol=1e-5)  # Clarabel tolerance
        assert fit.gamma == g


def test_unbounded_problem_raises_clear_error(data):
    # An extra feature that is 0 on the labelled path (φ(s), φ(s'*)) and -1 after every
    # suboptimal action: its weight has no Bellman residual and raises every margin, so with
    # α = 0 δ grows without limit.
    a = _arrays(data)
    zeros, minus = np.zeros((data.m, 1)), -np.ones((data.m, 1))
    a.update(phi_s=np.hstack([a["phi_s"], zeros]), phi_next_opt=np.hstack([a["phi_next_opt"], zeros]),
             phi_next_sub=np.hstack([a["phi_next_sub"], minus]))  # fmt: skip
    extended = ValueDataset(**a)
    with pytest.raises(ValueFitError, match=r"unbounded.*increase alpha") as err:
        fit_qp(extended, alpha=0.0, beta=1.0, gamma=GAMMA)
    assert "\n" not in str(err.value)
    assert fit_qp(extended, alpha=0.01, beta=1.0, gamma=GAMMA).status == "optimal"


@pytest.mark.parametrize(
    "kwargs, match",
    [({"alpha": -1.0}, "alpha"), ({"gamma": 1.0}, r"gamma: expected a finite number in \[0.0, 1.0\)"),
     ({"beta": float("nan")}, "beta: expected a finite number")],
)  # fmt: skip
def test_bad_weights_rejected(data, kwargs, match):
    with pytest.raises(ValueError, match=match):
        fit_qp(data, **{"alpha": 0.01, "beta": 1.0, "gamma": GAMMA, **kwargs})


# ----------------------------------------------------------------------------------------------
# Standardisation


def test_standardisation_is_invariant_to_feature_units(data):
    big = np.array([1000.0, 1.0, 0.001, 1.0])
    rescaled = make_separable(col_scale=big)
    a, b = fit_qp(data, 0.01, 1.0, GAMMA), fit_qp(rescaled, 0.01, 1.0, GAMMA)
    np.testing.assert_allclose(b.theta * big, a.theta, rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(b.value(rescaled.phi_s), a.value(data.phi_s), atol=1e-6)
    np.testing.assert_allclose(b.margins, a.margins, atol=1e-6)
    # without standardisation the units change the answer (the ridge sees raw θ)
    c, d = fit_qp(data, 0.01, 1.0, GAMMA, standardize=False), fit_qp(rescaled, 0.01, 1.0, GAMMA, standardize=False)
    assert np.max(np.abs(d.value(rescaled.phi_s) - c.value(data.phi_s))) > 1e-2


def test_standardised_and_raw_fits_rank_states_alike(data):
    rows = data.distinct()
    true_rank = np.argsort(rows.phi_s @ THETA_TRUE)
    for standardize in (True, False):
        fit = fit_qp(data, 1e-3, 100.0, GAMMA, standardize=standardize)
        np.testing.assert_array_equal(np.argsort(fit.value(rows.phi_s)), true_rank)
        assert fit.n_satisfied == data.m


def test_feature_scale_leaves_constant_columns_unscaled():
    phi = np.column_stack([np.linspace(0, 1, 5) * 1e-3, np.full(5, 0.3), np.zeros(5), np.ones(5)])
    scale = feature_scale(phi)
    assert scale[0] == pytest.approx(np.std(phi[:, 0]))
    np.testing.assert_array_equal(scale[1:], [1.0, 1.0, 1.0])


# ----------------------------------------------------------------------------------------------
# Bellman-only and TD


@pytest.mark.parametrize("standardize", [True, False])
def test_bellman_only_equals_closed_form_ridge(data, standardize):
    alpha = 0.3
    fit = fit_bellman_only(data, alpha, GAMMA, standardize=standardize)
    assert fit.method == "bellman"
    # normal equations in RAW space: ridge α‖θ·scale‖² is the weighted penalty θᵀ diag(scale²) θ
    _, first = np.unique(data.state_id, return_index=True)
    m_raw = data.phi_s[first] - GAMMA * data.phi_next_opt[first]
    scale = fit.scale
    theta = np.linalg.solve(m_raw.T @ m_raw + alpha * np.diag(scale**2), m_raw.T @ data.r_opt[first])
    np.testing.assert_allclose(fit.theta, theta, rtol=1e-9, atol=1e-12)
    res = m_raw @ fit.theta - data.r_opt[first]
    assert fit.bellman_rmse == pytest.approx(np.sqrt(np.mean(res**2)))
    assert fit.delta == pytest.approx(fit.margins.min())
    # with tiny α the Bellman fit recovers θ_true (the Bellman equation holds exactly for it)
    np.testing.assert_allclose(fit_bellman_only(data, 1e-10, GAMMA).theta, THETA_TRUE, atol=1e-6)


def _chain(rewards: np.ndarray) -> tuple[Transitions, np.ndarray]:
    """A 5-state deterministic chain 0 -> 1 -> 2 -> 3 -> 4 (terminal), one-hot features."""
    eye = np.eye(5)
    trans = Transitions(eye[:4], rewards, eye[1:], np.array([False, False, False, True]))
    v = np.zeros(5)
    for k in (3, 2, 1, 0):
        v[k] = rewards[k] + (GAMMA * v[k + 1] if k < 3 else 0.0)
    return trans, v


def test_td_converges_to_true_values_on_a_chain():
    trans, v_true = _chain(np.array([1.0, -0.5, 2.0, 0.3]))
    # θ0 = 1: the terminal state's weight is never updated and stays 1, so the test also fails
    # if `done` does not stop bootstrapping from s' = 4.
    fit = fit_td(trans, GAMMA, alpha_lr=0.05, epochs=400, rng=np.random.default_rng(4), theta0=np.ones(5))
    assert fit.method == "td" and fit.delta is None and fit.n_tuples == 0
    np.testing.assert_allclose(fit.value(np.eye(5))[:4], v_true[:4], atol=1e-6)
    assert fit.theta[4] == pytest.approx(1.0)
    assert fit.info["td_error_rms"] < 1e-6 and fit.info["last_epoch_max_change"] < 1e-6
    # an epoch count too small for the chain is not converged: the test can fail
    short = fit_td(trans, GAMMA, alpha_lr=0.05, epochs=2, rng=np.random.default_rng(4))
    assert np.max(np.abs(short.value(np.eye(5)) - v_true)) > 0.1


def test_td_is_seeded_and_diverges_loudly():
    trans, _ = _chain(np.array([1.0, -0.5, 2.0, 0.3]))
    runs = [fit_td(trans, GAMMA, 0.05, 3, np.random.default_rng(s)).theta for s in (7, 7, 8)]
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])  # a different update order
    with pytest.raises(ValueFitError, match="diverged.*lower alpha_lr"):
        fit_td(trans, GAMMA, alpha_lr=50.0, epochs=400, rng=np.random.default_rng(0))


def test_td_and_other_fits_report_margins_on_labelled_data(data):
    # experience: the optimal transitions of the labelled set, non-terminal
    rows = data.distinct()
    trans = Transitions(rows.phi_s, rows.r_opt, rows.phi_next_opt, np.zeros(6, dtype=bool))
    td = fit_td(trans, GAMMA, 0.01, 50, np.random.default_rng(0), data=data)
    report = td.evaluate_margins(data)
    assert td.n_tuples == data.m
    np.testing.assert_allclose(report.margins, td.margins)
    assert td.delta == pytest.approx(report.min_margin)
    assert report.n_satisfied == int(np.sum(report.margins > 0)) == td.n_satisfied
    qp = fit_qp(data, 0.01, 1.0, GAMMA)
    assert qp.evaluate_margins(data).n_satisfied == data.m
    np.testing.assert_allclose(qp.evaluate_margins(data).margins, qp.margins)
    zero = ValueFit(np.zeros(4), np.ones(4), "qp", 0.0, 0.0, GAMMA, None, None, 0, None, None, "test")
    assert zero.evaluate_margins(data).n_satisfied == int(np.sum(data.r_opt > data.r_sub)) < data.m


# ----------------------------------------------------------------------------------------------
# Persistence


def test_dict_round_trip(data):
    fit = fit_qp(data, 0.01, 1.0, GAMMA)
    d = value_fit_to_dict(fit, NAMES)
    assert list(d["weights"]) == list(NAMES)
    back = value_fit_from_dict(d, NAMES, "<dict>")
    np.testing.assert_array_equal(back.theta, fit.theta)
    np.testing.assert_array_equal(back.scale, fit.scale)
    assert (back.delta, back.n_satisfied, back.bellman_rmse, back.feature_names) == (
        fit.delta, fit.n_satisfied, fit.bellman_rmse, NAMES,
    )  # fmt: skip
    # the caller's feature order wins over the file's
    shuffled = value_fit_from_dict(d, NAMES[::-1], "<dict>")
    np.testing.assert_array_equal(shuffled.theta, fit.theta[::-1])
    with pytest.raises(ValueError, match="expected 4 names"):
        value_fit_to_dict(fit, NAMES[:3])


def test_save_load_round_trip(tmp_path, data):
    fit = fit_qp(data, 0.01, 1.0, GAMMA)
    path = save_value(tmp_path / "value.yaml", fit, NAMES, PROV)
    loaded, prov = read_value_artifact(path, NAMES)
    assert prov["seed"] == 3 and "package_version" in prov
    np.testing.assert_array_equal(loaded.theta, fit.theta)
    assert loaded.method == "qp" and loaded.gamma == GAMMA and loaded.n_satisfied == data.m
    np.testing.assert_allclose(loaded.value(data.phi_s), fit.value(data.phi_s), rtol=0, atol=0)
    assert load_value(path).feature_names == NAMES
    # a TD fit without a labelled set has null diagnostics and still round-trips
    trans, _ = _chain(np.array([1.0, 0.0, 0.0, 1.0]))
    td = fit_td(trans, GAMMA, 0.05, 5, np.random.default_rng(0))
    td_back = load_value(save_value(tmp_path / "td.json", td, [f"s{i}" for i in range(5)], PROV))
    assert td_back.delta is None and td_back.n_satisfied is None and td_back.info["epochs"] == 5


def _edit_file(path, edit) -> None:
    doc = yaml.safe_load(path.read_text())
    edit(doc)
    path.write_text(yaml.safe_dump(doc, sort_keys=False))


@pytest.mark.parametrize(
    "edit, names, key, exc",
    [
        (None, ("progress", "tilt", "margin_xi", "bias"), "weights.margin", ConfigError),
        (lambda d: d["weights"].pop("tilt"), NAMES, "weights.tilt", ConfigError),
        (lambda d: d["weights"].update(extra=1.0), NAMES, "weights.extra", ConfigError),
        (lambda d: d["weights"].update(tilt=float("nan")), NAMES, "weights.tilt", ConfigError),
        (lambda d: d["weights"].update(tilt=True), NAMES, "weights.tilt", ConfigError),
        (lambda d: d["scale"].update(bias=0.0), NAMES, "scale.bias", ConfigError),
        (lambda d: d.pop("gamma"), NAMES, "gamma", ConfigError),
        (lambda d: d.update(gamma=1.5), NAMES, "gamma", ConfigError),
        (lambda d: d.update(method="svm"), NAMES, "method", ConfigError),
        (lambda d: d.update(colour="red"), NAMES, "colour", ConfigError),
        (lambda d: d["diagnostics"].update(n_satisfied=999), NAMES, "diagnostics.n_satisfied", ConfigError),
        (lambda d: d.update(kind="lowlevel_params"), NAMES, "kind", ArtifactError),
    ],
)  # fmt: skip
def test_bad_value_files_rejected_with_one_line(tmp_path, data, edit, names, key, exc):
    path = save_value(tmp_path / "value.yaml", fit_qp(data, 0.01, 1.0, GAMMA), NAMES, PROV)
    if edit is not None:
        _edit_file(path, edit)
    with pytest.raises(exc) as err:
        load_value(path, names)
    message = str(err.value)
    assert "\n" not in message and message.startswith(f"{path}: {key}: expected")


def test_corrupt_value_file_rejected(tmp_path):
    path = tmp_path / "value.yaml"
    path.write_text("schema_version: 1\nkind: value_weights\nweights: [1, 2\n")
    with pytest.raises(ArtifactError, match=r"line 4, column 1: expected valid YAML syntax") as err:
        load_value(path)
    assert "\n" not in str(err.value)


def test_a_terminal_successor_has_no_future_in_the_fit():
    """Two states on the way to the goal: s0 (x = 2) -> s1 (x = 1) -> goal (x = 0), reward 1 per
    step; features (x, bias). Treated as the search treats it (terminal, V̂ = 0 past it), the
    Bellman equations give V̂(s1) = 1, V̂(s0) = 1 + γ: θ = (0.9, 0.1). Bootstrapped from V̂ of the
    goal state instead (the labels before they recorded terminals), the answer is θ = (0, 10)."""
    phi_s = np.array([[2.0, 1.0], [1.0, 1.0]])
    phi_opt = np.array([[1.0, 1.0], [0.0, 1.0]])
    phi_sub = np.array([[2.5, 1.0], [1.5, 1.0]])
    common = dict(phi_s=phi_s, phi_next_opt=phi_opt, r_opt=[1.0, 1.0], phi_next_sub=phi_sub, r_sub=[0.0, 0.0], state_id=[0, 1])
    terminal = ValueDataset(**common, done_opt=[False, True], done_sub=[False, False])
    bootstrapped = ValueDataset(**common)
    t = fit_bellman_only(terminal, alpha=1e-9, gamma=0.9, standardize=False)
    b = fit_bellman_only(bootstrapped, alpha=1e-9, gamma=0.9, standardize=False)
    np.testing.assert_allclose(t.theta, [0.9, 0.1], atol=1e-6)
    np.testing.assert_allclose(b.theta, [0.0, 10.0], atol=1e-3)  # ill-conditioned: the ridge shows
    assert np.allclose(bellman_residuals(t.theta, terminal, 0.9), 0.0, atol=1e-6)
    # The margin of the last state compares R* alone (no future) with R + γ V̂(s').
    m = margins_for(t.theta, terminal, 0.9)
    assert m[1] == pytest.approx(1.0 - (0.0 + 0.9 * (1.5 * 0.9 + 0.1)))
    # The QP's answer moves too.
    q_terminal = fit_qp(terminal, alpha=1e-3, beta=1.0, gamma=0.9)
    q_boot = fit_qp(bootstrapped, alpha=1e-3, beta=1.0, gamma=0.9)
    assert not np.allclose(q_terminal.theta, q_boot.theta, atol=1e-3)
    with pytest.raises(ValueError, match="done_opt"):
        ValueDataset(**common, done_opt=[0.5, 1.0])


def test_a_pair_of_terminal_successors_does_not_fix_delta():
    """The last labelled state's a* reaches the goal; an alternative that also ends the episode
    with more reward has the margin R* - R < 0 for every θ. It is reported (not held) but left out
    of δ, which the other tuples decide."""
    phi_s = np.array([[2.0, 1.0], [1.0, 1.0], [1.0, 1.0]])
    phi_opt = np.array([[1.0, 1.0], [0.0, 1.0], [0.0, 1.0]])
    phi_sub = np.array([[2.5, 1.0], [1.5, 1.0], [-0.2, 1.0]])
    both = dict(phi_s=phi_s, phi_next_opt=phi_opt, r_opt=[1.0, 1.0, 1.0], phi_next_sub=phi_sub, r_sub=[0.0, 0.0, 1.5],
                state_id=[0, 1, 1], done_opt=[False, True, True], done_sub=[False, False, True])
    data = ValueDataset(**both)
    assert data.fixed_by_reward.tolist() == [False, False, True]
    without = ValueDataset(**{k: v[:2] for k, v in both.items()})
    # raw features: standardising would take the extra row into the scale
    fit = fit_qp(data, alpha=1e-3, beta=1.0, gamma=0.9, standardize=False)
    reference = fit_qp(without, alpha=1e-3, beta=1.0, gamma=0.9, standardize=False)
    assert fit.delta == pytest.approx(reference.delta, rel=1e-5) and fit.delta > 0.0
    assert fit.margins[2] == pytest.approx(-0.5)  # whatever θ is
    assert fit.n_satisfied == reference.n_satisfied == 2 and fit.info["n_fixed_by_reward"] == 1
