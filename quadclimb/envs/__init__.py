"""Gymnasium environments of the two levels of the hierarchy (paper sections III and IV).

- `quadclimb/FootstepClimb-v0` (`footstep.FootstepClimbEnv`): the footstep MDP, one footstep
  per step, `Discrete(15)` placements of the next foot.
- `quadclimb/FootMove-v0` (`foot_move.FootMoveEnv`): one single-foot move, one 60 Hz control
  step per step, actions the servo-target increments; `lowlevel.PotentialFieldPolicy` is the
  paper's controller acting through it.

`import quadclimb` registers both (with entry-point strings, so it imports neither module), e.g.
`gymnasium.make("quadclimb/FootstepClimb-v0", obstacle="step4cm")`; `scripts/gym_example.py`
runs one.
"""

from quadclimb.envs.foot_move import FootMoveEnv
from quadclimb.envs.footstep import OBSERVATION_NAMES, FootstepClimbEnv

__all__ = ["OBSERVATION_NAMES", "FootMoveEnv", "FootstepClimbEnv"]
