"""`quadclimb plan`: beam search over footsteps with the simulator expanding nodes (section IV-C).

Each depth of the search expands the whole beam at once: every (node, placement) pair is one
single-foot move from the node's saved state, run by the executor's workers, a node's placements
in jobs that simulate their common centering phase once (`FootstepMDP.step_many`, bit for bit).
With the settings' `lookahead` (the default) placements a kinematic screen rules out are failed
children never simulated (`lookahead.Lookahead`), and with `early_ends` moves that cannot succeed
stop early; opt-in, `LookaheadSettings.lazy_margin` simulates placements in the order of their
kinematically predicted Q̂ until no unsimulated one could enter the beam (`search.LazyExpansion`).
With perturbed worlds (a robust plan), a reached move is run in them only when the beam could take
it (`search.py`, "Deferred checks"), and a search again with a margin given up takes over the
moves of the one before that would end the same (`carries_over`); neither changes the plan.
`PlannerSettings.exhaustive()` simulates every placement to its end (the paper's planner). A worker keeps one
`FootstepMDP` (one simulator) per terrain and parameter set in its `MDPCache` (the executor's
per-worker context, closed with it); states travel as `CompactState`s, which give the same move
in any world (`quadclimb.sim`), so the plan does not depend on the number of workers.
"""

from __future__ import annotations

import itertools
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from quadclimb.config import TerrainConfig, load_terrain
from quadclimb.highlevel.features import feature_matrix
from quadclimb.highlevel.mdp import FootAction, FootstepMDP, PlannerSettings, PlanState, StepRecord, settled, state_key
from quadclimb.highlevel.search import (
    LazyExpansion,
    Node,
    Proposal,
    SearchInterrupted,
    SearchResult,
    Transition,
    beam_search,
    greedy_search,
)
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.parallel import Executor, SerialExecutor
from quadclimb.robot import CRAWL_ORDER
from quadclimb.success import climbed

# `plan`'s second beam when the paper's width 10 dead-ends (`plan_footsteps`): on the paper
# suite's 6 cm step and 4 cm steps at +10, +20, +30 deg width 30 climbs where 10 dead-ends
# (measured; 20 not tried).
DEFAULT_FALLBACK_WIDTH = 30
# How `plan_footsteps` gives up a robust plan's margins when they leave no plan: 1 before
# session 22 (the slip tolerance, then the perturbed worlds with it), 2 since (without the
# perturbed worlds the tight slip tolerance is searched again first). The two orders differ only
# for a plan that gave up both; a suite cell records the order it was planned with.
MARGIN_FALLBACK_ORDER = 2


@dataclass(frozen=True)
class ExpandJob:
    """Moves to simulate from one state, small enough to send to a worker: the worker runs them
    with `FootstepMDP.step_many`, which simulates their common centering phase once."""

    obstacle: Path
    params: tuple  # ControllerParams.to_message(): the 20-vector and the options
    settings: PlannerSettings
    state: PlanState
    actions: tuple[FootAction, ...]
    defer_perturbed: bool = False  # reached moves come back provisional (`FootstepMDP.step`)

    @classmethod
    def of(cls, mdp: FootstepMDP, state: PlanState, *actions: FootAction, defer_perturbed: bool = False) -> ExpandJob:
        """The job that runs `actions` from `state` in a copy of `mdp`."""
        if mdp.cfg.path is None:
            raise ValueError("the terrain must come from a file (workers load it by path)")
        return cls(mdp.cfg.path, mdp.params.to_message(), mdp.settings, state, actions, defer_perturbed)

    @property
    def action(self) -> FootAction:
        """The job's only action (jobs of one move, as labelling and RRT send)."""
        if len(self.actions) != 1:
            raise ValueError(f"the job has {len(self.actions)} actions, not one")
        return self.actions[0]


class MDPCache:
    """A worker's footstep MDPs, built once per (terrain, parameters, settings)."""

    def __init__(self) -> None:
        self._mdps: dict[tuple, FootstepMDP] = {}

    def get(self, job: ExpandJob) -> FootstepMDP:
        key = (str(job.obstacle), job.params, job.settings)
        if key not in self._mdps:
            controller = ControllerParams.from_message(job.params)
            self._mdps[key] = FootstepMDP(load_terrain(job.obstacle), controller, job.settings)
        return self._mdps[key]

    def close(self) -> None:
        for mdp in self._mdps.values():
            mdp.close()
        self._mdps.clear()


