"""The potential-field controller as a policy for the `FootMove-v0` Gymnasium environment.

`FootMove-v0` (`quadclimb.envs.foot_move`) exposes one single-foot move a control step at a time:
an action is an increment of the 12 servo targets. `PotentialFieldPolicy` returns the increment
the paper's controller would send (`FootMove.policy_delta`: η ĝ* of eq. 3-5, scaled to the
servo speed), so a learned controller and the hand-designed one act through the same interface,
and driving the environment with this policy reproduces `quadclimb move` bit for bit.

The controller needs more than the observation: the terrain's obstacle geometry, where the
support feet started (the constraint potential U^f holds them there) and its own phase (the
centering phase counts control steps). It reads them through one documented handle, the
environment's `move` attribute (the `FootMove` in progress, fresh after every `reset`), and
nothing else; the observation passed in is not needed.

This module imports no simulator: the handle is duck-typed (anything with `.move.policy_delta()`).
The handle lives in the environment's process, so the policy drives an environment of this
process, not the sub-environments of an `AsyncVectorEnv`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from quadclimb.lowlevel.move import FootMove


class PotentialFieldPolicy:
    """`action = policy(observation)` for a `FootMove-v0` environment `env` (wrapped or not).

    Call it exactly once per `env.step`, after `reset` and after every step: the controller keeps
    its phase (a count of control steps) inside the move, as `move_foot` does.
    """

    def __init__(self, env: Any) -> None:
        self.env = env

    @property
    def move(self) -> FootMove:
        """The environment's move in progress (`FootMoveEnv.move`)."""
        return getattr(self.env, "unwrapped", self.env).move

    def __call__(self, observation: np.ndarray | None = None) -> np.ndarray:
        """(12,) rad: the controller's increment of the servo targets for the current state."""
        return self.move.policy_delta()
