"""PEGASUS policy search over the low-level controller's 20 parameters (paper section III-A).

PEGASUS (Ng & Jordan, 2000) turns a noisy simulator into a deterministic objective by fixing, in
advance, the random numbers of a set of scenarios: here each scenario's seed freezes the servo
target noise of every control step, the friction of feet and terrain, a perturbation of the initial
joint angles and the body mass. The objective of a parameter vector is the mean move reward over
all (task, scenario) pairs, and it is maximised by locally greedy hill-climbing.

Determinism: a rollout depends only on (parameters, task, scenario) — each starts by restoring a
snapshot of a world built the same way — so the search gives identical parameters for any number
of worker processes, and a search resumed from its checkpoint continues exactly as an uninterrupted
one would (the per-iteration random choices derive from (seed, iteration) alone).
"""

from __future__ import annotations

import csv
import io
import json
import math
import multiprocessing
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol, TypeVar

import numpy as np

from quadclimb.artifacts import ArtifactError, atomic_write_text
from quadclimb.lowlevel.params import PARAM_NAMES, ControllerParams, log_scale_mask, lower_bounds, upper_bounds
from quadclimb.lowlevel.tasks import FootTask

T = TypeVar("T")
R = TypeVar("R")


# --------------------------------------------------------------------------------------------
# Scenarios: the frozen noise of PEGASUS


@dataclass(frozen=True)
class NoiseModel:
    """How much the simulator is perturbed in each scenario (standard deviations or ranges)."""

    servo_noise_std: float = 0.002  # rad, Gaussian noise on every commanded servo target
    friction_range: tuple[float, float] = (0.8, 1.2)  # multiplier on foot and terrain friction
    joint_perturbation_std: float = 0.01  # rad, added to the initial stance's joint angles
    mass_range: tuple[float, float] = (0.95, 1.05)  # multiplier on the body link's mass


@dataclass(frozen=True)
class Scenario:
    """One frozen draw of the simulator's randomness. `seed` also seeds the per-step servo noise
    of the move itself (passed to `move_foot` as its Generator)."""

    seed: int
    servo_noise_std: float
    friction_scale: float
    joint_perturbation: tuple[float, ...]  # 12 rad
    mass_scale: float

    def rng(self) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence([self.seed, 1]))


def make_scenarios(seed: int, count: int, noise: NoiseModel = NoiseModel()) -> list[Scenario]:
    """`count` scenarios from one seed. Scenario 0 is always noise-free, so a search also keeps
    the nominal simulator in view."""
    scenarios = []
    for k in range(count):
        scenario_seed = int(np.random.SeedSequence([seed, k]).generate_state(1)[0])
        if k == 0:
            scenarios.append(Scenario(scenario_seed, 0.0, 1.0, (0.0,) * 12, 1.0))
            continue
        rng = np.random.default_rng(np.random.SeedSequence([scenario_seed, 0]))
        scenarios.append(
            Scenario(
                seed=scenario_seed,
                servo_noise_std=noise.servo_noise_std,
                friction_scale=float(rng.uniform(*noise.friction_range)),
                joint_perturbation=tuple(float(v) for v in rng.normal(0.0, noise.joint_perturbation_std, 12)),
                mass_scale=float(rng.uniform(*noise.mass_range)),
            )
        )
    return scenarios


# --------------------------------------------------------------------------------------------
# Executors: where rollouts run


class Executor(Protocol):
    """Runs `fn` over items and returns the results in item order. A distributed engine plugs in
    by providing this one method (plus `close`)."""

    workers: int

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]: ...

    def close(self) -> None: ...


class SerialExecutor:
    workers = 1

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
        return [fn(item) for item in items]

    def close(self) -> None:
        pass

    def __enter__(self) -> "SerialExecutor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ProcessExecutor:
    """A pool of worker processes. 'spawn' keeps PyBullet clients out of forked memory; each
    worker builds its own worlds once and reuses them (see `_WORLDS`)."""

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError("workers must be >= 1")
        self.workers = workers
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
        chunk = max(1, math.ceil(len(items) / (self.workers * 4)))
        return list(self._pool.map(fn, items, chunksize=chunk))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> "ProcessExecutor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_executor(workers: int) -> SerialExecutor | ProcessExecutor:
    return SerialExecutor() if workers <= 1 else ProcessExecutor(workers)


