"""`quadclimb plan`: beam search over footsteps with the simulator expanding nodes (section IV-C).

Each depth of the search expands the whole beam at once: every (node, placement) pair is one
single-foot move from the node's saved state, run in worker processes. A worker keeps one
`FootstepMDP` (one simulator) per terrain and parameter set; states travel as `CompactState`s,
which give the same move in any world (sim.py), so the plan does not depend on the number of
workers.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadclimb.config import TerrainConfig, load_terrain
from quadclimb.highlevel.mdp import FootAction, FootstepMDP, PlannerSettings, PlanState
from quadclimb.highlevel.search import Node, SearchResult, Transition, beam_search, greedy_search
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.policy_search import Executor, SerialExecutor


@dataclass(frozen=True)
class ExpandJob:
    """One move to simulate: small enough to send to a worker."""

    obstacle: Path
    params: tuple[float, ...]
    pitch_weight: float
    settings: PlannerSettings
    state: PlanState
    action: FootAction


_MDPS: dict[tuple, FootstepMDP] = {}  # per process: built once per terrain, parameters, settings


def _mdp_for(obstacle: Path, params: tuple[float, ...], pitch_weight: float, settings: PlannerSettings) -> FootstepMDP:
    key = (str(obstacle), params, pitch_weight, settings)
    if key not in _MDPS:
        controller = ControllerParams.from_vector(np.asarray(params), pitch_weight=pitch_weight)
        _MDPS[key] = FootstepMDP(load_terrain(obstacle), controller, settings)
    return _MDPS[key]


def run_expand_job(job: ExpandJob) -> Transition:
    """Module-level so worker processes can unpickle it."""
    mdp = _mdp_for(job.obstacle, job.params, job.pitch_weight, job.settings)
    return mdp.step(job.state, job.action)


class BeamExpander:
    """`expand` for `beam_search`: all children of a beam in one parallel batch."""

    def __init__(self, mdp: FootstepMDP, executor: Executor):
        self.mdp = mdp
        self.executor = executor
        self.moves = 0
        self._key = (tuple(float(v) for v in mdp.params.to_vector()), float(mdp.params.pitch_weight))

    def __call__(self, states: list[PlanState]) -> list[list[Transition]]:
        per_state = [self.mdp.actions(s) for s in states]
        obstacle = self.mdp.cfg.path
        jobs = [
            ExpandJob(obstacle, self._key[0], self._key[1], self.mdp.settings, s, a)
            for s, actions in zip(states, per_state)
            for a in actions
        ]
        results = self.executor.map(run_expand_job, jobs)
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


def plan_footsteps(
    terrain: TerrainConfig,
    params: ControllerParams,
    value: Callable[[np.ndarray], np.ndarray],
    executor: Executor | None = None,
    width: int = 10,
    settings: PlannerSettings = PlannerSettings(),
    greedy: bool = False,
    on_depth: Callable[[int, Sequence[Node], Node], None] | None = None,
) -> PlanResult:
    """Beam search (or the one-step greedy policy of eq. 7) from the terrain's start pose.

    `value(phi (n, F)) -> (n,)` is V̂ on a batch of feature rows."""
    if terrain.path is None:
        raise ValueError("the terrain must come from a file (workers load it by path)")
    executor = executor or SerialExecutor()
    mdp = FootstepMDP(terrain, params, settings)
    try:
        root = mdp.root()
        expander = BeamExpander(mdp, executor)

        def score(states: list[PlanState]) -> np.ndarray:
            if not states:
                return np.zeros(0)
            return np.asarray(value(np.stack([mdp.features(s) for s in states])), dtype=float)

        start = time.perf_counter()
        if greedy:
            result = greedy_search(root, expander, score, max_depth=settings.max_steps, gamma=settings.gamma, on_depth=on_depth)
        else:
            result = beam_search(root, expander, score, width, max_depth=settings.max_steps, gamma=settings.gamma, on_depth=on_depth)
        wall = time.perf_counter() - start
    finally:
        mdp.close()
    return PlanResult(result, root, wall, expander.moves, settings, 1 if greedy else width)
