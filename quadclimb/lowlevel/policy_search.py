"""PEGASUS policy search over the low-level controller's 20 parameters (paper section III-A).

PEGASUS (Ng & Jordan, 2000) turns a noisy simulator into a deterministic objective by fixing, in
advance, the random numbers of a set of scenarios (`quadclimb.scenarios`). The objective of a
parameter vector is the mean move reward over all (task, scenario) pairs (`rollout.objective`),
and it is maximised here by locally greedy hill-climbing.

Determinism: a rollout depends only on (parameters, task, scenario), so the search gives identical
parameters for any number of worker processes, and a search resumed from its checkpoint continues
exactly as an uninterrupted one would (the per-iteration random choices derive from (seed,
iteration) alone).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from quadclimb.lowlevel.params import (
    PARAM_NAMES,
    ControllerParams,
    log_scale_mask,
    lower_bounds,
    upper_bounds,
)
from quadclimb.lowlevel.rollout import (
    Rollout,
    evaluate,
    objective,
    run_rollouts,
    success_rate,
)
from quadclimb.lowlevel.tasks import FootTask
from quadclimb.parallel import Executor
from quadclimb.scenarios import Scenario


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

    def to_params(self, x: np.ndarray, options: ControllerParams) -> ControllerParams:
        """The parameters at search point `x`, with the unsearched options of `options`."""
        v = np.where(self.log, np.exp(x), x)
        v = np.clip(v, self.lower, self.upper)
        return options.with_vector(v)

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
    on_rollouts: Callable[[int, int], None] | None = None,
) -> SearchState:
    """Run (or continue, from `state`) the search up to `settings.iterations` iterations.

    `on_iteration` is called after every completed iteration (and after the initial evaluation)
    with the new state: the CLI checkpoints there. `on_rollouts(done, total)` reports the
    rollouts of the batch under way as they finish (a progress bar within an iteration)."""

    def batch_progress(total: int) -> Callable[[int], None] | None:
        return None if on_rollouts is None else (lambda done: on_rollouts(done, total))

    coords = Coordinates()
    if state is None:
        start = time.perf_counter()
        results = evaluate(initial, tasks, scenarios, executor, batch_progress(len(tasks) * len(scenarios)))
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
            Rollout.of(coords.to_params(c, initial), t, s)
            for _, _, c in candidates
            for t in tasks
            for s in scenarios
        ]
        flat = run_rollouts(executor, items, batch_progress(len(items)))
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