# --------------------------------------------------------------------------------------------
# Rollouts


@dataclass(frozen=True)
class Rollout:
    """One (parameters, task, scenario) evaluation, small enough to send between processes."""

    params: tuple[float, ...]  # the 20-vector
    pitch_weight: float
    task: FootTask
    scenario: Scenario


@dataclass(frozen=True)
class RolloutResult:
    task: str
    scenario_seed: int
    reward: float
    reward_parts: dict[str, float]
    status: str  # "reached" or the failure kind
    duration: float  # s of simulated time


def run_rollout(rollout: Rollout) -> RolloutResult:
    """Run one single-foot move. Module-level so worker processes can unpickle it."""
    from quadclimb.lowlevel.move import run_task_move

    params = ControllerParams.from_vector(np.asarray(rollout.params), pitch_weight=rollout.pitch_weight)
    outcome = run_task_move(rollout.task, params, rollout.scenario)
    return RolloutResult(
        task=rollout.task.name,
        scenario_seed=rollout.scenario.seed,
        reward=outcome.reward.total,
        reward_parts=dict(outcome.reward.parts),
        status=outcome.status,
        duration=outcome.duration,
    )


def evaluate(
    params: ControllerParams,
    tasks: Sequence[FootTask],
    scenarios: Sequence[Scenario],
    executor: Executor,
) -> list[RolloutResult]:
    """Every (task, scenario) rollout of one parameter set, in task-major order."""
    items = [Rollout(tuple(params.to_vector()), params.pitch_weight, t, s) for t in tasks for s in scenarios]
    return executor.map(run_rollout, items)


def objective(results: Iterable[RolloutResult]) -> float:
    rewards = [r.reward for r in results]
    return float(np.mean(rewards))


def success_rate(results: Iterable[RolloutResult]) -> float:
    results = list(results)
    return sum(r.status == "reached" for r in results) / max(len(results), 1)


# --------------------------------------------------------------------------------------------
# Hill-climbing


@dataclass(frozen=True)
class SearchSettings:
    """Locally greedy hill-climbing: each iteration perturbs `coords_per_iteration` randomly
    chosen parameters by ± their own step, moves to the best candidate if it beats the current
    objective, grows the step of the parameter that improved and shrinks the steps of those that
    did not (adaptive step sizes). Steps are in log space for the ρ's (they span orders of
    magnitude) and linear elsewhere."""

    iterations: int = 20
    coords_per_iteration: int = 6
    initial_log_step: float = 0.35  # ln units: ×1.42 / ×0.70 per step
    initial_linear_step: float = 0.15  # fraction of the parameter's search range
    grow: float = 1.5
    shrink: float = 0.6
    min_log_step: float = 0.02


@dataclass
class SearchState:
    iteration: int  # iterations completed
    x: list[float]  # current point, search coordinates
    steps: list[float]
    objective: float
    success_rate: float
    history: list[dict[str, Any]] = field(default_factory=list)


class Coordinates:
    """Maps the 20 parameters to search coordinates (log for ρ's and λ's, linear for τ's) and
    back, clipping to the documented search box."""

    def __init__(self) -> None:
        self.log = log_scale_mask()
        self.lower = lower_bounds()
        self.upper = upper_bounds()

    def to_search(self, params: ControllerParams) -> np.ndarray:
        v = np.clip(params.to_vector(), self.lower, self.upper)
        return np.where(self.log, np.log(np.maximum(v, 1e-12)), v)

    def to_params(self, x: np.ndarray, pitch_weight: float) -> ControllerParams:
        v = np.where(self.log, np.exp(x), x)
        v = np.clip(v, self.lower, self.upper)
        return ControllerParams.from_vector(v, pitch_weight=pitch_weight)

    def initial_steps(self, settings: SearchSettings) -> np.ndarray:
        linear = settings.initial_linear_step * (self.upper - self.lower)
        return np.where(self.log, settings.initial_log_step, linear)

    def clip(self, x: np.ndarray) -> np.ndarray:
        lo = np.where(self.log, np.log(np.maximum(self.lower, 1e-12)), self.lower)
        hi = np.where(self.log, np.log(np.maximum(self.upper, 1e-12)), self.upper)
        return np.clip(x, lo, hi)


def iteration_rng(seed: int, iteration: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, 7919, iteration]))


