"""The appendix's potential functions, each returning its value and its analytic gradient.

Every function is pure and takes plain numpy inputs in the world frame (m, rad): the moving foot's
centre `u` (3,), its goal `ug` (3,), the nearest point on each of the K+1 obstacles to `u`
(`nearest` (K+1, 3), obstacle 0 the ground, as `Terrain.nearest_points_single(u)` gives them),
the support margin `xi` (m), the body angles (roll psi1, pitch psi2, yaw psi3) and the support feet.
Gradients are with respect to exactly those inputs; `controller.py` chains them to the 18-d state
with the kinematic Jacobians (dU/dOmega = J^T dU/du). Values are in potential units U (see
`params.py`). Whether a term is on at all is `phases.py`'s business, not these functions'.

Per-call cost matters (they run every control step), so 3-vector and per-obstacle arithmetic is
done in Python floats (measured ~2x faster than numpy on 3-vectors) and the sums over obstacles
are products with the (K+1, 3) offsets. Inputs must be float numpy arrays (not lists): converting
them would cost more than the maths. The `*_floats` variants take and return Python floats for
the controller, which sums the forces in floats; they are the same operations in the same order.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from quadclimb.lowlevel.params import ControllerParams

# math.exp overflows (OverflowError) above ~709; the CG potential's exponent is clipped here. Only
# a body already far outside its support triangle (xi < -0.35 m at rho9 = 2000) reaches it.
_MAX_EXPONENT = 700.0


def goal_potential(u: np.ndarray, ug: np.ndarray, params: ControllerParams) -> tuple[float, np.ndarray]:
    """U^g = rho1 r - rho2 exp(-rho3 r) + rho4 (u_y - ug_y)^2, r = ||u - ug|| (m).

    Returns (U^g, dU^g/du (3,) in U/m). At r = 0 the norm has no gradient; its two terms then
    contribute zero (the y term's gradient is zero there too).
    """
    value, grad = goal_potential_floats(u.tolist(), ug.tolist(), params)
    return value, np.array(grad)


def goal_potential_floats(
    u: Sequence[float], ug: Sequence[float], params: ControllerParams
) -> tuple[float, tuple[float, float, float]]:
    """`goal_potential` on and to Python floats: `u`, `ug` as (x, y, z) floats, the gradient as
    three floats (the controller sums forces in floats)."""
    ux, uy, uz = u
    gx, gy, gz = ug
    dx, dy, dz = ux - gx, uy - gy, uz - gz
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    well = params.rho2 * math.exp(-params.rho3 * r)
    value = params.rho1 * r - well + params.rho4 * dy * dy
    # d/dr of the radial part, divided by r so it scales the direction vector (u - ug).
    radial = (params.rho1 + params.rho3 * well) / r if r > 0.0 else 0.0
    return value, (radial * dx, radial * dy + 2.0 * params.rho4 * dy, radial * dz)


class ObstacleGeometry(NamedTuple):
    """The foot-to-obstacle quantities both the surface potential and the vortex need; compute
    once per control step with `obstacle_geometry` and pass to both to save the work. Per-obstacle
    scalars are Python floats: with K+1 of a handful, float arithmetic beats numpy calls."""

    diff: np.ndarray  # (K+1, 3) m, u - p_k (an array: the sums over obstacles are products with it)
    rows: list[list[float]]  # the same offsets as floats, [dx, dy, dz] per obstacle
    centre: list[float]  # K+1 floats, m, ||u - p_k|| from the foot centre
    gap: list[float]  # K+1 floats, m, d_k = max(||u - p_k|| - foot_radius, 0) from the foot surface
    signed_gap: list[float]  # K+1 floats, m, ||u - p_k|| - foot_radius (negative when pressed in)


def obstacle_geometry(u: np.ndarray, nearest: np.ndarray, foot_radius: float) -> ObstacleGeometry:
    """Offsets, centre distances and surface gaps from the foot centre `u` (3,) to the nearest
    points `nearest` (K+1, 3) of the K+1 obstacles (ground first); `foot_radius` in m.

    The gap d_k is measured from the foot's surface (DESIGN.md), so it is 0 when the foot touches
    or penetrates obstacle k.
    """
    diff = u - nearest
    rows = diff.tolist()
    # (dx² + dy²) + dz²: the order in which numpy reduces a row of three.
    centre = [math.sqrt(dx * dx + dy * dy + dz * dz) for dx, dy, dz in rows]
    signed = [c - foot_radius for c in centre]
    return ObstacleGeometry(diff, rows, centre, [max(d, 0.0) for d in signed], signed)


def surface_potential(
    u: np.ndarray,
    ug: np.ndarray,
    nearest: np.ndarray,
    foot_radius: float,
    params: ControllerParams,
    geometry: ObstacleGeometry | None = None,
) -> tuple[float, np.ndarray]:
    """U^s = (1 - exp(-rho7 ||u - ug||^2)) sum_k rho5 exp(-rho6 d_k).

    `nearest` (K+1, 3): nearest point on each obstacle (ground included) to the foot centre `u`;
    `foot_radius` (m): d_k is the gap from the foot's surface, max(||u - p_k|| - radius, 0).
    `geometry`: `obstacle_geometry(u, nearest, foot_radius)` if already computed (then `nearest`
    and `foot_radius` are not used).
    Returns (U^s, dU^s/du (3,) in U/m), with dd_k/du = (u - p_k)/||u - p_k||. With
    `params.surface_distance` "clamped" that holds where the foot is clear of obstacle k, and the
    gradient is 0 where it touches or is inside it (d_k is clamped at 0 there); with "signed", d_k
    is ||u - p_k|| - radius unclamped and the gradient holds wherever the centre is outside the box.
    This is the exact gradient of the distance to a convex box (or the ground plane) from a point
    outside it, so the nearest points need no derivative of their own.
    """
    if geometry is None:
        geometry = obstacle_geometry(u, nearest, foot_radius)
    value, grad = surface_potential_floats(u.tolist(), ug.tolist(), geometry, params)
    return value, np.array(grad)


def surface_potential_floats(
    u: Sequence[float], ug: Sequence[float], geometry: ObstacleGeometry, params: ControllerParams
) -> tuple[float, tuple[float, float, float]]:
    """`surface_potential` on and to Python floats: `u`, `ug` as (x, y, z) floats, `geometry` of
    `u`, the gradient as three floats."""
    ux, uy, uz = u
    gx, gy, gz = ug
    dx, dy, dz = ux - gx, uy - gy, uz - gz
    fade_exp = math.exp(-params.rho7 * (dx * dx + dy * dy + dz * dz))
    fade = 1.0 - fade_exp

    diff, centre = geometry.diff, geometry.centre
    if params.surface_distance == "signed":
        # Unclamped, the push is continuous through contact; only a foot centre inside a box
        # (centre 0: no direction) gets none.
        distances = geometry.signed_gap
        active = [c > 0.0 for c in centre]
    else:
        distances = geometry.gap
        active = [d > 0.0 for d in distances]
    # numpy's exp (not math.exp, which rounds differently); rho5 is applied to the sums.
    decay = np.exp([-params.rho6 * d for d in distances]).tolist()
    total = params.rho5 * sum(decay)  # builtin sum of K+1 floats: 4x cheaper than .sum()
    # d/du of rho5 exp(-rho6 d_k) = -rho6 rho5 decay_k (u - p_k)/||u - p_k||, only where active.
    # Where active, centre > 0; the 1e-300 only keeps the inactive rows from dividing by 0, and
    # is below rounding for every other row.
    weights = [(1.0 if a else 0.0) * e / (c + 1e-300) for a, e, c in zip(active, decay, centre)]
    wx, wy, wz = (np.array(weights) @ diff).tolist()
    a = 2.0 * params.rho7 * fade_exp * total
    b = -params.rho6 * params.rho5 * fade
    return fade * total, (a * dx + b * wx, a * dy + b * wy, a * dz + b * wz)


def cg_potential(xi: float, params: ControllerParams) -> tuple[float, float]:
    """U^c = exp(-rho9 min(xi, rho8)); `xi` is the signed support margin (m, > 0 inside).

    Returns (U^c, dU^c/dxi in U/m): -rho9 exp(-rho9 xi) for xi < rho8, 0 for xi >= rho8 (the
    potential is flat there; at xi == rho8 the one-sided gradient from above is taken).
    """
    xi = float(xi)
    if xi < params.rho8:
        value = math.exp(min(-params.rho9 * xi, _MAX_EXPONENT))
        return value, -params.rho9 * value
    return math.exp(-params.rho9 * params.rho8), 0.0


def orientation_potential(rpy: np.ndarray, params: ControllerParams) -> tuple[float, np.ndarray]:
    """U^o = rho10 (1 - cos psi1) + rho11 (1 - cos psi3) [+ pitch_weight (1 - cos psi2)].

    `rpy` = (roll psi1, pitch psi2, yaw psi3) in rad. The pitch term is DESIGN.md's named deviation
    (`params.pitch_weight`, 0 = the paper). Returns (U^o, dU^o/d(psi1, psi2, psi3) (3,) in U/rad).
    """
    roll, pitch, yaw = rpy.tolist()
    w_roll, w_pitch, w_yaw = params.rho10, params.pitch_weight, params.rho11
    value = w_roll * (1.0 - math.cos(roll)) + w_pitch * (1.0 - math.cos(pitch)) + w_yaw * (1.0 - math.cos(yaw))
    return value, np.array(orientation_gradient_floats(roll, pitch, yaw, params))


def orientation_gradient_floats(
    roll: float, pitch: float, yaw: float, params: ControllerParams
) -> tuple[float, float, float]:
    """dU^o/d(psi1, psi2, psi3) of `orientation_potential` as three floats, without its value."""
    return params.rho10 * math.sin(roll), params.pitch_weight * math.sin(pitch), params.rho11 * math.sin(yaw)


def constraint_potential(
    support_feet: np.ndarray, support_feet0: np.ndarray, params: ControllerParams
) -> tuple[float, np.ndarray]:
    """U^f = rho12 sum_j ||u^j - u^j_0||^2 over the three support feet.

    `support_feet` (3, 3): their world positions now; `support_feet0` (3, 3): at the start of the
    move (m). Returns (U^f, dU^f/d support_feet (3, 3) in U/m).
    """
    diff = support_feet - support_feet0
    return params.rho12 * float(np.vdot(diff, diff)), (2.0 * params.rho12) * diff


def constraint_gradient(
    support_feet: Sequence[Sequence[float]], support_feet0: Sequence[Sequence[float]], params: ControllerParams
) -> np.ndarray:
    """dU^f/d support_feet of `constraint_potential`, flat (9,), without its value (the controller
    needs only the gradient). The feet as three (x, y, z) rows of floats (lists or arrays); the
    same differences and products as `constraint_potential`'s, in floats."""
    k = 2.0 * params.rho12
    return np.array([k * (x - x0) for row, row0 in zip(support_feet, support_feet0) for x, x0 in zip(row, row0)])


__all__ = [
    "cg_potential",
    "constraint_gradient",
    "constraint_potential",
    "goal_potential_floats",
    "orientation_gradient_floats",
    "surface_potential_floats",
    "goal_potential",
    "orientation_potential",
    "ObstacleGeometry",
    "obstacle_geometry",
    "surface_potential",
]
