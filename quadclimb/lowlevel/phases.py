"""Which potentials are on at a control step (appendix, opening paragraphs and A-C).

The paper's text contradicts itself here (it uses tau2 both as the minimum and the maximum length
of the centering phase, and tau1 as a CG threshold). We follow its own summary, DESIGN.md's
reading: "lambda's by the position of the CG, tau's by the time elapsed":
- centering phase: at least tau1 and at most tau2 control steps; it ends after tau1 steps once
  xi >= lambda1, or at tau2; goal and surface potentials are off, the CG potential on;
- after it: goal and surface potentials are off whenever xi < lambda1; the CG potential is on
  whenever xi < lambda2.
Concretely, with t = 0, 1, ... the control steps of one move, step t is a centering step iff every
step before it was one and t < tau2 and (t < tau1 or xi_t < lambda1). So the phase spans T steps
with tau1 <= T <= tau2, and tau2 = 0 means no centering at all. Once over it never comes back.

The vortex field follows the goal potential (`ActiveTerms.vortex`): the paper switches goal and
surface off to "in effect stop the motion of the active foot", which only holds if the vortex,
the remaining push on that foot, is off too. Orientation and constraint potentials are always on.
"""

from __future__ import annotations

from typing import NamedTuple

from quadclimb.lowlevel.params import ControllerParams


class ActiveTerms(NamedTuple):
    """Which gated terms are on at one control step."""

    goal: bool  # goal potential U^g
    surface: bool  # surface potential U^s
    cg: bool  # CG potential U^c
    centering: bool  # this step belongs to the initial centering phase

    @property
    def vortex(self) -> bool:
        """The vortex field moves the active foot, so it is on exactly when the goal pull is."""
        return self.goal


_CENTERING = ActiveTerms(goal=False, surface=False, cg=True, centering=True)
# After centering only (foot_on, cg) vary: the four results, built once (one per control step
# otherwise).
_AFTER_CENTERING = {
    (foot_on, cg): ActiveTerms(goal=foot_on, surface=foot_on, cg=cg, centering=False)
    for foot_on in (False, True)
    for cg in (False, True)
}


def active_terms(step_index: int, xi: float, centering_before: bool, params: ControllerParams) -> ActiveTerms:
    """The terms on at control step `step_index` (0 = first step of the move).

    `xi`: support margin now (m, > 0 inside the support triangle). `centering_before`: whether
    the previous step was still a centering step (pass True at step 0). Pure; `PhaseTracker`
    carries `centering_before` from step to step.
    """
    if centering_before and step_index < params.tau2 and (step_index < params.tau1 or xi < params.lambda1):
        return _CENTERING
    return _AFTER_CENTERING[xi >= params.lambda1, xi < params.lambda2]


class PhaseTracker:
    """Phase state of one single-foot move: make a new one per move."""

    __slots__ = ("params", "centering", "_last_step")

    def __init__(self, params: ControllerParams):
        self.params = params
        self.centering = True  # the move starts in the centering phase
        self._last_step = -1

    def update(self, step_index: int, xi: float) -> ActiveTerms:
        """Terms on at `step_index` (strictly increasing from call to call) given margin `xi` (m)."""
        if step_index <= self._last_step:
            raise ValueError(f"step_index must increase: got {step_index} after {self._last_step}")
        self._last_step = step_index
        terms = active_terms(step_index, xi, self.centering, self.params)
        self.centering = terms.centering
        return terms


__all__ = ["ActiveTerms", "PhaseTracker", "active_terms"]