def hill_climb(
    initial: ControllerParams,
    tasks: Sequence[FootTask],
    scenarios: Sequence[Scenario],
    executor: Executor,
    seed: int,
    settings: SearchSettings = SearchSettings(),
    state: SearchState | None = None,
    on_iteration: Callable[[SearchState], None] | None = None,
) -> SearchState:
    """Run (or continue, from `state`) the search up to `settings.iterations` iterations.

    `on_iteration` is called after every completed iteration (and after the initial evaluation)
    with the new state: the CLI checkpoints and updates its progress bar there."""
    coords = Coordinates()
    pitch_weight = initial.pitch_weight
    if state is None:
        start = time.perf_counter()
        results = evaluate(initial, tasks, scenarios, executor)
        state = SearchState(
            iteration=0,
            x=coords.to_search(initial).tolist(),
            steps=coords.initial_steps(settings).tolist(),
            objective=objective(results),
            success_rate=success_rate(results),
        )
        state.history.append(_history_row(state, None, time.perf_counter() - start, 1))
        if on_iteration:
            on_iteration(state)

    while state.iteration < settings.iterations:
        start = time.perf_counter()
        it = state.iteration + 1
        x = np.asarray(state.x)
        steps = np.asarray(state.steps)
        rng = iteration_rng(seed, it)
        chosen = rng.choice(len(PARAM_NAMES), size=min(settings.coords_per_iteration, len(PARAM_NAMES)), replace=False)
        candidates: list[tuple[int, float, np.ndarray]] = []
        for j in chosen:
            for sign in (1.0, -1.0):
                cand = x.copy()
                cand[j] += sign * steps[j]
                cand = coords.clip(cand)
                if not np.array_equal(cand, x):
                    candidates.append((int(j), sign, cand))
        items = [
            Rollout(tuple(coords.to_params(c, pitch_weight).to_vector()), pitch_weight, t, s)
            for _, _, c in candidates
            for t in tasks
            for s in scenarios
        ]
        flat = executor.map(run_rollout, items)
        per = len(tasks) * len(scenarios)
        scored = [(objective(flat[k * per : (k + 1) * per]), k) for k in range(len(candidates))]
        accepted = None
        if scored:
            # ties broken by candidate order, which is fixed by the seed
            best_value, best_k = max(scored, key=lambda vk: (vk[0], -vk[1]))
            if best_value > state.objective + 1e-12:
                j, sign, cand = candidates[best_k]
                accepted = (PARAM_NAMES[j], sign)
                x = cand
                state.objective = best_value
                state.success_rate = success_rate(flat[best_k * per : (best_k + 1) * per])
                steps[j] *= settings.grow
        for j in chosen:
            if accepted is None or PARAM_NAMES[j] != accepted[0]:
                steps[j] = max(steps[j] * settings.shrink, settings.min_log_step if coords.log[j] else 1e-9)
        state.x = x.tolist()
        state.steps = steps.tolist()
        state.iteration = it
        state.history.append(_history_row(state, accepted, time.perf_counter() - start, len(candidates)))
        if on_iteration:
            on_iteration(state)
    return state


def _history_row(state: SearchState, accepted: tuple[str, float] | None, wall: float, candidates: int) -> dict[str, Any]:
    return {
        "iteration": state.iteration,
        "objective": state.objective,
        "success_rate": state.success_rate,
        "accepted": None if accepted is None else f"{accepted[0]}{'+' if accepted[1] > 0 else '-'}",
        "candidates": candidates,
        "wall_s": round(wall, 3),
    }


# --------------------------------------------------------------------------------------------
# Checkpoints and the learning curve


CHECKPOINT_KIND = "policy_search_checkpoint"


def save_checkpoint(path: Path, state: SearchState, fingerprint: dict[str, Any]) -> None:
    document = {"kind": CHECKPOINT_KIND, "fingerprint": fingerprint, "state": asdict(state)}
    atomic_write_text(path, json.dumps(document, indent=1) + "\n")


