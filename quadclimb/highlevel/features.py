"""State features φ(s) of the footstep planner, for the linear value V̂(s) = θᵀφ(s) (paper IV-B).

A planner state s is the robot's 18-d state Ω on a terrain, the goal line x = goal_x, and which
foot moves next (paper footnote 5: the crawl order is fixed, so the next foot is part of the
state). The three other feet form the supporting triangle (they stay put while it moves).

Features, in the order of `FEATURE_NAMES` (units in brackets):

Paper section IV-B, items (1)-(10):
  (1)  cg_to_goal            goal_x - CG x [m]; signed, keeps decreasing past the goal.
  (2)  feet_to_goal_mean     mean over the four feet of goal_x - foot x [m].
  (3)  one_minus_cos_roll, one_minus_cos_pitch, one_minus_cos_yaw   1 - cos ψ1..ψ3 [-].
  (4)  max_knee              largest of the four knee angles [rad] (knee > 0 bends down).
  (5)  roughness_lf..rr      footnote 6, per foot: Gaussian-weighted sum of |∇h|² over a patch
                             centred at the foot's xy [-] (gradient of a height is m/m).
  (6)  curvature_lf..rr      footnote 7, per foot: Gaussian-weighted sum of the signed Laplacian
                             h_xx + h_yy over the same patch [1/m].
  (7)  foot_height_range     max minus min foot-centre z [m].
  (8)  support_area          area of the supporting triangle, xy projection [m²].
  (9)  support_inradius      radius of its inscribed circle, 2·area/perimeter (xy) [m].
  (10) dist_lf_rf, dist_lf_lr, dist_lf_rr, dist_rf_lr, dist_rf_rr, dist_lr_rr
                             3-d distances between foot centres [m].
Ours (not numbered in the paper):
  next_lf, next_rf, next_lr, next_rr   one-hot of the next foot: footnote 5 says the state
                             includes it, but not how a linear value should see it.
  bias                       constant 1.0, last, so θ has an intercept.

Terrain patches (items 5-6). h(x, y) is piecewise constant (boxes on the ground), so its true
gradient is zero or a line impulse; we take central finite differences on a world-aligned square
grid, which turns a step edge into a band one or two grid cells wide. The patch nodes are
k·ROUGHNESS_SPACING, |k| ≤ ROUGHNESS_HALF_WIDTH / ROUGHNESS_SPACING, around the foot's xy, and
h is sampled one extra spacing around them for the central differences:
  h_x ≈ (h(x+d) - h(x-d)) / 2d,   h_xx ≈ (h(x+d) - 2 h(x) + h(x-d)) / d²   (likewise in y).
Weights exp(-r² / 2σ²) over the patch nodes, normalised to sum 1, so both features are
weighted means: a foot on a flat top or the ground gives exactly 0; an edge farther than
half-width + spacing (2.5 cm) from the foot does not count. Magnitudes for a 4 cm step edge
inside the patch: |∇h|² ≈ (0.04 / 0.01)² = 16 at the edge nodes, the Laplacian ±0.04 / d² = ±1600
1/m, so a value fit should scale its features. The Laplacian is signed, as footnote 7 says "sum of
the second derivatives": positive on the low side of an edge (concave up at the foot of a step),
negative on the high side (convex rim), so a foot just in front of a step reads > 0 and a foot on
top just behind its rim reads < 0. Both are invariant under grid rotation only up to
discretisation (|∇h|² and the Laplacian are rotation invariant; the grid is not). As a foot
slides past an edge the values change in steps of one spacing, and an edge lying exactly on a
grid node counts as top (`Terrain.height` footprints are closed), so a foot 1 cm in front of a
face and one 1 cm behind its rim differ by one column; off the grid they mirror exactly.

The patch is centred at every foot: planner states are taken between moves, with all four feet
down. All feet's grid points go to one `Terrain.height` call.

Cost (measured while a training run held both cores, so noisy): `feature_vector` 110-130 µs with
0-3 boxes in the best runs, 90-107 µs with `feet` given (FK and the CG are ~20 µs each, the
terrain patches 26-44 µs); `feature_matrix` 56-72 µs per state. A planner move takes 0.1-0.4 s
of simulation, so features are never the bottleneck.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from quadclimb.kinematics import Kinematics, get_kinematics
from quadclimb.robot import LEG_NAMES, RobotModel
from quadclimb.terrain import Terrain

N_FEET = 4

# Terrain patch under each foot (footnotes 6-7). The half-width spans the foot's footprint and a
# little around it (foot radius 8 mm); σ weights the ground right under the foot most.
ROUGHNESS_HALF_WIDTH = 0.02  # m, half side of the square patch of grid nodes
ROUGHNESS_SPACING = 0.005  # m, grid spacing d (also the finite-difference step)
ROUGHNESS_SIGMA = 0.01  # m, Gaussian weight's standard deviation

FOOT_PAIRS: tuple[tuple[int, int], ...] = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))

FEATURE_NAMES: tuple[str, ...] = (
    "cg_to_goal",  # (1)
    "feet_to_goal_mean",  # (2)
    "one_minus_cos_roll",  # (3)
    "one_minus_cos_pitch",
    "one_minus_cos_yaw",
    "max_knee",  # (4)
    *(f"roughness_{n}" for n in LEG_NAMES),  # (5)
    *(f"curvature_{n}" for n in LEG_NAMES),  # (6)
    "foot_height_range",  # (7)
    "support_area",  # (8)
    "support_inradius",  # (9)
    *(f"dist_{LEG_NAMES[i]}_{LEG_NAMES[j]}" for i, j in FOOT_PAIRS),  # (10)
    *(f"next_{n}" for n in LEG_NAMES),  # ours: footnote 5's next foot, one-hot
    "bias",  # ours
)
N_FEATURES = len(FEATURE_NAMES)

# Column slices of the feature vector, by group.
_I_CG, _I_FEET_GOAL = 0, 1
_S_ORIENT = slice(2, 5)
_I_KNEE = 5
_S_ROUGH = slice(6, 10)
_S_CURV = slice(10, 14)
_I_RANGE, _I_AREA, _I_INRADIUS = 14, 15, 16
_S_DIST = slice(17, 23)
_S_NEXT = slice(23, 27)
_I_BIAS = 27
assert FEATURE_NAMES[_I_BIAS] == "bias" and N_FEATURES == 28
assert FEATURE_NAMES[_S_DIST.start] == "dist_lf_rf" and FEATURE_NAMES[_S_NEXT.start] == "next_lf"

_KNEE_COLUMNS = slice(8, 18, 3)  # Ω[6 + 3 leg + 2]: knee is each leg's third joint
# Supporting triangle: the three feet other than the next one, in index order.
SUPPORT_FEET: tuple[tuple[int, int, int], ...] = tuple(
    tuple(f for f in range(N_FEET) if f != n) for n in range(N_FEET)  # type: ignore[misc]
)
_SUPPORT = np.array(SUPPORT_FEET)
_PAIR_I = np.array([p[0] for p in FOOT_PAIRS])
_PAIR_J = np.array([p[1] for p in FOOT_PAIRS])


def _patch_grid() -> tuple[np.ndarray, np.ndarray, int]:
    """Sampling offsets (S², 2) m on an S x S grid, S = 2n + 3 (patch nodes plus a one-node rim
    for central differences), indexed [ix, iy]; normalised weights (2n+1, 2n+1) of the patch
    nodes; S."""
    n = int(round(ROUGHNESS_HALF_WIDTH / ROUGHNESS_SPACING))
    k = np.arange(-(n + 1), n + 2) * ROUGHNESS_SPACING
    gx, gy = np.meshgrid(k, k, indexing="ij")
    offsets = np.stack([gx.ravel(), gy.ravel()], axis=1)
    r2 = gx[1:-1, 1:-1] ** 2 + gy[1:-1, 1:-1] ** 2
    w = np.exp(-r2 / (2.0 * ROUGHNESS_SIGMA**2))
    w /= w.sum()
    offsets.setflags(write=False)
    w.setflags(write=False)
    return offsets, w, k.size


PATCH_OFFSETS, PATCH_WEIGHTS, _S = _patch_grid()
_W_FLAT = PATCH_WEIGHTS.ravel()


def terrain_patch_features(terrain: Terrain, feet_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Roughness (footnote 6) and curvature (footnote 7) of the terrain under each foot.

    Args:
        terrain: the terrain; its `height` is called once for all feet and grid points.
        feet_xy: (..., 2) m foot-centre xy (any leading shape, e.g. (4, 2) or (M, 4, 2)).

    Returns:
        roughness (...,) Gaussian-weighted mean of |∇h|² [-] and curvature (...,) Gaussian-
        weighted mean of the signed Laplacian h_xx + h_yy [1/m], by central differences with
        step ROUGHNESS_SPACING (module docstring).
    """
    feet_xy = np.asarray(feet_xy, dtype=float)
    lead = feet_xy.shape[:-1]
    pts = (feet_xy.reshape(-1, 1, 2) + PATCH_OFFSETS).reshape(-1, 2)
    h = terrain.height(pts).reshape(-1, _S, _S)
    c = h[:, 1:-1, 1:-1]
    xp, xm = h[:, 2:, 1:-1], h[:, :-2, 1:-1]
    yp, ym = h[:, 1:-1, 2:], h[:, 1:-1, :-2]
    gx = xp - xm
    gy = yp - ym
    g2 = (gx * gx + gy * gy).reshape(-1, _W_FLAT.size) @ _W_FLAT
    g2 *= 1.0 / (2.0 * ROUGHNESS_SPACING) ** 2
    lap = (xp + xm + yp + ym - 4.0 * c).reshape(-1, _W_FLAT.size) @ _W_FLAT
    lap *= 1.0 / ROUGHNESS_SPACING**2
    return g2.reshape(lead), lap.reshape(lead)