def run_expand_job(cache: MDPCache, job: ExpandJob) -> list[Transition]:
    """Module-level so worker processes can unpickle it."""
    return cache.get(job).step_many(job.state, job.actions, job.defer_perturbed)


def run_verdict_job(cache: MDPCache, job: ExpandJob) -> tuple[str | None, float, int]:
    """The perturbed worlds' verdict on the job's one move (`FootstepMDP.perturbed_verdict`)."""
    return cache.get(job).perturbed_verdict(job.state, job.action)


def run_expand_jobs(
    executor: Executor, jobs: Sequence[ExpandJob], progress: Callable[[int], None] | None = None
) -> list[Transition]:
    """Every job's transitions, in job and action order, each worker with its own `MDPCache`.
    `progress(moves done)`. Jobs go out one at a time: each is seconds of simulation."""
    moves_after = [0, *itertools.accumulate(len(job.actions) for job in jobs)]  # moves done after k jobs

    def count(jobs_done: int) -> None:
        if progress is not None:
            progress(moves_after[jobs_done])

    per_job = executor.map(run_expand_job, jobs, context=MDPCache, progress=count, chunksize=1)
    return [t for transitions in per_job for t in transitions]


class BeamExpander:
    """`expand` for `beam_search`: all children of a beam in one parallel batch; with the MDP's
    lookahead, `lazy(value)` is the `LazyExpansion` that simulates only what can matter. Counts
    what it did for the plan's statistics."""

    def __init__(self, mdp: FootstepMDP, executor: Executor, on_moves: Callable[[int], None] | None = None,
                 earlier: Sequence[MovesMade] = (), defer_perturbed: bool = False):
        """`earlier`: the moves of searches before this one with other margins (`plan_footsteps`
        giving a margin up), each taken instead of simulating it again where `carries_over` says
        this search's settings would simulate it to the same end. `defer_perturbed`: with the
        MDP's perturbed worlds, a reached move comes back provisional and is run in them only when
        the search asks (`confirm`, the beam search's deferred checks)."""
        self.mdp = mdp
        self.executor = executor
        self.earlier = tuple(earlier)
        self.defer_perturbed = bool(defer_perturbed and mdp.perturbed)
        self.moves = 0
        self.moves_carried = 0  # transitions taken from `earlier` searches, not simulated
        self.simulated_s = 0.0  # s the simulator ran, over all moves (a shared centering once)
        self.perturbed_moves = 0  # runs of reached moves in perturbed worlds (`perturbed_worlds`)
        self.outcomes: Counter[str] = Counter()  # status of every simulated move
        self.screened: Counter[str] = Counter()  # screen kind of every placement never simulated
        self.on_moves = on_moves  # called with the moves simulated so far, as they finish
        # Every transition made, by (state, placement): a second search (the fallback width of
        # `plan_footsteps`) meets the first one's nodes again and must not simulate them twice.
        self._made: dict[tuple[bytes, FootAction], Transition] = {}
        self._screened_seen: set[tuple[bytes, FootAction]] = set()
        self._simulated_here: set[tuple[bytes, FootAction]] = set()  # keys of `_made` this expander simulated
        # (state, placements): that state's children are these placements instead of the MDP's
        # grid (the closed loop's back-steps for a stuck foot's partner); the state is matched
        # by identity, so only the search root it was made for gets them.
        self.root_placements: tuple[PlanState, list[FootAction]] | None = None

    def made(self) -> MovesMade:
        """Every move this expander simulated or carried over, with the settings that judged it."""
        return MovesMade(self.mdp.settings, self._made)

    def __call__(self, states: list[PlanState]) -> list[list[Transition]]:
        """Every placement of every state: screened ones (with the MDP's lookahead) as failed
        children, the others simulated."""
        per_state = [self._screened(s, self._placements(s)) for s in states]
        todo = [(s, a) for s, pairs in zip(states, per_state) for a, known in pairs if known is None]
        simulated = iter(self.simulate(todo))
        return [[known if known is not None else next(simulated) for _, known in pairs] for pairs in per_state]

    def _placements(self, state: PlanState) -> list[FootAction]:
        if self.root_placements is not None and state is self.root_placements[0]:
            return self.root_placements[1]
        return self.mdp.actions(state)

    def _screened(self, state: PlanState, actions: list[FootAction]) -> list[tuple[FootAction, Transition | None]]:
        """Each action with its screened-out transition, or None to simulate it."""
        look = self.mdp.lookahead
        if look is None:
            return [(a, None) for a in actions]
        kinds = look.screen(state.omega, state.feet, state.next_foot, np.array([a.target for a in actions]))
        out = []
        key = state_key(state)
        for a, kind in zip(actions, kinds):
            if kind is not None and (key, a) not in self._screened_seen:
                self._screened_seen.add((key, a))
                self.screened[kind] += 1
            out.append((a, None if kind is None else self.mdp.screened(state, a, kind)))
        return out

    def simulate(self, pairs: list[tuple[PlanState, FootAction]]) -> list[Transition]:
        """The transition of each (state, placement), simulated by the executor's workers: the
        placements of one state in jobs of up to `siblings_per_job`, which share their centering
        phase (`FootstepMDP.step_many`); results in the order of `pairs`. A pair simulated
        before is not simulated again: its transition is the one made then (the same object)."""
        keys = [(state_key(state), action) for state, action in pairs]
        todo = [i for i, key in enumerate(keys) if key not in self._made and not self._carry(key)]
        if todo:
            for i, t in zip(todo, self._simulate([pairs[i] for i in todo])):
                self._made[keys[i]] = t
                self._simulated_here.add(keys[i])
        return [self._made[key] for key in keys]

    def _carry(self, key: tuple[bytes, FootAction]) -> bool:
        """Take the move of `key` from an earlier search when it would end the same here."""
        for earlier in self.earlier:
            t = earlier.transitions.get(key)
            if t is not None and carries_over(t.info["record"], earlier.settings, self.mdp.settings):
                if t.provisional and not self.mdp.perturbed:
                    t = settled(t)  # reached, and no perturbed world here to judge it
                elif t.provisional and not self.defer_perturbed:
                    t = self.confirm([t])[0]
                self._made[key] = t
                self.moves_carried += 1
                return True
        return False

    def confirm(self, transitions: list[Transition]) -> list[Transition]:
        """The final transition of each provisional one (`FootstepMDP.settle`), its move run in
        the perturbed worlds by the executor's workers, a move judged once."""
        keys = [(state_key(t.info["deferred"].state), t.action) for t in transitions]
        first: dict[tuple[bytes, FootAction], int] = {}  # each move to judge once, at its first index
        for i, key in enumerate(keys):
            if key not in first and (self._made.get(key) is None or self._made[key].provisional):
                first[key] = i
        todo = list(first.values())
        if todo:
            jobs = [ExpandJob.of(self.mdp, transitions[i].info["deferred"].state, transitions[i].action) for i in todo]
            verdicts = self.executor.map(run_verdict_job, jobs, context=MDPCache, chunksize=1)
            for i, verdict in zip(todo, verdicts):
                final = self.mdp.settle(transitions[i], verdict)
                self._made[keys[i]] = final
                _, seconds, runs = verdict
                self.simulated_s += seconds
                self.perturbed_moves += runs
                if final.failed and keys[i] in self._simulated_here:  # counted as reached when simulated
                    self.outcomes["reached"] -= 1
                    self.outcomes[final.info["record"].status] += 1
        return [self._made[key] for key in keys]

    def unjudged(self) -> int:
        """Moves this expander simulated that reached and were never run in the perturbed worlds:
        provisional still, since no search needed them (`defer_perturbed`)."""
        return sum(self._made[key].provisional for key in self._simulated_here)

    def _simulate(self, pairs: list[tuple[PlanState, FootAction]]) -> list[Transition]:
        per_state: dict[int, list[int]] = {}
        for i, (state, _) in enumerate(pairs):
            per_state.setdefault(id(state), []).append(i)
        size = self.mdp.settings.siblings_per_job
        groups = [indices[k : k + size] for indices in per_state.values() for k in range(0, len(indices), size)]
        jobs = [ExpandJob.of(self.mdp, pairs[g[0]][0], *(pairs[i][1] for i in g), defer_perturbed=self.defer_perturbed)
                for g in groups]
        done_before = self.moves
        progress = None if self.on_moves is None else (lambda done: self.on_moves(done_before + done))
        flat = run_expand_jobs(self.executor, jobs, progress)
        results: list[Transition] = [None] * len(pairs)  # type: ignore[list-item]
        for i, t in zip((i for g in groups for i in g), flat):
            results[i] = t
        self.moves += len(pairs)
        for t in results:
            record = t.info["record"]
            self.simulated_s += record.simulated_s
            self.perturbed_moves += record.perturbed_moves
            self.outcomes[record.status] += 1
        return results

    def lazy(self, value: Callable[[np.ndarray], np.ndarray]) -> LazyExpansion:
        """The lazy expansion with V̂ `value` (on feature rows), in the MDP's lookahead settings."""
        look = self.mdp.settings.lookahead
        if look is None or self.mdp.lookahead is None or look.lazy_margin is None:
            raise ValueError("the planner settings ask for no lazy expansion")
        return LazyExpansion(lambda states: self.propose(states, value), self.simulate, look.lazy_margin, look.lazy_batch)

    def propose(self, states: list[PlanState], value: Callable[[np.ndarray], np.ndarray]) -> list[list[Proposal]]:
        """Per state, its placements: screened ones as known failures, the others with Q̂ =
        R̂ + γ V̂(ŝ) of their kinematically predicted successor (R̂ alone if ŝ is at the goal)."""
        mdp, look, s = self.mdp, self.mdp.lookahead, self.mdp.settings
        out: list[list[Proposal]] = []
        for state in states:
            screened = self._screened(state, mdp.actions(state))
            foot = state.next_foot
            predicted = [look.predict(state.omega, state.feet, foot, np.array(a.target)) for a, known in screened if known is None]
            if predicted:
                phi = feature_matrix(mdp.kin, mdp.world.terrain, mdp.cfg.goal_x, np.array([p[0] for p in predicted]),
                                     [CRAWL_ORDER[(state.steps + 1) % 4]] * len(predicted), np.array([p[1] for p in predicted]))
                v = np.asarray(value(phi), dtype=float)
            proposals, j = [], 0
            for action, known in screened:
                if known is not None:
                    proposals.append(Proposal(action, known=known))
                    continue
                omega, feet, cg, duration = predicted[j]
                reward = sum(mdp.reward_parts(float(cg[0] - state.cg[0]), duration, False).values())
                at_goal = climbed(feet, cg, omega[3:6], np.ones(4, dtype=bool), {}, mdp.goal_line_x, s.upright_limit_deg)
                proposals.append(Proposal(action, reward if at_goal else reward + s.gamma * float(v[j])))
                j += 1
            out.append(proposals)
        return out


