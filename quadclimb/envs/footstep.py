"""`quadclimb/FootstepClimb-v0`: the paper's footstep MDP (section IV) as a Gymnasium environment.

One step is one footstep: the next foot in the crawl order LF, RR, RF, LR (footnote 5) moves to
one of the `Discrete(n)` placements of `FootstepMDP.actions` (n = len(stride_dx) x len(stride_dy)
= 15 by default, in grid order: dx-major, then dy), run by the low-level potential-field
controller in the simulator (`FootstepMDP.step`, the planner's own transition).

- Observation, a float64 Box of 27: the section IV-B features (1)-(10) and the next foot's
  one-hot, in the order of `OBSERVATION_NAMES` (= `highlevel.features.FEATURE_NAMES` without its
  last entry, the constant `bias`; units in `highlevel/features.py`). So a value file's weights
  θ score an observation as θ[:-1]·obs + θ[-1]. The 36-d simulator state (`World.state36()`:
  Ω then dΩ/dt) is `info["state36"]`.
- Reward: the MDP's, R = progress + time + failure (`PlannerSettings`: +100 per m of CG
  progress along +x, -0.5 per simulated second of the move, -100 for a failed move); the parts
  are `info["reward_parts"]`.
- `terminated`: the goal is reached (`info["success"]`, the one success rule) or the move failed
  (`info["status"]` is a `FAILURE_KINDS` entry). `truncated`: `max_steps` footsteps taken
  (`PlannerSettings.max_steps`, 32) without either.

Noise. `noise=None` (default) is the planner's world: noise-free, deterministic, and a
footstep from a state gives bit for bit what `quadclimb plan` simulates. With a noise level
(`"default"` = `scenarios.NoiseModel()`, or a `NoiseModel`) every `reset` draws a scenario with
`scenarios.draw_scenario`, from the reset's seed itself (`reset(seed=k)` is the scenario of
`replay --noise-seed k`) or, on an unseeded reset, from the environment's `np_random`. The
scenario is applied once with `scenarios.apply_scenario` (terrain friction, body mass), the start
stance's joints are perturbed by its `joint_perturbation` (as a rollout's start is) and the robot
settles; every footstep then adds Gaussian servo-target noise drawn from the scenario's `rng()`.
The same seed gives the same episode.

Lookahead. `lookahead(action)` returns what `step(action)` would in the planner's noise-free
world from the current state, without changing the episode: eq. 7's one-step lookahead needs
the successors (`scripts/gym_example.py`). Without noise it equals `step(action)` bit for bit.

`render_mode="rgb_array"`: `render()` is the current state from `World.default_camera`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.envs.common import (
    JOINT_BOUND,
    POSITION_BOUND,
    NoiseLike,
    ParamsLike,
    box,
    clip_into,
    resolve_noise,
    resolve_params,
)
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.mdp import FootstepMDP, PlannerSettings, PlanState
from quadclimb.highlevel.search import Transition
from quadclimb.robot import LEG_NAMES
from quadclimb.scenarios import Scenario, apply_scenario, draw_scenario, nominal_scenario

assert FEATURE_NAMES[-1] == "bias"
OBSERVATION_NAMES: tuple[str, ...] = FEATURE_NAMES[:-1]


def _feature_bounds(name: str) -> tuple[float, float]:
    """Where a feature can lie (highlevel/features.py): exact where geometry says so, else wide
    enough for any terrain within `POSITION_BOUND` (a 100 m box edge: |∇h|² ≤ 1e8, |∇²h| ≤ 1.6e7)."""
    p = POSITION_BOUND
    if name.startswith("one_minus_cos_"):
        return (0.0, 2.0)
    if name.startswith("next_"):
        return (0.0, 1.0)
    if name.startswith("roughness_"):
        return (0.0, 1e9)
    if name.startswith("curvature_"):
        return (-1e9, 1e9)
    if name == "max_knee":
        return (-JOINT_BOUND, JOINT_BOUND)
    if name == "support_area":
        return (0.0, (4.0 * p) ** 2)
    if name in ("foot_height_range", "support_inradius") or name.startswith("dist_"):
        return (0.0, 4.0 * p)
    return (-4.0 * p, 4.0 * p)  # cg_to_goal, feet_to_goal_mean: m, signed


class FootstepClimbEnv(gym.Env[np.ndarray, np.int64]):
    """The footstep MDP on one terrain (module docstring).

    Args:
        obstacle: a terrain YAML path or a shipped obstacle's name (`step4cm`, `step4cm.yaml`).
        params: low-level controller parameters: a `lowlevel_params` file, `ControllerParams`, or
            None for the shipped trained ones.
        settings: the MDP's constants (default `PlannerSettings()`); `stride_dx`, `stride_dy`
            (m, body frame, from the nominal foot position: the action grid, whose size is the
            action space's) and `max_steps` (footsteps before truncation) override its fields.
        noise: None (noise-free), "default" or a `scenarios.NoiseModel` (module docstring).
        render_mode: None or "rgb_array"; `width`, `height`: frame size in pixels.

    Handles for research code: `mdp` (the `FootstepMDP`), `state` (the current `PlanState`),
    `scenario` (this episode's `Scenario`, None without noise).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        obstacle: str | Path = "step4cm",
        params: ParamsLike = None,
        settings: PlannerSettings | None = None,
        stride_dx: Sequence[float] | None = None,
        stride_dy: Sequence[float] | None = None,
        max_steps: int | None = None,
        noise: NoiseLike = None,
        render_mode: str | None = None,
        width: int = 400,
        height: int = 300,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        overrides: dict[str, Any] = {}
        if stride_dx is not None:
            overrides["stride_dx"] = tuple(float(v) for v in stride_dx)
        if stride_dy is not None:
            overrides["stride_dy"] = tuple(float(v) for v in stride_dy)
        if max_steps is not None:
            overrides["max_steps"] = int(max_steps)
        settings = dataclasses.replace(settings or PlannerSettings(), **overrides)
        if settings.n_actions < 1:
            raise ValueError("stride_dx, stride_dy: expected at least one placement each")
        if settings.max_steps < 1:
            raise ValueError(f"max_steps: expected at least 1 footstep, got {settings.max_steps}")
        self.noise = resolve_noise(noise)
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)
        self.mdp = FootstepMDP(load_terrain(resolve_obstacle(obstacle)), resolve_params(params), settings)
        # Every reset starts from the freshly built World (as `quadclimb plan` does): the same
        # root, whatever came before. (Placing the robot drops the World's contacts too, since
        # session 15; the snapshot also brings back the build's friction and masses' contacts.)
        self._pristine = self.mdp.world.snapshot()
        self.action_space = spaces.Discrete(settings.n_actions)
        self.observation_space = box([_feature_bounds(n) for n in OBSERVATION_NAMES])
        self.state: PlanState | None = None
        self.scenario: Scenario | None = None
        self._servo_rng = np.random.default_rng(0)  # the episode's servo noise (a scenario's rng())
        self._ended = False
        self._world_at_state = False  # the World holds `state` (not a lookahead's successor)

    # -- episodes -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        mdp, world = self.mdp, self.mdp.world
        world.restore(self._pristine)
        if self.noise is None:
            self.state = mdp.root()
        else:
            scenario_seed = seed if seed is not None else int(self.np_random.integers(2**32))
            self.scenario = draw_scenario(scenario_seed, self.noise)
            apply_scenario(world, self.scenario)
            mdp.root()  # the start stance settled under this scenario's friction and mass
            world.place_posture(world.omega(), joint_offsets=np.asarray(self.scenario.joint_perturbation),
                                targets=world.targets)
            self._servo_rng = self.scenario.rng()
            mdp.set_servo_noise(self.scenario.servo_noise_std, self._servo_rng)
            omega = world.omega()
            feet, _, cg, _ = mdp.kin.fk_and_jacobians(omega, with_cg=True)
            self.state = PlanState(world.compact_state(), omega, feet, cg, 0, 0.0)
        self._ended = False
        self._world_at_state = True
        info = {
            "state36": world.state36(),
            "steps": 0,
            "next_foot": LEG_NAMES[self.state.next_foot],
            "scenario_seed": None if self.scenario is None else self.scenario.seed,
        }
        return self._observation(self.state), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.state is None:
            raise RuntimeError("call reset() before step()")
        if self._ended:
            raise RuntimeError("the episode has ended: call reset()")
        transition = self.mdp.step(self.state, self._action(action))
        result = self._result(transition)
        self.state = transition.state
        self._world_at_state = True
        self._ended = result[2] or result[3]
        return result

    def lookahead(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """(observation, reward, terminated, truncated, info) of `action` from the current state
        in the planner's noise-free world; the episode is left as it was (module docstring)."""
        if self.state is None:
            raise RuntimeError("call reset() before lookahead()")
        mdp, scenario = self.mdp, self.scenario
        if scenario is not None:  # the planner's model: nominal dynamics, no servo noise
            apply_scenario(mdp.world, nominal_scenario())
            mdp.set_servo_noise(0.0, self._servo_rng)  # draws nothing: the episode's noise is untouched
        try:
            transition = mdp.step(self.state, self._action(action))
            return self._result(transition)
        finally:
            self._world_at_state = False
            if scenario is not None:
                apply_scenario(mdp.world, scenario)
                mdp.set_servo_noise(scenario.servo_noise_std, self._servo_rng)

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        world = self.mdp.world
        if self.state is not None and not self._world_at_state:
            world.set_compact_state(self.state.compact)
            self._world_at_state = True
        return world.render(self.width, self.height)

    def close(self) -> None:
        self.mdp.close()

    # -- helpers --------------------------------------------------------------------------
    def _action(self, action: Any):
        if not self.action_space.contains(action):
            raise ValueError(f"action: expected an integer in 0..{self.action_space.n - 1}, got {action!r}")
        return self.mdp.actions(self.state)[int(action)]

    def _observation(self, state: PlanState) -> np.ndarray:
        return clip_into(self.observation_space, self.mdp.features(state)[:-1])

    def _result(self, transition: Transition) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The step tuple of a transition; the World still holds its successor state."""
        after: PlanState = transition.state
        record = transition.info["record"]
        terminated = bool(transition.terminal)
        truncated = not terminated and after.steps >= self.mdp.settings.max_steps
        info = {
            "state36": self.mdp.world.state36(),
            "reward_parts": dict(record.reward_parts),
            "status": record.status,
            "success": bool(transition.success),
            "duration_s": float(record.duration),
            "foot": LEG_NAMES[transition.action.foot],
            "target": np.array(transition.action.target),
            "steps": after.steps,
        }
        return self._observation(after), float(transition.reward), terminated, truncated, info
