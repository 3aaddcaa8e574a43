"""The vortex field of the appendix (section D): a push that carries the moving foot up and around
the vertical faces of obstacles, where goal attraction and surface repulsion could cancel.

For obstacle k with nearest point p_k to the foot centre u:
    v~_k = rho13 / (1 + exp(rho14 (s_k - rho15))) * sign(u_x - ug_x) v_k / ||v_k||,
    v_k  = (u - p_k) x y_hat = (-(u_z - p_k,z), 0, u_x - p_k,x),
and v~ = sum_k v~_k, a 3-vector in U/m added to -dU/du (the controller maps it to 18-d as J^T v~).

Our readings, where the paper leaves a choice:
- s_k is the gap from the foot's SURFACE, max(||u - p_k|| - foot_radius, 0), the same distance the
  surface potential uses; the direction comes from the centre offset u - p_k.
- "u_x = p_k,x" (the foot is above a flat region of obstacle k, v~_k = 0) is tested with a
  tolerance, |u_x - p_k,x| < FLAT_TOL = 1e-9 m, because nearest points of yawed boxes come out of
  a rotation round trip and differ from u_x by rounding error.
- The ground is obstacle 0: its nearest point is straight below the foot, so u_x = p_0,x and its
  vortex is always zero; likewise for a foot over (or inside) a box's top.
- sign(0) = 0: a foot exactly at the goal's x gets no vortex (there is no side to go around).
- ||v_k|| = 0 only when u_x = p_k,x and u_z = p_k,z, which the flat test already zeroes.

Direction check: a foot in front of a step face (u_x < face x, below the top) has u - p_k =
(-a, 0, 0), v_k = (0, 0, -a); with the goal ahead sign(u_x - ug_x) = -1, so v~_k points +z (up).
Above the front edge, u - p_k = (-a, 0, b) gives v~_k along (b, 0, a): forward and up, around it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from quadclimb.lowlevel.params import ControllerParams
from quadclimb.lowlevel.potentials import ObstacleGeometry, obstacle_geometry

#: m; |u_x - p_k,x| below this counts as "above a flat region of obstacle k".
FLAT_TOL = 1e-9


def _expit(a: float) -> float:
    """scipy.special.expit(a) = 1 / (1 + exp(-a)) for one float: scipy computes exactly this with
    the C library's exp, which math.exp calls too, so the bits are the same; where exp(-a)
    overflows scipy's inf gives 0, and so does this. A call into scipy costs more per control
    step than the K+1 floats."""
    try:
        return 1.0 / (1.0 + math.exp(-a))
    except OverflowError:
        return 0.0


def _vortex_weights(
    u: Sequence[float], ug: Sequence[float], geometry: ObstacleGeometry, params: ControllerParams
) -> tuple[float, np.ndarray, np.ndarray] | None:
    """(side, w (K+1,), diff (K+1,3)) with v~_k = side rho13 w_k (-diff_kz, 0, diff_kx), or None
    when every v~_k is 0. `u`, `ug` as (x, y, z) floats; `geometry` of `u`."""
    ux, _, uz = u
    gx, _, gz = ug
    to_goal_x = ux - gx
    # Above the goal and close to it in x: the goal potential alone pulls the foot in.
    if (uz > gz and abs(to_goal_x) < params.rho16) or to_goal_x == 0.0:
        return None
    diff, rows, gap = geometry.diff, geometry.rows, geometry.gap
    # 1 / (1 + exp(rho14 (s_k - rho15))), without overflow for any distance.
    strength = [_expit(params.rho14 * (params.rho15 - d)) for d in gap]
    norm = np.hypot(diff[:, 0], diff[:, 2]).tolist()  # ||v_k|| (numpy's hypot: math.hypot rounds differently)
    # Rows that are not flat have ||v_k|| = hypot(dx, dz) >= |dx| >= FLAT_TOL, so the max() leaves
    # them alone and only keeps the zeroed flat rows from dividing by 0.
    w = [(1.0 if abs(r[0]) >= FLAT_TOL else 0.0) * s / max(n, FLAT_TOL) for r, s, n in zip(rows, strength, norm)]
    return (1.0 if to_goal_x > 0.0 else -1.0), np.array(w), diff


def vortex_components(
    u: np.ndarray,
    ug: np.ndarray,
    nearest: np.ndarray,
    foot_radius: float,
    params: ControllerParams,
    geometry: ObstacleGeometry | None = None,
) -> np.ndarray:
    """Per-obstacle vortex fields v~_k, (K+1, 3) in U/m (rows in `nearest` order); for logging
    and tests, the controller needs only `vortex_field`.

    `u`, `ug` (3,): foot centre and goal (m); `nearest` (K+1, 3): nearest point on each obstacle
    to `u`, obstacle 0 the ground; `foot_radius` (m); `geometry`: `obstacle_geometry(u, nearest,
    foot_radius)` if already computed.
    """
    out = np.zeros((len(nearest), 3))
    if geometry is None:
        geometry = obstacle_geometry(u, nearest, foot_radius)
    parts = _vortex_weights(u.tolist(), ug.tolist(), geometry, params)
    if parts is not None:
        side, w, diff = parts
        scale = (side * params.rho13) * w
        out[:, 0] = -scale * diff[:, 2]
        out[:, 2] = scale * diff[:, 0]
    return out


def vortex_field(
    u: np.ndarray,
    ug: np.ndarray,
    nearest: np.ndarray,
    foot_radius: float,
    params: ControllerParams,
    geometry: ObstacleGeometry | None = None,
) -> np.ndarray:
    """Total vortex field v~ = sum_k v~_k at the foot centre `u`, (3,) in U/m (its y part is 0).

    Same inputs as `vortex_components`. This is a vector field, not a gradient: it has no
    potential, and the controller adds it to -dU/du.
    """
    if geometry is None:
        geometry = obstacle_geometry(u, nearest, foot_radius)
    xz = vortex_field_xz(u.tolist(), ug.tolist(), geometry, params)
    return np.zeros(3) if xz is None else np.array((xz[0], 0.0, xz[1]))


def vortex_field_xz(
    u: Sequence[float], ug: Sequence[float], geometry: ObstacleGeometry, params: ControllerParams
) -> tuple[float, float] | None:
    """The x and z parts of `vortex_field` on and to Python floats (`u`, `ug` as (x, y, z)
    floats, `geometry` of `u`; the controller sums forces in floats), or None when the field is
    zero."""
    parts = _vortex_weights(u, ug, geometry, params)
    if parts is None:
        return None
    side, w, diff = parts
    # v_k is linear in u - p_k, so sum the weighted offsets once and cross with y_hat after.
    sx, _, sz = (w @ diff).tolist()
    k = side * params.rho13
    return -k * sz, k * sx


__all__ = ["FLAT_TOL", "vortex_components", "vortex_field", "vortex_field_xz"]