def _fill(
    out: np.ndarray,
    terrain: Terrain,
    goal_x: np.ndarray | float,
    cg_x: np.ndarray,
    rpy: np.ndarray,
    knees: np.ndarray,
    feet: np.ndarray,
    next_foot: np.ndarray,
) -> None:
    """Write the features of M states into out (M, N_FEATURES). cg_x (M,), rpy (M, 3),
    knees (M, 4), feet (M, 4, 3), next_foot (M,) int."""
    m = out.shape[0]
    out[:, _I_CG] = goal_x - cg_x
    out[:, _I_FEET_GOAL] = goal_x - feet[:, :, 0].mean(axis=1)
    out[:, _S_ORIENT] = 1.0 - np.cos(rpy)
    out[:, _I_KNEE] = knees.max(axis=1)
    out[:, _S_ROUGH], out[:, _S_CURV] = terrain_patch_features(terrain, feet[:, :, :2])
    z = feet[:, :, 2]
    out[:, _I_RANGE] = z.max(axis=1) - z.min(axis=1)
    # Supporting triangle a, b, c in the xy plane.
    tri = feet[np.arange(m)[:, None], _SUPPORT[next_foot], :2]  # (M, 3, 2)
    e = tri[:, [1, 2, 0]] - tri  # edges ab, bc, ca
    area = 0.5 * np.abs(e[:, 0, 0] * e[:, 2, 1] - e[:, 0, 1] * e[:, 2, 0])
    perimeter = np.sqrt((e * e).sum(axis=2)).sum(axis=1)
    out[:, _I_AREA] = area
    # A degenerate triangle (coincident feet) has no inscribed circle: radius 0, not NaN.
    out[:, _I_INRADIUS] = np.divide(2.0 * area, perimeter, out=np.zeros(m), where=perimeter > 0.0)
    d = feet[:, _PAIR_I] - feet[:, _PAIR_J]
    out[:, _S_DIST] = np.sqrt((d * d).sum(axis=2))
    out[:, _S_NEXT] = 0.0
    out[np.arange(m), _S_NEXT.start + next_foot] = 1.0
    out[:, _I_BIAS] = 1.0


