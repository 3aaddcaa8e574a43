"""Rollouts of single-foot tasks: a task's start state under a scenario, its move, its score.

A rollout depends only on (parameters, task, scenario): each starts by restoring a snapshot of
the task's settled start state in a world built the same way, so results are identical in any
process and in any order. `WorldPool` keeps the worlds and those snapshots (STYLE.md "build once,
reset cheaply"); it is passed in explicitly, and the executors of `quadclimb.parallel` give each
worker its own (`context=WorldPool`), which lives as long as the executor.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadclimb.config import load_terrain
from quadclimb.lowlevel.controller import ControllerSettings
from quadclimb.lowlevel.move import MoveLimits, MoveOutcome, RewardWeights, move_foot
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.lowlevel.tasks import (
    FootTask,
    task_goal,
    task_start_feet,
    task_start_pose,
)
from quadclimb.parallel import Executor
from quadclimb.scenarios import Scenario, apply_level_scenario, apply_scenario
from quadclimb.sim import Snapshot, World


def start_key(task: FootTask, scenario: Scenario) -> tuple:
    """What decides a task's settled start state: the terrain file, the start's definition
    (body pose, stance offsets or posture and its targets) and the whole scenario (its friction
    and mass act while the robot settles). Two tasks with the same start share a snapshot
    whatever they are called; two with different starts never do."""
    posture = None if task.posture is None else task.posture.tobytes()
    targets = None if task.posture_targets is None else task.posture_targets.tobytes()
    return (str(task.obstacle), task.body_xy, task.body_yaw_deg, task.stance_offsets.tobytes(), posture, targets, scenario)


def world_key(obstacle: Path, scenario: Scenario | None = None) -> tuple:
    """Which world of a `WorldPool` serves a rollout: one per terrain file for the plain
    scenarios, whose dynamics `apply_scenario` sets before every rollout, and one per (terrain
    file, scenario) for a noise level's, whose per-link dynamics are put in once when it is built
    (`apply_level_scenario`), so the plain worlds never carry them."""
    own_world = scenario is not None and scenario.noise_level is not None
    return (obstacle, scenario if own_world else None)


class WorldPool:
    """Worlds built once per terrain file (and noise level scenario), and each task start's
    settled state per scenario saved as a snapshot, so a rollout costs a restore instead of a
    rebuild."""

    def __init__(self) -> None:
        self._worlds: dict[tuple, World] = {}
        self._pristine: dict[tuple, Snapshot] = {}
        self._starts: dict[tuple, Snapshot] = {}

    def world(self, obstacle: Path, scenario: Scenario | None = None) -> World:
        key = world_key(obstacle, scenario)
        if key not in self._worlds:
            world = World(load_terrain(obstacle))
            _, level_scenario = key
            if level_scenario is not None:
                apply_level_scenario(world, level_scenario)
            self._worlds[key] = world
            self._pristine[key] = world.snapshot()
        return self._worlds[key]

    def start(self, task: FootTask, scenario: Scenario) -> World:
        """The world for `task`, in the task's settled start state under `scenario`."""
        world = self.world(task.obstacle, scenario)
        if scenario.noise_level is None:
            apply_scenario(world, scenario)  # dynamics parameters: not part of a snapshot
        key = start_key(task, scenario)
        if key in self._starts:
            world.restore(self._starts[key])
            return world
        world.restore(self._pristine[world_key(task.obstacle, scenario)])
        offsets = np.asarray(scenario.joint_perturbation)
        if task.posture is not None:
            world.place_posture(task.posture, joint_offsets=offsets, targets=task.posture_targets)
        else:
            body, rpy, feet = task_start_pose(task, world.terrain, world.robot)
            world.place_stance(body, rpy, feet, joint_offsets=offsets)
        self._starts[key] = world.snapshot()
        return world

    def close(self) -> None:
        for world in self._worlds.values():
            world.close()
        self._worlds.clear()
        self._starts.clear()
        self._pristine.clear()

    def __enter__(self) -> WorldPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def run_task_move(
    pool: WorldPool,
    task: FootTask,
    params: ControllerParams,
    scenario: Scenario,
    settings: ControllerSettings = ControllerSettings(),
    limits: MoveLimits = MoveLimits(),
    weights: RewardWeights = RewardWeights(),
    on_control_step: Callable[[World], None] | None = None,
) -> MoveOutcome:
    """Prepare the task's start state under the scenario (in `pool`) and run its move."""
    world = pool.start(task, scenario)
    goal = task_goal(task, world.terrain, world.robot, task_start_feet(task, world.terrain, world.robot))
    return move_foot(
        world,
        task.foot,
        goal,
        params,
        scenario.rng(),
        settings=settings,
        limits=limits,
        weights=weights,
        servo_noise_std=scenario.servo_noise_std,
        on_control_step=on_control_step,
    )


@dataclass(frozen=True)
class Rollout:
    """One (parameters, task, scenario) evaluation, small enough to send between processes."""

    params: tuple  # ControllerParams.to_message(): the 20-vector and the options
    task: FootTask
    scenario: Scenario

    @classmethod
    def of(cls, params: ControllerParams, task: FootTask, scenario: Scenario) -> Rollout:
        return cls(params.to_message(), task, scenario)


@dataclass(frozen=True)
class RolloutResult:
    task: str
    scenario_seed: int
    reward: float
    reward_parts: dict[str, float]
    status: str  # "reached" or the failure kind
    duration: float  # s of simulated time


def run_rollout(pool: WorldPool, rollout: Rollout) -> RolloutResult:
    """Run one single-foot move in this worker's pool. Module-level so workers can unpickle it."""
    params = ControllerParams.from_message(rollout.params)
    outcome = run_task_move(pool, rollout.task, params, rollout.scenario)
    return RolloutResult(
        task=rollout.task.name,
        scenario_seed=rollout.scenario.seed,
        reward=outcome.reward.total,
        reward_parts=dict(outcome.reward.parts),
        status=outcome.status,
        duration=outcome.duration,
    )


def run_rollouts(
    executor: Executor, rollouts: Sequence[Rollout], progress: Callable[[int], None] | None = None
) -> list[RolloutResult]:
    """Every rollout, in order, each worker with its own `WorldPool`; `progress(done)` as they
    finish."""
    return executor.map(run_rollout, rollouts, context=WorldPool, progress=progress)


def evaluate(
    params: ControllerParams,
    tasks: Sequence[FootTask],
    scenarios: Sequence[Scenario],
    executor: Executor,
    progress: Callable[[int], None] | None = None,
) -> list[RolloutResult]:
    """Every (task, scenario) rollout of one parameter set, in task-major order."""
    items = [Rollout.of(params, t, s) for t in tasks for s in scenarios]
    return run_rollouts(executor, items, progress)


def objective(results: Iterable[RolloutResult]) -> float:
    """The PEGASUS objective: the mean move reward."""
    rewards = [r.reward for r in results]
    return float(np.mean(rewards))


def success_rate(results: Iterable[RolloutResult]) -> float:
    results = list(results)
    return sum(r.status == "reached" for r in results) / max(len(results), 1)
