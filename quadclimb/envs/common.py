"""What both environments share: their options (parameters, noise) and bounded observation boxes."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from gymnasium import spaces

from quadclimb.lowlevel.params import ControllerParams, load_params
from quadclimb.resources import configs_dir
from quadclimb.robot import RobotModel
from quadclimb.scenarios import NoiseModel

ParamsLike = str | Path | ControllerParams | None
NoiseLike = NoiseModel | str | None

# Bounds of the quantities no physical law bounds (positions, speeds). Gymnasium's checker wants
# finite boxes; none of these is reached by a robot that is still a robot (a move ends as
# `numerical` beyond 5 m/s of the body), and an observation is clipped into its box, so even a
# blown-up simulation's last observation is a valid one.
POSITION_BOUND = 100.0  # m
SPEED_BOUND = 1.0e3  # m/s, rad/s
JOINT_BOUND = 2.0 * np.pi  # rad: measured joints can read a hair beyond their limits


def default_params_path() -> Path:
    """The shipped trained low-level parameters (`quadclimb move`'s default), or the hand-set
    initial ones before any training."""
    trained = configs_dir() / "params" / "lowlevel.yaml"
    return trained if trained.exists() else configs_dir() / "params" / "lowlevel_initial.yaml"


def resolve_params(params: ParamsLike) -> ControllerParams:
    """None: the shipped parameters; a path: that `lowlevel_params` file; or the parameters."""
    if isinstance(params, ControllerParams):
        return params
    return load_params(default_params_path() if params is None else Path(params))


def resolve_noise(noise: NoiseLike) -> NoiseModel | None:
    """None: the planner's noise-free world; "default": `NoiseModel()`; or that model."""
    if noise is None or isinstance(noise, NoiseModel):
        return noise
    if noise == "default":
        return NoiseModel()
    raise ValueError(f"noise: expected None, 'default' or a quadclimb.scenarios.NoiseModel, got {noise!r}")


def box(bounds: Sequence[tuple[float, float]]) -> spaces.Box:
    """A float64 Box from per-entry (low, high)."""
    low, high = np.array(bounds, dtype=np.float64).T
    return spaces.Box(low=low, high=high, dtype=np.float64)


def state36_bounds(robot: RobotModel) -> list[tuple[float, float]]:
    """Bounds of `World.state36()`: base position, roll/pitch/yaw (Euler angles from a
    quaternion: roll and yaw in [-π, π], pitch in [-π/2, π/2]), joints, then their rates."""
    p, v = POSITION_BOUND, SPEED_BOUND
    angles = [(-np.pi, np.pi), (-np.pi / 2, np.pi / 2), (-np.pi, np.pi)]
    joints = [(-JOINT_BOUND, JOINT_BOUND)] * robot.lower.size
    return [(-p, p)] * 3 + angles + joints + [(-v, v)] * (6 + robot.lower.size)


def clip_into(space: spaces.Box, values: np.ndarray) -> np.ndarray:
    """A new float64 array of `values` inside `space` (NaN as 0). The identity for every state a
    move can reach without the simulation blowing up."""
    finite = np.nan_to_num(np.asarray(values, dtype=np.float64), nan=0.0)
    return np.clip(finite, space.low, space.high)