def _check_next_foot(next_foot: object) -> int:
    if isinstance(next_foot, (bool, np.bool_)) or not isinstance(next_foot, (int, np.integer)):
        raise ValueError(f"next_foot must be an int foot index 0..3 (LF, RF, LR, RR), got {next_foot!r}")
    if not 0 <= int(next_foot) < N_FEET:
        raise ValueError(f"next_foot must be 0..3 (LF, RF, LR, RR), got {next_foot}")
    return int(next_foot)


def feature_vector(
    kin: Kinematics | RobotModel,
    terrain: Terrain,
    goal_x: float,
    omega: np.ndarray,
    next_foot: int,
    feet: np.ndarray | None = None,
) -> np.ndarray:
    """φ(s) (N_FEATURES,) in the order of FEATURE_NAMES (units in the module docstring).

    Args:
        kin: `get_kinematics(robot)` (a RobotModel is accepted and looked up in the cache).
        terrain: the terrain the robot stands on.
        goal_x: m, the goal line x = goal_x.
        omega: (18,) Ω = base x, y, z, roll, pitch, yaw, 12 joints (m, rad). The CG, the body
            angles and the knees always come from it.
        next_foot: the foot that moves next, 0..3 = LF, RF, LR, RR.
        feet: optional (4, 3) m world foot centres, if the caller already has them (e.g. the
            simulator's); otherwise forward kinematics of `omega`.
    """
    omega = np.asarray(omega, dtype=float)
    if omega.shape != (18,):
        raise ValueError(f"omega must have shape (18,), got {omega.shape}")
    nf = _check_next_foot(next_foot)
    k = get_kinematics(kin)
    if feet is None:
        feet = k.foot_positions(omega)
    else:
        feet = np.asarray(feet, dtype=float)
        if feet.shape != (N_FEET, 3):
            raise ValueError(f"feet must have shape (4, 3), got {feet.shape}")
    cg = k.center_of_gravity(omega)
    out = np.empty((1, N_FEATURES))
    _fill(
        out, terrain, float(goal_x), cg[None, 0], omega[None, 3:6], omega[None, _KNEE_COLUMNS],
        feet[None], np.array([nf]),
    )  # fmt: skip
    return out[0]


