"""`quadclimb move`: run one single-foot move by hand and see what it does."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.lowlevel.move import MoveOutcome
from quadclimb.lowlevel.params import load_params
from quadclimb.lowlevel.rollout import WorldPool, run_task_move
from quadclimb.lowlevel.tasks import FootTask, load_tasks
from quadclimb.media import save_gif
from quadclimb.robot import FOOT_INDEX, LEG_NAMES
from quadclimb.scenarios import make_scenarios
from quadclimb.schema import ConfigError

GIF_EVERY = 2  # control steps per GIF frame (30 fps of simulated time at 60 Hz control)


def build_task(
    obstacle: str | None,
    foot: str,
    goal: tuple[float, float],
    body_x: float | None,
    body_y: float | None,
    tasks: Path | None,
    task: str | None,
) -> FootTask:
    """A task from a task file by name, or from the command line's obstacle/foot/goal."""
    if tasks is not None or task is not None:
        if tasks is None or task is None:
            raise ConfigError("<command line>", "--tasks/--task", "both options together")
        by_name = {t.name: t for t in load_tasks(tasks)}
        if task not in by_name:
            raise ConfigError(tasks, "tasks", f"a task named {task!r} (have: {', '.join(sorted(by_name))})")
        return by_name[task]
    if obstacle is None:
        raise ConfigError("<command line>", "--obstacle", "a terrain (or --tasks with --task)")
    if foot not in FOOT_INDEX:
        raise ConfigError("<command line>", "--foot", f"one of {list(LEG_NAMES)}, got {foot!r}")
    path = resolve_obstacle(obstacle)
    cfg = load_terrain(path)
    return FootTask(
        name=f"{foot}_{path.stem}",
        obstacle=path,
        foot=FOOT_INDEX[foot],
        body_xy=(cfg.start_x if body_x is None else body_x, cfg.start_y if body_y is None else body_y),
        body_yaw_deg=cfg.start_yaw_deg,
        stance_offsets=np.zeros((4, 2)),
        goal_offset=(float(goal[0]), float(goal[1])),
    )


def run_single_move(
    obstacle: str | None,
    foot: str,
    goal: tuple[float, float],
    body_x: float | None,
    body_y: float | None,
    tasks: Path | None,
    task: str | None,
    params: Path,
    noise_seed: int | None,
    gif: Path | None,
) -> tuple[MoveOutcome, FootTask]:
    foot_task = build_task(obstacle, foot, goal, body_x, body_y, tasks, task)
    controller_params = load_params(params)
    # Scenario 0 of any seed is noise-free; scenario 1 carries that seed's noise.
    scenario = make_scenarios(0, 1)[0] if noise_seed is None else make_scenarios(noise_seed, 2)[1]
    frames: list[np.ndarray] = []
    counter = {"steps": 0}

    def record(world) -> None:
        if counter["steps"] % GIF_EVERY == 0:
            frames.append(world.render(width=400, height=300))
        counter["steps"] += 1

    pool = WorldPool()
    try:
        try:
            outcome = run_task_move(pool, foot_task, controller_params, scenario, on_control_step=record if gif else None)
        except ValueError as error:  # the start stance is out of the legs' reach
            raise ConfigError(foot_task.obstacle, "start", f"a start stance the legs can reach ({error})") from None
        if gif is not None:
            frames.append(pool.world(foot_task.obstacle).render(width=400, height=300))
            save_gif(frames, gif, fps=30.0 / GIF_EVERY * 1.0)
    finally:
        pool.close()
    return outcome, foot_task


def describe_outcome(task: FootTask, outcome: MoveOutcome) -> str:
    parts = ", ".join(f"{k} {v:+.3f}" for k, v in outcome.reward.parts.items())
    face = "none" if not np.isfinite(outcome.min_face_distance) else f"{1000 * outcome.min_face_distance:.1f} mm"
    margin = outcome.support_margin_trace
    return "\n".join(
        [
            f"task {task.name}: {LEG_NAMES[task.foot]} on {task.obstacle.stem}, goal offset "
            f"({task.goal_offset[0]:+.3f}, {task.goal_offset[1]:+.3f}) m",
            f"status {outcome.status} after {outcome.duration:.2f} s ({outcome.control_steps} control steps)",
            f"final foot error {1000 * outcome.final_foot_error:.1f} mm, support drift {1000 * outcome.max_support_drift:.1f} mm, "
            f"closest vertical face {face}, support margin min {1000 * margin.min():.1f} mm",
            f"reward {outcome.reward.total:+.3f} ({parts})",
        ]
    )
