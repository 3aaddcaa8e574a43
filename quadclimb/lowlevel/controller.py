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
    support_jacobian,
    support_margin_grad,
)
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.lowlevel.phases import ActiveTerms, PhaseTracker
from quadclimb.lowlevel.potentials import (
    cg_potential,
    constraint_potential,
    goal_potential,
    obstacle_geometry,
    orientation_potential,
    surface_potential,
)
from quadclimb.lowlevel.vortex import vortex_field
from quadclimb.terrain import Terrain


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
        self.goal = np.asarray(goal, dtype=float)
        self.support = np.array([j for j in range(4) if j != self.foot])
        self._all_feet = np.arange(4)
        self.support_start = np.asarray(feet_start, dtype=float)[self.support].copy()
        self.settings = settings
        self.foot_radius = kinematics.robot.foot_radius
        self.phases = PhaseTracker(params)
        self.step_index = 0
        self.last_terms: ActiveTerms | None = None

    def direction(
        self, omega: np.ndarray, fk: tuple | None = None, nearest: np.ndarray | None = None
    ) -> tuple[np.ndarray, float]:
        """ĝ* (18,) for the measured state Ω, and the support margin ξ (m) it was computed at.
        `fk`: `kin.fk_and_jacobians(omega, with_cg=True)` and `nearest`: the terrain's nearest
        points to the moving foot (K+1, 3), if the caller already has them."""
        p = self.params
        s = self.support
        feet, jac, cg, jcg = fk if fk is not None else self.kin.fk_and_jacobians(omega, with_cg=True)
        xi, dxi_dfeet, dxi_dcg = support_margin_grad(feet[s, :2], cg[:2])
        terms = self.phases.update(self.step_index, xi)
        self.step_index += 1
        self.last_terms = terms

        u = feet[self.foot]
        force = np.zeros(3)  # on the moving foot, U/m
        if terms.goal or terms.surface:
            if nearest is None:
                nearest = self.terrain.nearest_points_single(u)
            geometry = obstacle_geometry(u, nearest, self.foot_radius)  # shared by both terms
            if terms.goal:
                force -= goal_potential(u, self.goal, p)[1]
                force += vortex_field(u, self.goal, nearest, self.foot_radius, p, geometry)
            if terms.surface:
                force -= surface_potential(u, self.goal, nearest, self.foot_radius, p, geometry)[1]
        g = force @ jac[self.foot]  # Jᵀ force, (18,)

        if terms.cg:
            dU_dxi = cg_potential(xi, p)[1]
            if dU_dxi != 0.0:
                dxi = dxi_dfeet.reshape(6) @ jac[s, :2].reshape(6, N_STATE) + dxi_dcg @ jcg[:2]
                g -= dU_dxi * dxi
        g[3:6] -= orientation_potential(omega[3:6], p)[1]

        # During centering the moving foot is still planted, so it is held like a support foot
        # (Φ 18x12): the body shifts over four fixed feet instead of dragging the fourth.
        held = self._all_feet if terms.centering else s
        g_star = project_nullspace(support_jacobian(jac, held), g)
        dUf = constraint_potential(feet[s], self.support_start, p)[1]
        g_star -= dUf.reshape(9) @ jac[s].reshape(9, N_STATE)
        return g_star, xi