@dataclass(frozen=True)
class MovesMade:
    """The transitions of one search by (state key, placement), and the settings it judged them
    with: what a later search of `plan_footsteps` with a margin given up may take over."""

    settings: PlannerSettings
    transitions: dict[tuple[bytes, FootAction], Transition]


def carries_over(record: StepRecord, made_with: PlannerSettings, wanted: PlannerSettings) -> bool:
    """Whether a move judged under `made_with` would be simulated to the same end under `wanted`,
    which differs from it at most in the two margins `plan_footsteps` gives up: the slip tolerance
    and the perturbed worlds. The simulation is deterministic from a state, so the move is the same
    bit for bit until a check that depends on them fires:
    - the slip check fires on the largest drift so far, so a move whose support feet never
      drifted past `wanted`'s tolerance, and that no slip check ended under `made_with`, runs the
      same under `wanted`'s (a move ended `support_slip` would have run on, or ended sooner);
    - a move that failed in the planner's world never ran in a perturbed one; one that reached
      ran in every perturbed world of `made_with` and reached in all (status `reached`) or failed
      in one (`perturbed_<kind>`). Without perturbed worlds the verdict of the planner's world is
      enough only when they all reached, since one that failed hid whether the move reached the
      goal (and the rest after it never ran); with the same worlds, their runs end the same only
      at a tolerance no tighter, and when none of them ended on its slip check."""
    if replace(made_with, slip_tolerance_m=wanted.slip_tolerance_m, perturbed_worlds=wanted.perturbed_worlds) != wanted:
        return False
    outcome = record.outcome
    if outcome is None or record.status == "support_slip" or outcome.max_support_drift > wanted.slip_tolerance_m:
        return False
    if record.status.startswith("perturbed_"):
        return (record.status != "perturbed_support_slip" and wanted.perturbed_worlds == made_with.perturbed_worlds
                and wanted.slip_tolerance_m >= made_with.slip_tolerance_m)
    if record.status != "reached" or wanted.perturbed_worlds == 0:
        return True
    return wanted.perturbed_worlds == made_with.perturbed_worlds and wanted.slip_tolerance_m >= made_with.slip_tolerance_m


