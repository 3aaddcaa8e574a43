"""`quadclimb/FootMove-v0`: one single-foot move (section III) at the controller's 60 Hz.

The task is `quadclimb move`'s (the same options, the same start, goal and noise: built by
`lowlevel.inspect.build_task` and `lowlevel.rollout.WorldPool`): move one foot to a goal while
the other three stay put. One step is one control step of `lowlevel.move.FootMove`.

- Action, a float64 Box of 12: the increment of the 12 servo targets (rad, joints leg by leg:
  hip yaw, hip pitch, knee of LF, RF, LR, RR), bounded by the servo speed per control step
  (`FootMove.max_delta` = 5 rad/s x 1/60 s). Targets are clipped to the joint limits; an entry
  beyond the bound is clipped to it (as `FootMove.step` does).
- Observation, a float64 Box of 43: `World.state36()` (Ω = base x, y, z, roll, pitch, yaw, 12
  joints, then dΩ/dt; m, rad, m/s, rad/s) [0:36], the foot's goal (world, m, the foot centre)
  [36:39], the moving foot's one-hot (LF, RF, LR, RR) [39:43]. Slices: `OBS_STATE`, `OBS_GOAL`,
  `OBS_FOOT`.
- Reward: the low-level move reward (`move.move_reward`: parts `time`, `face_proximity`,
  `failure`), split over the steps so that an episode's rewards sum to the move's
  `MoveOutcome.reward.total` (to float rounding): every step pays the time part of one control
  step (-`RewardWeights.time` x 1/60 s); the last step pays the rest of every part — its own time
  share, the face-proximity cost (from the closest pass of the whole move) and the failure
  penalty. `info["reward_parts"]` is each step's share; the last step's info also has the move's
  own `move_reward` and `move_reward_parts`.
- End: `info["status"]` is None while the move goes on, then "reached" or one of
  `move.FAILURE_KINDS`, as `quadclimb move` reports. `terminated` on "reached" and on every
  failure but "time_limit"; "time_limit" (`MoveLimits.max_duration`, 6 s) is `truncated`, since
  the observation has no clock, and still pays the failure part, as the move's reward does.

The potential-field controller acts through this environment as `lowlevel.PotentialFieldPolicy`,
which reads the documented handle `move` (the `FootMove` in progress); driven by it, an episode
is `quadclimb move` bit for bit (tests/test_envs.py).

Noise: `noise_seed=None` is the noise-free world; a seed is `quadclimb move --noise-seed`'s
scenario (friction, body mass, start joint perturbation, servo-target noise), the same in every
episode, as PEGASUS freezes it. The environment draws nothing from `np_random`: every episode
from a reset is the same.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from quadclimb.envs.common import POSITION_BOUND, ParamsLike, box, clip_into, resolve_params, state36_bounds
from quadclimb.lowlevel.controller import ControllerSettings
from quadclimb.lowlevel.inspect import build_task
from quadclimb.lowlevel.move import FootMove, MoveLimits, RewardWeights
from quadclimb.lowlevel.rollout import WorldPool
from quadclimb.lowlevel.tasks import task_goal, task_start_feet
from quadclimb.scenarios import make_scenarios

OBS_STATE, OBS_GOAL, OBS_FOOT = slice(0, 36), slice(36, 39), slice(39, 43)


class FootMoveEnv(gym.Env[np.ndarray, np.ndarray]):
    """One single-foot move (module docstring).

    Args:
        obstacle: terrain YAML path or shipped name (`quadclimb move --obstacle`).
        foot: the moving foot, "lf", "rf", "lr" or "rr".
        goal: (dx, dy) m, world frame: the goal offset from the foot's start; z is the terrain
            height there plus the foot radius.
        body_x, body_y: the body's start xy (m); default the terrain's start.
        tasks, task: instead of the above, the task of this name in a `lowlevel_tasks` file
            (crawl starts, stance offsets).
        params: controller parameters (file, `ControllerParams`, None: the shipped ones); they
            matter only to `PotentialFieldPolicy`.
        noise_seed: None (noise-free) or `quadclimb move --noise-seed`'s seed.
        limits, weights: `MoveLimits` and `RewardWeights` (defaults: `quadclimb move`'s).
        render_mode: None or "rgb_array"; `width`, `height`: frame size in pixels.

    Handle: `move`, the `FootMove` in progress (None before the first `reset`).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 60}

    def __init__(
        self,
        obstacle: str | Path | None = "flat",
        foot: str = "lf",
        goal: tuple[float, float] = (0.04, 0.0),
        body_x: float | None = None,
        body_y: float | None = None,
        tasks: str | Path | None = None,
        task: str | None = None,
        params: ParamsLike = None,
        noise_seed: int | None = None,
        limits: MoveLimits | None = None,
        weights: RewardWeights | None = None,
        render_mode: str | None = None,
        width: int = 400,
        height: int = 300,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.task = build_task(None if obstacle is None else str(obstacle), foot, (float(goal[0]), float(goal[1])),
                               body_x, body_y, None if tasks is None else Path(tasks), task)
        self.params = resolve_params(params)
        # As `quadclimb move` (`lowlevel.inspect.run_single_move`): scenario 0 of any seed is
        # noise-free, scenario 1 carries the seed's noise.
        self.scenario = make_scenarios(0, 1)[0] if noise_seed is None else make_scenarios(int(noise_seed), 2)[1]
        self.limits = limits or MoveLimits()
        self.weights = weights or RewardWeights()
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)
        self.pool = WorldPool()
        world = self.pool.world(self.task.obstacle)
        settings = world.settings
        max_delta = world.robot.max_velocity * (settings.timestep * settings.steps_per_control)  # as FootMove's
        self.action_space = spaces.Box(low=-max_delta, high=max_delta, dtype=np.float64)
        p = POSITION_BOUND
        self.observation_space = box(state36_bounds(world.robot) + [(-p, p)] * 3 + [(0.0, 1.0)] * 4)
        self._foot_onehot = np.eye(4)[self.task.foot]
        self.move: FootMove | None = None
        self._paid: dict[str, float] = {}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        task, scenario = self.task, self.scenario
        world = self.pool.start(task, scenario)  # exactly `lowlevel.rollout.run_task_move`'s start
        goal = task_goal(task, world.terrain, world.robot, task_start_feet(task, world.terrain, world.robot))
        self.move = FootMove(world, task.foot, goal, self.params, scenario.rng(), ControllerSettings(), self.limits,
                             scenario.servo_noise_std)
        self._paid = dict.fromkeys(self.move.outcome(self.weights).reward.parts, 0.0)
        info = {"status": None, "foot_error_m": self.move.foot_error, "control_steps": 0}
        return self._observation(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        move = self.move
        if move is None:
            raise RuntimeError("call reset() before step()")
        if move.status is not None:
            raise RuntimeError(f"the move has ended ({move.status}): call reset()")
        delta = np.asarray(action, dtype=np.float64)
        if delta.shape != (12,):
            raise ValueError(f"action: expected 12 servo-target increments (rad), got shape {delta.shape}")
        status = move.step(delta)
        info: dict[str, Any] = {"status": status, "foot_error_m": move.foot_error, "control_steps": move.steps}
        if status is None:
            parts = dict.fromkeys(self._paid, 0.0)
            parts["time"] = -self.weights.time * move.control_dt
        else:
            outcome = move.outcome(self.weights)
            parts = {k: v - self._paid.get(k, 0.0) for k, v in outcome.reward.parts.items()}
            info["move_reward"] = outcome.reward.total
            info["move_reward_parts"] = dict(outcome.reward.parts)
            info["duration_s"] = outcome.duration
        for k, v in parts.items():
            self._paid[k] = self._paid.get(k, 0.0) + v
        info["reward_parts"] = parts
        terminated = status is not None and status != "time_limit"
        truncated = status == "time_limit"
        return self._observation(), float(sum(parts.values())), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return self.pool.world(self.task.obstacle).render(self.width, self.height)

    def close(self) -> None:
        self.pool.close()

    def _observation(self) -> np.ndarray:
        world = self.pool.world(self.task.obstacle)
        return clip_into(self.observation_space, np.concatenate([world.state36(), self.move.goal, self._foot_onehot]))
