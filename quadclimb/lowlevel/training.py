"""The `train-lowlevel` and `eval-lowlevel` runs: files, checkpoints, resume, learning curve.

`train` wraps `policy_search.hill_climb` with what a long run needs: after every iteration the
checkpoint and the learning curve are rewritten atomically, so an interrupted run loses at most
the iteration under way, and `resume` continues to exactly the result of an uninterrupted run.
"""

from __future__ import annotations

import csv
import io
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb.artifacts import (
    ArtifactError,
    atomic_write_text,
    provenance,
    sha256_file,
)
from quadclimb.lowlevel.params import ControllerParams, load_params, save_params
from quadclimb.lowlevel.policy_search import (
    Coordinates,
    SearchSettings,
    SearchState,
    hill_climb,
)
from quadclimb.lowlevel.rollout import evaluate, objective, success_rate
from quadclimb.lowlevel.tasks import FootTask, load_tasks
from quadclimb.media import save_learning_curve_png
from quadclimb.parallel import Executor, make_executor
from quadclimb.scenarios import NoiseLevel, load_noise_level, make_scenarios
from quadclimb.schema import ConfigError, read_data_file

CHECKPOINT_KIND = "policy_search_checkpoint"
LEARNING_CURVE_COLUMNS = ("iteration", "objective", "success_rate", "accepted", "candidates", "wall_s")


def save_checkpoint(path: Path, state: SearchState, fingerprint: dict[str, Any]) -> None:
    document = {"kind": CHECKPOINT_KIND, "fingerprint": fingerprint, "state": asdict(state)}
    atomic_write_text(path, json.dumps(document, indent=1) + "\n")


def load_checkpoint(path: Path, fingerprint: dict[str, Any]) -> SearchState:
    """Load a checkpoint, refusing one made by a different search (tasks, scenarios, seed,
    initial parameters or search settings)."""
    if not path.is_file():
        raise ArtifactError(path, "<file>", "an existing checkpoint to resume from")
    try:
        document = read_data_file(path, "checkpoint")
    except ConfigError as error:
        raise ArtifactError(error.file, error.key, error.expected) from None
    if not isinstance(document, dict) or document.get("kind") != CHECKPOINT_KIND:
        raise ArtifactError(path, "kind", repr(CHECKPOINT_KIND))
    recorded = document.get("fingerprint", {})
    # Both ways round: a key only the checkpoint has (a search in a noise level's worlds, resumed
    # without the level) is as much another search as a key it lacks.
    for key in [*fingerprint, *(k for k in recorded if k not in fingerprint)]:
        value = fingerprint.get(key)
        if recorded.get(key) != value:
            raise ArtifactError(path, f"fingerprint.{key}", f"{value!r} (the search being resumed), got {recorded.get(key)!r}")
    return SearchState(**document["state"])


def learning_curve_csv(state: SearchState) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(LEARNING_CURVE_COLUMNS))
    writer.writeheader()
    for row in state.history:
        writer.writerow(row)
    return buffer.getvalue()


# --------------------------------------------------------------------------------------------
# The `train-lowlevel` run: files, checkpoints, resume


@dataclass(frozen=True)
class TrainingRun:
    """Where a `train-lowlevel` run keeps its files: the final parameters at `out`, and beside
    it the checkpoint (`<stem>.checkpoint.json`) and the learning curve (`<stem>.curve.csv/png`)."""

    out: Path

    @property
    def checkpoint(self) -> Path:
        return self.out.with_name(self.out.stem + ".checkpoint.json")

    @property
    def curve_csv(self) -> Path:
        return self.out.with_name(self.out.stem + ".curve.csv")

    @property
    def curve_png(self) -> Path:
        return self.out.with_name(self.out.stem + ".curve.png")


def training_fingerprint(
    tasks_path: Path,
    initial: ControllerParams,
    scenarios: int,
    seed: int,
    settings: SearchSettings,
    scenario_noise: NoiseLevel | None = None,
) -> dict[str, Any]:
    """What must match for a checkpoint to be resumed: the same search, exactly."""
    return {
        "tasks_sha256": sha256_file(tasks_path),
        "initial": [float(v) for v in initial.to_vector()],
        "pitch_weight": float(initial.pitch_weight),
        # Only when not the default, so checkpoints written before these options still resume.
        **({"surface_distance": initial.surface_distance} if initial.surface_distance != "clamped" else {}),
        **({"scenario_noise_sha256": sha256_file(scenario_noise.path)} if scenario_noise is not None else {}),
        "scenarios": int(scenarios),
        "seed": int(seed),
        "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(settings).items()},
    }