@dataclass
class PlanResult:
    search: SearchResult
    root: PlanState
    wall_s: float
    moves_simulated: int
    settings: PlannerSettings
    width: int
    simulated_s: float = 0.0  # s the simulator ran over every move (a shared centering once)
    move_outcomes: dict[str, int] = field(default_factory=dict)  # simulated moves by status
    screened: dict[str, int] = field(default_factory=dict)  # placements screened out, by kind
    # The beam widths searched, in order: (width,), or (width, fallback_width) when the first
    # search dead-ended without a plan to the goal; `width` is the last of them, `search`'s.
    widths_searched: tuple[int, ...] = ()
    perturbed_moves: int = 0  # runs of reached moves in perturbed worlds (`PlannerSettings.perturbed_worlds`)
    # The perturbed worlds asked for when a search with them found no plan and the plan was
    # searched again without (`plan_footsteps`); None when no such second search ran.
    perturbed_fallback_from: int | None = None
    # The slip tolerance asked for (`PlannerSettings.slip_tolerance_m`, m) when a search with it
    # found no plan and the plan was searched again with the default; None when none was.
    slip_fallback_from: float | None = None
    # Moves a search with a margin given up took over from the searches before it instead of
    # simulating them again (`carries_over`); not in `moves_simulated`.
    moves_carried: int = 0
    # Reached moves never run in the perturbed worlds, since they could not enter the beam (the
    # beam search's deferred checks); counted `reached` in `move_outcomes`.
    perturbed_unjudged: int = 0

    @property
    def skipped(self) -> int:
        """Placements the lazy expansion never simulated (0 for the exhaustive planner)."""
        return self.search.n_skipped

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


