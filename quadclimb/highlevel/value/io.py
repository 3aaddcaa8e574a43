"""The `value_weights` artifact: writing and reading a `ValueFit` (package docstring: the file)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb import __version__
from quadclimb.artifacts import read_artifact, write_artifact
from quadclimb.highlevel.value.fit import METHODS, ValueFit
from quadclimb.schema import ConfigError, check_keys, check_number, is_number

ARTIFACT_KIND = "value_weights"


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
        "info": {"feature_scaling": _feature_scaling(fit), **{str(k): _plain_scalar(v) for k, v in fit.info.items()}},
    }


def _feature_scaling(fit: ValueFit) -> str:
    """What `scale` means, in the file itself (quadclimb.highlevel.value, "Feature standardisation")."""
    if np.all(fit.scale == 1.0):
        return "none: the fit used the raw features"
    return ("standardised: the fit solved for theta_z on z = phi / scale (the ridge term penalises theta_z); "
            "weights = theta_z / scale apply to the raw features, V = weights . phi")


def _exact_keys(d: Any, keys: Sequence[str], source: str | Path, where: str) -> Mapping[str, Any]:
    return check_keys(d, source, where, keys, required=keys)


def _number(d: Mapping[str, Any], key: str, source: str | Path, where: str, lo: float = -math.inf, hi: float = math.inf,
            hi_open: bool = False, optional: bool = False) -> float | None:  # fmt: skip
    low = None if lo == -math.inf else lo
    high = None if hi == math.inf else hi
    return check_number(d[key], source, f"{where}{key}", low, high, high_open=hi_open, allow_null=optional)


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
        if not is_number(v) or (positive and float(v) <= 0.0):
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
        if not (isinstance(v, (str, bool)) or is_number(v)):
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
    document = read_artifact(path, ARTIFACT_KIND)
    payload = {k: v for k, v in document.items() if k not in ("schema_version", "kind", "provenance")}
    return value_fit_from_dict(payload, feature_names, path), document["provenance"]


def load_value(path: str | Path, feature_names: Sequence[str] | None = None) -> ValueFit:
    """The fit stored in a `value_weights` file (see `read_value_artifact`)."""
    return read_value_artifact(path, feature_names)[0]