def train(
    tasks_path: Path,
    initial_path: Path,
    out: Path,
    scenarios: int,
    seed: int,
    workers: int,
    settings: SearchSettings,
    resume: bool = False,
    pitch_weight: float | None = None,
    surface_distance: str | None = None,
    on_iteration: Callable[[SearchState], None] | None = None,
    executor: Executor | None = None,
    command: str | None = None,
    on_rollouts: Callable[[int, int], None] | None = None,
    scenario_noise: str | Path | None = None,
) -> SearchState:
    """The whole `train-lowlevel` run. After every iteration the checkpoint and the learning
    curve are rewritten atomically, so an interrupted run loses at most the iteration under way;
    `resume` continues from the checkpoint to exactly the result of an uninterrupted run. The
    final parameters are written to `out` only when the last iteration is done. With
    `scenario_noise` (a noise level's name or file) the scenarios after the first are drawn in
    that level's worlds (`scenarios.draw_level_scenario`) instead of the default noise model."""
    tasks = load_tasks(tasks_path)
    initial = load_params(initial_path).with_pitch_weight(pitch_weight).with_surface_distance(surface_distance)
    level = None if scenario_noise is None else load_noise_level(scenario_noise)
    run = TrainingRun(Path(out))
    fingerprint = training_fingerprint(tasks_path, initial, scenarios, seed, settings, level)
    state = load_checkpoint(run.checkpoint, fingerprint) if resume else None
    scenario_list = make_scenarios(seed, scenarios, level=level)
    coords = Coordinates()

    def checkpoint(current: SearchState) -> None:
        save_checkpoint(run.checkpoint, current, fingerprint)
        atomic_write_text(run.curve_csv, learning_curve_csv(current))
        if on_iteration:
            on_iteration(current)

    own_executor = executor is None
    executor = executor or make_executor(workers)
    start = time.perf_counter()
    try:
        state = hill_climb(initial, tasks, scenario_list, executor, seed, settings, state, checkpoint, on_rollouts)
    finally:
        if own_executor:
            executor.close()
    wall = time.perf_counter() - start
    save_learning_curve_png(state.history, run.curve_png)
    final = coords.to_params(np.asarray(state.x), initial)
    prov = provenance(
        command=command,
        seed=seed,
        configs={"tasks": tasks_path, "initial_params": initial_path, **({"scenario_noise": level.path} if level else {})},
        scenarios=scenarios,
        workers=workers,
        iterations=state.iteration,
        objective=state.objective,
        success_rate=state.success_rate,
        wall_s_this_invocation=round(wall, 1),
        wall_s_total=round(sum(row["wall_s"] for row in state.history), 1),
        learning_curve=run.curve_csv.name,
    )
    save_params(final, run.out, prov)
    return state


@dataclass(frozen=True)
class EvaluationSummary:
    tasks: int
    scenarios: int
    success_rate: float
    mean_reward: float
    by_status: dict[str, int]
    failures: list[tuple[str, int, str]]  # (task, scenario seed, status)
    by_obstacle: dict[str, tuple[int, int]]  # terrain file stem -> (moves reached, rollouts)


def evaluate_params(
    params: ControllerParams,
    tasks: Sequence[FootTask],
    scenarios: int,
    seed: int,
    executor: Executor,
    progress: Callable[[int], None] | None = None,
    scenario_noise: NoiseLevel | None = None,
) -> EvaluationSummary:
    """Success rate and mean reward of one parameter set over tasks x scenarios (with
    `scenario_noise`, drawn in that noise level's worlds); `progress(done)` as rollouts finish."""
    results = evaluate(params, tasks, make_scenarios(seed, scenarios, level=scenario_noise), executor, progress)
    by_status: dict[str, int] = {}
    for r in results:
        by_status[r.status] = by_status.get(r.status, 0) + 1
    # Held-out success per obstacle: which test obstacles the controller generalises to.
    obstacle_of = {t.name: t.obstacle.stem for t in tasks}
    by_obstacle: dict[str, tuple[int, int]] = {}
    for r in results:
        reached, total = by_obstacle.get(obstacle_of[r.task], (0, 0))
        by_obstacle[obstacle_of[r.task]] = (reached + (r.status == "reached"), total + 1)
    return EvaluationSummary(
        tasks=len(tasks),
        scenarios=scenarios,
        success_rate=success_rate(results),
        mean_reward=objective(results),
        by_status=dict(sorted(by_status.items())),
        failures=[(r.task, r.scenario_seed, r.status) for r in results if r.status != "reached"],
        by_obstacle=dict(sorted(by_obstacle.items())),
    )