def widths_to_search(width: int, fallback_width: int | None) -> list[int]:
    """The beam widths a search runs in turn: `width`, then `fallback_width` when it is wider
    (None or not wider: none). The caller searches again only after a dead end."""
    return [width, fallback_width] if fallback_width is not None and fallback_width > width else [width]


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
    fallback_width: int | None = None,
) -> PlanResult:
    """Beam search (or the one-step greedy policy of eq. 7) from the terrain's start pose.

    `fallback_width`: when the search of `width` dead-ends (its beam empties, every move of its
    deepest depth failed, with no plan to the goal), search again from the root with this wider
    beam. The wider search meets the narrow one's nodes again and reuses
    their moves (none is simulated twice), so it costs only the nodes the narrow beam dropped;
    a plan found at `width` is the same plan with or without a fallback. Why: a beam of 10 whose
    nodes all descend from one early placement can dead-end together (on the +20 deg step all ten
    had left the right rear foot 19 cm behind the face), where a wider beam keeps other ones.
    `value(phi (n, F)) -> (n,)` is V̂ on a batch of feature rows. `on_depth(depth, beam, best)`
    after each depth and `on_moves(moves simulated so far)` as moves finish (progress bars).
    Interrupted (KeyboardInterrupt) after the root, it raises `PlanInterrupted` with the plan so far.

    A robust plan's margins that leave no plan are given up one at a time, the plan found so
    recording which (its `settings` those it was found with, the counts over every search):
    - a slip tolerance tighter than the default (`PlannerSettings.slip_tolerance_m`) is searched
      again at the default (`slip_fallback_from`): the 4 cm step of the robustness suite has no
      plan whose moves all keep a support foot within 6 mm (width 30 dead-ends at depth 7), where
      the -20 deg and irregular 2/4 steps have one;
    - then perturbed worlds (every move must also succeed in perturbed copies of the world) are
      dropped (`perturbed_fallback_from`): the 6 cm step of session 14's suite had no plan whose
      every move also succeeds in 3 worlds of `mild` (width 30 dead-ended at depth 14), and a plan
      judged by one simulation is what the robot can follow there;
    - without the perturbed worlds the tight slip tolerance is searched first, and only then the
      default: of the -20 deg step's plans judged by one simulation, the 6 mm one climbed 10 of 10
      closed-loop runs at `mild` and the default's 3 (session 19), so giving up both margins at
      once (before session 22) threw away the one that mattered more to the loop.
    Only a plan that gave up both margins differs from the order before session 22
    (`MARGIN_FALLBACK_ORDER`)."""
    tries = [settings]
    default_slip = PlannerSettings().slip_tolerance_m
    if settings.slip_tolerance_m < default_slip:
        tries.append(replace(settings, slip_tolerance_m=default_slip))
    if settings.perturbed_worlds:
        tries += [replace(t, perturbed_worlds=0) for t in tries]
    searches: list[PlanResult] = []  # every search run so far, in order
    made: list[MovesMade] = []  # their moves, which a later search takes over where they carry

    def combined(last: PlanResult) -> PlanResult:
        """`last` with the counts of every search before it and the margins they gave up."""
        if not searches:
            return last
        every = [*searches, last]
        return replace(last, wall_s=sum(r.wall_s for r in every), moves_simulated=sum(r.moves_simulated for r in every),
                       simulated_s=sum(r.simulated_s for r in every), perturbed_moves=sum(r.perturbed_moves for r in every),
                       moves_carried=sum(r.moves_carried for r in every),
                       perturbed_unjudged=sum(r.perturbed_unjudged for r in every),
                       move_outcomes=dict(sum((Counter(r.move_outcomes) for r in every), Counter())),
                       screened=dict(sum((Counter(r.screened) for r in every), Counter())),
                       perturbed_fallback_from=(settings.perturbed_worlds
                                                if last.settings.perturbed_worlds != settings.perturbed_worlds else None),
                       slip_fallback_from=(settings.slip_tolerance_m
                                           if last.settings.slip_tolerance_m != settings.slip_tolerance_m else None))

    for attempt in tries:
        try:
            result = _plan_footsteps(terrain, params, value, executor, width, attempt, greedy, on_depth, on_moves, fallback_width,
                                     made)
        except PlanInterrupted as stop:
            raise PlanInterrupted(combined(stop.result)) from None
        if result.success or attempt is tries[-1]:
            return combined(result)
        searches.append(result)
    raise AssertionError("unreachable: the last try returns")