def feature_matrix(
    kin: Kinematics | RobotModel,
    terrain: Terrain,
    goal_x: float | np.ndarray,
    omegas: np.ndarray,
    next_feet: Sequence[int] | np.ndarray,
    feet: np.ndarray | None = None,
) -> np.ndarray:
    """φ of M states on one terrain, (M, N_FEATURES); row i equals `feature_vector` of state i.

    `goal_x` is a scalar or (M,) m; `omegas` (M, 18); `next_feet` (M,) foot indices 0..3;
    `feet` optional (M, 4, 3) m. Forward kinematics and the CG run per state; the terrain
    patches (one `Terrain.height` call for all M x 4 feet) and the geometry are batched.
    """
    omegas = np.asarray(omegas, dtype=float)
    if omegas.ndim != 2 or omegas.shape[1] != 18:
        raise ValueError(f"omegas must have shape (M, 18), got {omegas.shape}")
    m = omegas.shape[0]
    nf = np.array([_check_next_foot(n) for n in next_feet], dtype=int)
    if nf.shape != (m,):
        raise ValueError(f"next_feet must have {m} entries, got {nf.shape[0]}")
    goal = np.asarray(goal_x, dtype=float)
    if goal.shape not in ((), (m,)):
        raise ValueError(f"goal_x must be a scalar or shape ({m},), got {goal.shape}")
    k = get_kinematics(kin)
    if feet is None:
        feet = np.array([k.foot_positions(o) for o in omegas]).reshape(m, N_FEET, 3)
    else:
        feet = np.asarray(feet, dtype=float)
        if feet.shape != (m, N_FEET, 3):
            raise ValueError(f"feet must have shape ({m}, 4, 3), got {feet.shape}")
    cg_x = np.array([k.center_of_gravity(o)[0] for o in omegas], dtype=float).reshape(m)
    out = np.empty((m, N_FEATURES))
    if m:
        _fill(out, terrain, goal, cg_x, omegas[:, 3:6], omegas[:, _KNEE_COLUMNS], feet, nf)
    return out


def features_dict(
    kin: Kinematics | RobotModel,
    terrain: Terrain,
    goal_x: float,
    omega: np.ndarray,
    next_foot: int,
    feet: np.ndarray | None = None,
) -> dict[str, float]:
    """`feature_vector` as {name: value} in FEATURE_NAMES order, for logs and plan files."""
    return dict(zip(FEATURE_NAMES, feature_vector(kin, terrain, goal_x, omega, next_foot, feet).tolist()))