def load_checkpoint(path: Path, fingerprint: dict[str, Any]) -> SearchState:
    """Load a checkpoint, refusing one made by a different search (tasks, scenarios, seed,
    initial parameters or search settings)."""
    try:
        document = json.loads(path.read_text())
    except FileNotFoundError:
        raise ArtifactError(path, "<file>", "an existing checkpoint to resume from") from None
    except json.JSONDecodeError:
        raise ArtifactError(path, "<file>", "a valid JSON checkpoint") from None
    if not isinstance(document, dict) or document.get("kind") != CHECKPOINT_KIND:
        raise ArtifactError(path, "kind", repr(CHECKPOINT_KIND))
    recorded = document.get("fingerprint", {})
    for key, value in fingerprint.items():
        if recorded.get(key) != value:
            raise ArtifactError(path, f"fingerprint.{key}", f"{value!r} (the search being resumed), got {recorded.get(key)!r}")
    return SearchState(**document["state"])


def learning_curve_csv(state: SearchState) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=["iteration", "objective", "success_rate", "accepted", "candidates", "wall_s"])
    writer.writeheader()
    for row in state.history:
        writer.writerow(row)
    return buffer.getvalue()


def plot_learning_curve(state: SearchState, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from quadclimb.artifacts import atomic_write_bytes

    iterations = [row["iteration"] for row in state.history]
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=110)
    ax.plot(iterations, [row["objective"] for row in state.history], marker="o", label="mean reward")
    ax.set_xlabel("hill-climbing iteration")
    ax.set_ylabel("PEGASUS objective (mean move reward)")
    ax2 = ax.twinx()
    ax2.plot(iterations, [100 * row["success_rate"] for row in state.history], color="tab:green", ls="--", label="success %")
    ax2.set_ylabel("moves reached (%)")
    ax2.set_ylim(0, 105)
    ax.grid(alpha=0.3)
    ax.set_title("Low-level policy search")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    atomic_write_bytes(path, buffer.getvalue())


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
    tasks_path: Path, initial: ControllerParams, scenarios: int, seed: int, settings: SearchSettings
) -> dict[str, Any]:
    """What must match for a checkpoint to be resumed: the same search, exactly."""
    from quadclimb.artifacts import sha256_file

    return {
        "tasks_sha256": sha256_file(tasks_path),
        "initial": [float(v) for v in initial.to_vector()],
        "pitch_weight": float(initial.pitch_weight),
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
    on_iteration: Callable[[SearchState], None] | None = None,
    executor: Executor | None = None,
    command: str | None = None,
) -> SearchState:
    """The whole `train-lowlevel` run. After every iteration the checkpoint and the learning
    curve are rewritten atomically, so an interrupted run loses at most the iteration under way;
    `resume` continues from the checkpoint to exactly the result of an uninterrupted run. The
    final parameters are written to `out` only when the last iteration is done."""
    from quadclimb.artifacts import provenance
    from quadclimb.lowlevel.params import load_params, save_params
    from quadclimb.lowlevel.tasks import load_tasks

    tasks = load_tasks(tasks_path)
    initial = load_params(initial_path)
    if pitch_weight is not None:
        initial = ControllerParams.from_vector(initial.to_vector(), pitch_weight=pitch_weight)
    run = TrainingRun(Path(out))
    fingerprint = training_fingerprint(tasks_path, initial, scenarios, seed, settings)
    state = load_checkpoint(run.checkpoint, fingerprint) if resume else None
    scenario_list = make_scenarios(seed, scenarios)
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
        state = hill_climb(initial, tasks, scenario_list, executor, seed, settings, state, checkpoint)
    finally:
        if own_executor:
            executor.close()
    wall = time.perf_counter() - start
    plot_learning_curve(state, run.curve_png)
    final = coords.to_params(np.asarray(state.x), initial.pitch_weight)
    prov = provenance(
        command=command,
        seed=seed,
        configs={"tasks": tasks_path, "initial_params": initial_path},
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


def evaluate_params(
    params: ControllerParams, tasks: Sequence[FootTask], scenarios: int, seed: int, executor: Executor
) -> EvaluationSummary:
    """Success rate and mean reward of one parameter set over tasks x scenarios."""
    results = evaluate(params, tasks, make_scenarios(seed, scenarios), executor)
    by_status: dict[str, int] = {}
    for r in results:
        by_status[r.status] = by_status.get(r.status, 0) + 1
    return EvaluationSummary(
        tasks=len(tasks),
        scenarios=scenarios,
        success_rate=success_rate(results),
        mean_reward=objective(results),
        by_status=dict(sorted(by_status.items())),
        failures=[(r.task, r.scenario_seed, r.status) for r in results if r.status != "reached"],
    )