def _plan_footsteps(terrain, params, value, executor, width, settings, greedy, on_depth, on_moves, fallback_width,
                    made: list[MovesMade]) -> PlanResult:
    """`plan_footsteps` with the settings as given (no search again with a margin given up),
    taking over the moves of the earlier searches in `made` where they carry, and appending its
    own to it."""
    if terrain.path is None:
        raise ValueError("the terrain must come from a file (workers load it by path)")
    executor = executor or SerialExecutor()
    mdp = FootstepMDP(terrain, params, settings)
    try:
        root = mdp.root()
        lazy = settings.lookahead is not None and settings.lookahead.lazy_margin is not None
        # The beam search judges only the reached moves that can enter its beam in the perturbed
        # worlds (its deferred checks); the lazy expansion and the greedy policy judge every one.
        expander = BeamExpander(mdp, executor, on_moves, earlier=made, defer_perturbed=not (lazy or greedy))

        def score(states: list[PlanState]) -> np.ndarray:
            if not states:
                return np.zeros(0)
            return np.asarray(value(np.stack([mdp.features(s) for s in states])), dtype=float)

        expand = expander.lazy(value) if lazy else expander
        beam = 1 if greedy else width

        widths = [beam] if greedy else widths_to_search(width, fallback_width)
        searched: list[int] = []

        def plan_result(search: SearchResult, wall: float) -> PlanResult:
            return PlanResult(search, root, wall, expander.moves, settings, searched[-1], expander.simulated_s,
                              dict(expander.outcomes), dict(expander.screened), tuple(searched), expander.perturbed_moves,
                              moves_carried=expander.moves_carried, perturbed_unjudged=expander.unjudged())

        start = time.perf_counter()
        try:
            for beam in widths:
                searched.append(beam)
                if greedy:
                    result = greedy_search(root, expand, score, max_depth=settings.max_steps, gamma=settings.gamma, on_depth=on_depth)
                else:
                    result = beam_search(root, expand, score, beam, max_depth=settings.max_steps, gamma=settings.gamma, on_depth=on_depth,
                                         confirm=expander.confirm if expander.defer_perturbed else None)
                if result.success or result.stop_reason != "exhausted":
                    break  # a plan, or one cut short by max_steps: not a dead end a wider beam avoids
        except SearchInterrupted as stop:
            raise PlanInterrupted(plan_result(stop.result, time.perf_counter() - start)) from None
        wall = time.perf_counter() - start
        made.append(expander.made())
    finally:
        mdp.close()
    return plan_result(result, wall)
