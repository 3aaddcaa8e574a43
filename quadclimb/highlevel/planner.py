"""`quadclimb plan`: beam search over footsteps with the simulator expanding nodes (section IV-C).

Each depth of the search expands the whole beam at once: every (node, placement) pair is one
single-foot move from the node's saved state, run by the executor's workers. A worker keeps one
`FootstepMDP` (one simulator) per terrain and parameter set in its `MDPCache` (the executor's
per-worker context, closed with it); states travel as `CompactState`s, which give the same move
in any world (`quadclimb.sim`), so the plan does not depend on the number of workers.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadclimb.config import TerrainConfig, load_terrain
from quadclimb.highlevel.mdp import FootAction, FootstepMDP, PlannerSettings, PlanState
from quadclimb.highlevel.search import (
    Node,
    SearchInterrupted,
    SearchResult,
    Transition,
    beam_search,
    greedy_search,
)
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.parallel import Executor, SerialExecutor


@dataclass(frozen=True)
class ExpandJob:
    """One move to simulate: small enough to send to a worker."""

    obstacle: Path
    params: tuple[float, ...]
    pitch_weight: float
    settings: PlannerSettings
    state: PlanState
    action: FootAction


    @classmethod
    def of(cls, mdp: FootstepMDP, state: PlanState, action: FootAction) -> ExpandJob:
        """The job that runs `action` from `state` in a copy of `mdp`."""
        if mdp.cfg.path is None:
            raise ValueError("the terrain must come from a file (workers load it by path)")
        params = tuple(float(v) for v in mdp.params.to_vector())
        return cls(mdp.cfg.path, params, float(mdp.params.pitch_weight), mdp.settings, state, action)


class MDPCache:
    """A worker's footstep MDPs, built once per (terrain, parameters, settings)."""

    def __init__(self) -> None:
        self._mdps: dict[tuple, FootstepMDP] = {}

    def get(self, job: ExpandJob) -> FootstepMDP:
        key = (str(job.obstacle), job.params, job.pitch_weight, job.settings)
        if key not in self._mdps:
            controller = ControllerParams.from_vector(np.asarray(job.params), pitch_weight=job.pitch_weight)
            self._mdps[key] = FootstepMDP(load_terrain(job.obstacle), controller, job.settings)
        return self._mdps[key]

    def close(self) -> None:
        for mdp in self._mdps.values():
            mdp.close()
        self._mdps.clear()


def run_expand_job(cache: MDPCache, job: ExpandJob) -> Transition:
    """Module-level so worker processes can unpickle it."""
    return cache.get(job).step(job.state, job.action)


def run_expand_jobs(
    executor: Executor, jobs: Sequence[ExpandJob], progress: Callable[[int], None] | None = None
) -> list[Transition]:
    """Every job's transition, in order, each worker with its own `MDPCache`."""
    return executor.map(run_expand_job, jobs, context=MDPCache, progress=progress)


class BeamExpander:
    """`expand` for `beam_search`: all children of a beam in one parallel batch."""

    def __init__(self, mdp: FootstepMDP, executor: Executor, on_moves: Callable[[int], None] | None = None):
        self.mdp = mdp
        self.executor = executor
        self.moves = 0
        self.on_moves = on_moves  # called with the moves simulated so far, as they finish

    def __call__(self, states: list[PlanState]) -> list[list[Transition]]:
        per_state = [self.mdp.actions(s) for s in states]
        jobs = [ExpandJob.of(self.mdp, s, a) for s, actions in zip(states, per_state) for a in actions]
        done_before = self.moves
        progress = None if self.on_moves is None else (lambda done: self.on_moves(done_before + done))
        results = run_expand_jobs(self.executor, jobs, progress)
        self.moves += len(jobs)
        out, k = [], 0
        for actions in per_state:
            out.append(results[k : k + len(actions)])
            k += len(actions)
        return out


@dataclass
class PlanResult:
    search: SearchResult
    root: PlanState
    wall_s: float
    moves_simulated: int
    settings: PlannerSettings
    width: int

    @property
    def success(self) -> bool:
        return self.search.success

    @property
    def best(self) -> Node:
        return self.search.best


class PlanInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM turned into one) during `plan_footsteps`: `result` is the plan so far,
    its search's `stop_reason` "interrupted" (`search.SearchInterrupted`)."""

    def __init__(self, result: PlanResult):
        super().__init__("planning interrupted")
        self.result = result


def plan_footsteps(
    terrain: TerrainConfig,
    params: ControllerParams,
    value: Callable[[np.ndarray], np.ndarray],
    executor: Executor | None = None,
    width: int = 10,
    settings: PlannerSettings = PlannerSettings(),
    greedy: bool = False,
    on_depth: Callable[[int, Sequence[Node], Node], None] | None = None,
    on_moves: Callable[[int], None] | None = None,
) -> PlanResult:
    """Beam search (or the one-step greedy policy of eq. 7) from the terrain's start pose.

    `value(phi (n, F)) -> (n,)` is V̂ on a batch of feature rows. `on_depth(depth, beam, best)`
    after each depth and `on_moves(moves simulated so far)` as moves finish (progress bars).
    Interrupted (KeyboardInterrupt) after the root, it raises `PlanInterrupted` with the plan so far."""
    if terrain.path is None:
        raise ValueError("the terrain must come from a file (workers load it by path)")
    executor = executor or SerialExecutor()
    mdp = FootstepMDP(terrain, params, settings)
    try:
        root = mdp.root()
        expander = BeamExpander(mdp, executor, on_moves)

        def score(states: list[PlanState]) -> np.ndarray:
            if not states:
                return np.zeros(0)
            return np.asarray(value(np.stack([mdp.features(s) for s in states])), dtype=float)

        start = time.perf_counter()
        try:
            if greedy:
                result = greedy_search(root, expander, score, max_depth=settings.max_steps, gamma=settings.gamma, on_depth=on_depth)
            else:
                result = beam_search(root, expander, score, width, max_depth=settings.max_steps, gamma=settings.gamma, on_depth=on_depth)
        except SearchInterrupted as stop:
            wall = time.perf_counter() - start
            raise PlanInterrupted(PlanResult(stop.result, root, wall, expander.moves, settings, 1 if greedy else width)) from None
        wall = time.perf_counter() - start
    finally:
        mdp.close()
    return PlanResult(result, root, wall, expander.moves, settings, 1 if greedy else width)
