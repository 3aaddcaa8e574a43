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

import numpy as np
from scipy.special import expit

from quadclimb.lowlevel.params import ControllerParams
from quadclimb.lowlevel.potentials import ObstacleGeometry, obstacle_geometry

#: m; |u_x - p_k,x| below this counts as "above a flat region of obstacle k".
FLAT_TOL = 1e-9


def _vortex_weights(
    u: np.ndarray,
    ug: np.ndarray,
    nearest: np.ndarray,
    foot_radius: float,
    params: ControllerParams,
    geometry: ObstacleGeometry | None,
) -> tuple[float, np.ndarray, np.ndarray] | None:
    """(side, w (K+1,), diff (K+1,3)) with v~_k = side rho13 w_k (-diff_kz, 0, diff_kx), or None
    when every v~_k is 0."""
    ux, _, uz = u.tolist()
    gx, _, gz = ug.tolist()
    to_goal_x = ux - gx
    # Above the goal and close to it in x: the goal potential alone pulls the foot in.
    if (uz > gz and abs(to_goal_x) < params.rho16) or to_goal_x == 0.0:
        return None
    diff, _, gap = geometry if geometry is not None else obstacle_geometry(u, nearest, foot_radius)
    dx = diff[:, 0]
    # expit(a) = 1 / (1 + exp(-a)), computed without overflow for any distance.
    strength = expit(params.rho14 * (params.rho15 - gap))
    # Rows that are not flat have ||v_k|| = hypot(dx, dz) >= |dx| >= FLAT_TOL, so the maximum()
    # leaves them alone and only keeps the zeroed flat rows from dividing by 0.
    w = (np.abs(dx) >= FLAT_TOL) * strength / np.maximum(np.hypot(dx, diff[:, 2]), FLAT_TOL)
    return (1.0 if to_goal_x > 0.0 else -1.0), w, diff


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
    parts = _vortex_weights(u, ug, nearest, foot_radius, params, geometry)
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
    parts = _vortex_weights(u, ug, nearest, foot_radius, params, geometry)
    if parts is None:
        return np.zeros(3)
    side, w, diff = parts
    # v_k is linear in u - p_k, so sum the weighted offsets once and cross with y_hat after.
    sx, _, sz = (w @ diff).tolist()
    k = side * params.rho13
    return np.array((-k * sz, 0.0, k * sx))


__all__ = ["FLAT_TOL", "vortex_components", "vortex_field"]
