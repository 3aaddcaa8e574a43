"""The potential-field controller of one single-foot move (paper section III, eq. 2-5).

Each control step, from the measured 18-d state Ω:
1. forward kinematics gives the four feet, their Jacobians, the CG and its Jacobian (one pass);
2. the phase logic (`phases.py`) says which gated terms are on, from the step count and ξ;
3. the force on the moving foot, -∇_u(U^g + U^s) + ṽ, maps to 18-d through Jᵀ (the vortex
   "by multiplying by the Jacobian", appendix D); the CG potential's gradient comes through
   ∂ξ/∂Ω, the orientation potential's straight from the Euler angles;
4. the sum ĝ is projected onto the nullspace of Φᵀ (eq. 5) so the support feet stay put (during
   the centering phase the moving foot is still on the ground and is held too: Φ is 18x12);
5. the constraint potential's gradient is added after the projection (see below);
6. the 12 joint components of ĝ* are the direction the servo targets move in (footnote 1).

Why U^f comes after the projection: ∇_Ω U^f = Σ_j J_jᵀ ∂U^f/∂u^j is a combination of Φ's
columns, so projecting it onto the nullspace of Φᵀ removes it exactly — it would never act. The
paper keeps U^f "because of errors in the linearization used by the nullspace projection", i.e.
as a correction the projection must not cancel, which is what adding it afterwards does.

U^f is evaluated at the measured state, as the appendix writes it. We also tried it at the
commanded configuration (measured body, servo targets), which sees the servos' lag as support-foot
error: it fought every body shift, sank the body 1.5 cm and rolled it 8 degrees during a 5 cm
flat stride, and reached 23 of the 26 training moves against 26 of 26 at the measured state
(hand-set parameters, noise-free).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadclimb.kinematics import (
    N_STATE,
    Kinematics,
    project_nullspace,
    support_margin_grad_of_points,
)
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.lowlevel.phases import ActiveTerms, PhaseTracker
from quadclimb.lowlevel.potentials import (
    cg_potential,
    constraint_gradient,
    goal_potential_floats,
    obstacle_geometry,
    orientation_gradient_floats,
    surface_potential_floats,
)
from quadclimb.lowlevel.vortex import vortex_field_xz
from quadclimb.terrain import Terrain

_ZEROS_12 = (0.0,) * 12


@dataclass(frozen=True)
class ControllerSettings:
    """Controller constants that the paper leaves open and policy search does not touch."""

    # rad of servo target per unit of ĝ*: the paper gives no step size. DESIGN.md measured that
    # 0.003-0.006 works and 0.012 makes the support feet slip. Targets accumulate
    # (targets += η ĝ*), which realises the intended body shift, unlike measured q + η ĝ*.
    step_size: float = 0.004


class FootController:
    """Per-move controller state: the moving foot, its goal, the support feet's start positions
    and the phase tracker. Make one per move; call `direction(omega)` once per control step."""

    def __init__(
        self,
        kinematics: Kinematics,
        terrain: Terrain,
        params: ControllerParams,
        foot: int,
        goal: np.ndarray,
        feet_start: np.ndarray,
        settings: ControllerSettings = ControllerSettings(),
    ):
        self.kin = kinematics
        self.terrain = terrain
        self.params = params
        self.foot = int(foot)
        self.goal = goal
        self.support = np.array([j for j in range(4) if j != self.foot])
        self._support_list = self.support.tolist()
        # Rows of the (12, 18) stacked foot Jacobians: the support feet's xyz (Φ's columns and
        # U^f's chain rule) and their xy (ξ's chain rule).
        self._support_rows = np.array([3 * j + r for j in self._support_list for r in range(3)])
        self._support_xy_rows = np.array([3 * j + r for j in self._support_list for r in range(2)])
        self.support_start = np.asarray(feet_start, dtype=float)[self.support].copy()
        self.settings = settings
        self.foot_radius = kinematics.robot.foot_radius
        self.phases = PhaseTracker(params)
        self.step_index = 0
        self.last_terms: ActiveTerms | None = None

    # The goal and the support feet's start are also kept as Python floats, which the potentials
    # take; properties keep the two forms together when a caller replaces one (`FootMove.fork`
    # sets the goal of a copy).
    @property
    def goal(self) -> np.ndarray:
        """(3,) m, the moving foot's goal."""
        return self._goal

    @goal.setter
    def goal(self, value: np.ndarray) -> None:
        self._goal = np.asarray(value, dtype=float)
        self._goal_xyz = self._goal.tolist()

    @property
    def support_start(self) -> np.ndarray:
        """(3, 3) m, the support feet's positions at the start of the move."""
        return self._support_start

    @support_start.setter
    def support_start(self, value: np.ndarray) -> None:
        self._support_start = np.asarray(value, dtype=float)
        self._support_start_rows = self._support_start.tolist()

    def direction(
        self, omega: np.ndarray, fk: tuple | None = None, nearest: np.ndarray | None = None
    ) -> tuple[np.ndarray, float]:
        """ĝ* (18,) for the measured state Ω, and the support margin ξ (m) it was computed at.
        `fk`: `kin.fk_and_jacobians(omega, with_cg=True)` and `nearest`: the terrain's nearest
        points to the moving foot (K+1, 3), if the caller already has them."""
        p = self.params
        feet, jac, cg, jcg = fk if fk is not None else self.kin.fk_and_jacobians(omega, with_cg=True)
        feet_list = feet.tolist()
        s0, s1, s2 = self._support_list
        a, b, c = feet_list[s0], feet_list[s1], feet_list[s2]
        cx, cy, _ = cg.tolist()
        xi, dxi_dfeet, dxi_dcg = support_margin_grad_of_points(a, b, c, cx, cy)
        terms = self.phases.update(self.step_index, xi)
        self.step_index += 1
        self.last_terms = terms

        # The force on the moving foot (U/m) is summed in Python floats: the same IEEE additions
        # as on a 3-vector, without the numpy calls.
        fx = fy = fz = 0.0
        if terms.goal or terms.surface:
            if nearest is None:
                nearest = self.terrain.nearest_points_single(feet[self.foot])
            u, ug = feet_list[self.foot], self._goal_xyz
            geometry = obstacle_geometry(feet[self.foot], nearest, self.foot_radius)  # shared by both terms
            if terms.goal:
                gx, gy, gz = goal_potential_floats(u, ug, p)[1]
                fx, fy, fz = fx - gx, fy - gy, fz - gz
                vortex = vortex_field_xz(u, ug, geometry, p)
                # A zero vortex adds +0.0 (what adding np.zeros(3) did).
                vx, vz = (0.0, 0.0) if vortex is None else vortex
                fx, fy, fz = fx + vx, fy + 0.0, fz + vz
            if terms.surface:
                sx, sy, sz = surface_potential_floats(u, ug, geometry, p)[1]
                fx, fy, fz = fx - sx, fy - sy, fz - sz
        g = np.array((fx, fy, fz)) @ jac[self.foot]  # Jᵀ force, (18,)

        jac_rows = jac.reshape(12, N_STATE)  # row 3i + xyz: ∇_Ω of foot i's coordinate
        if terms.cg:
            dU_dxi = cg_potential(xi, p)[1]
            if dU_dxi != 0.0:
                dxi = dxi_dfeet @ jac_rows[self._support_xy_rows] + dxi_dcg @ jcg[:2]
                g -= dU_dxi * dxi
        # The Euler-angle gradient as a whole 18-vector: subtracting +0.0 elsewhere leaves g as it
        # is, so this is `g[3:6] -= dU^o` in one operation.
        o_roll, o_pitch, o_yaw = orientation_gradient_floats(*omega[3:6].tolist(), p)
        g -= np.array((0.0, 0.0, 0.0, o_roll, o_pitch, o_yaw, *_ZEROS_12))

        # During centering the moving foot is still planted, so it is held like a support foot
        # (Φ 18x12): the body shifts over four fixed feet instead of dragging the fourth.
        jac_support = jac_rows[self._support_rows]  # (9, 18)
        phi = jac_rows.T if terms.centering else jac_support.T
        g_star = project_nullspace(phi, g)
        dUf = constraint_gradient((a, b, c), self._support_start_rows, p)
        g_star -= dUf @ jac_support
        return g_star, xi
