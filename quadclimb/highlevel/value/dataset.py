"""Labelled data of the value fit: tuples (s_i, a*_i, a_i) as feature rows, and unlabelled
transitions for TD (package docstring: the data, and feature standardisation)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

_CONSTANT_RTOL = 1e-12  # a column whose std is below this fraction of its magnitude is constant
_SAME_STATE_RTOL, _SAME_STATE_ATOL = 1e-9, 1e-12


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


def freeze_array(obj: Any, name: str, arr: np.ndarray) -> None:
    arr.setflags(write=False)
    object.__setattr__(obj, name, arr)


class BellmanRows(NamedTuple):
    """One row per distinct state (sorted by `state_id`): the inputs of the Bellman term."""

    state_id: np.ndarray  # (n,) int
    phi_s: np.ndarray  # (n, F) φ(s)
    phi_next_opt: np.ndarray  # (n, F) φ(F(s, a*))
    r_opt: np.ndarray  # (n,) R(s, a*), reward units
    future_next_opt: np.ndarray  # (n, F) what V̂ is bootstrapped from: φ(F(s, a*)), or 0 if terminal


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
        done_opt, done_sub: (m,) bool, whether F(s_i, a*_i), F(s_i, a_i) is terminal (the goal
            reached or the move failed): the search gives such a successor no future value, and
            the fit bootstraps nothing from it (`future_next_opt`, `future_next_sub`). None (labels
            from before they recorded it) means no successor is terminal.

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
    done_opt: np.ndarray | None = None
    done_sub: np.ndarray | None = None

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
        done = {}
        for name in ("done_opt", "done_sub"):
            raw = getattr(self, name)
            if raw is None:
                done[name] = np.zeros(m, dtype=bool)
                continue
            arr = np.asarray(raw)
            if arr.shape != (m,) or arr.dtype.kind not in "bui" or not np.all((arr == 0) | (arr == 1)):
                raise ValueError(f"{owner}.{name}: expected ({m},) booleans, got shape {arr.shape} dtype {arr.dtype}")
            done[name] = arr.astype(bool)
        if not np.all(done["done_opt"] == done["done_opt"][ref]):
            i = int(np.flatnonzero(done["done_opt"] != done["done_opt"][ref])[0])
            raise ValueError(f"{owner}.done_opt: tuple {i} disagrees with tuple {ref[i]} of the same state")
        for name, arr in {**mats, **vecs, **done}.items():
            freeze_array(self, name, arr)
        freeze_array(self, "state_id", state_id)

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

    @property
    def future_next_opt(self) -> np.ndarray:
        """(m, F) what V̂ of F(s_i, a*_i) is bootstrapped from: its features, or 0 when terminal."""
        return np.where(self.done_opt[:, None], 0.0, self.phi_next_opt)

    @property
    def future_next_sub(self) -> np.ndarray:
        """(m, F) the same for F(s_i, a_i)."""
        return np.where(self.done_sub[:, None], 0.0, self.phi_next_sub)

    @property
    def fixed_by_reward(self) -> np.ndarray:
        """(m,) bool: both successors terminal, so the margin is R*_i - R_i whatever θ is (no
        value function can order such a pair; the QP leaves it out of δ)."""
        return self.done_opt & self.done_sub

    def distinct(self) -> BellmanRows:
        """The per-state rows of the Bellman term (footnote 8: distinct s_i only), sorted by id."""
        ids, first = np.unique(self.state_id, return_index=True)
        return BellmanRows(ids, self.phi_s[first], self.phi_next_opt[first], self.r_opt[first], self.future_next_opt[first])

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
            freeze_array(self, name, arr)
        freeze_array(self, "done", raw_done.astype(bool))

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


