"""An RRT over the robot's state space, extended with the simulator: the paper's baseline (section V).

Why this baseline. Section V compares the beam-search footstep planner with Rapidly exploring
Random Trees (RRT, LaValle and Kuffner), "a commonly-used nonholonomic motion planning algorithm,
that in principle can be applied to tasks such as ours"; even after running for more than twenty
hours it never found control sequences for a single 4 cm step. This module implements that
baseline on the same footstep MDP (`highlevel.mdp.FootstepMDP`: same 15 placements, same
low-level controller, same goal test), growing through the robot's state space by simulating
moves with no learned value to guide it, so the comparison can be rerun rather than quoted.

The method. The tree's nodes are `PlanState`s, each with its parent and the transition that made
it; the root is the terrain's start pose. Every iteration:

1. Sample a target pose. With probability `goal_bias` it is the goal pose (below); otherwise it is
   uniform over the sampling box.
2. Find the nearest tree node to the target by the weighted distance (below), among the nodes that
   may still take a footstep (fewer than `PlannerSettings.max_steps`).
3. Extend it: draw `actions_per_extension` of its next foot's placements at random (without
   replacement) and simulate them from its state in one parallel batch (`executor.map` over
   `planner.run_expand_jobs`, as the beam planner does).
4. Discard the failed moves. If a surviving move reaches the goal, add it and stop; otherwise add
   the surviving child closest to the target (none if every move failed).

The search stops on the goal, after `max_expansions` extensions, or once `budget_s` of wall time
has passed. An extension always simulates exactly `actions_per_extension` moves, so
`moves_simulated = expansions * actions_per_extension`.

The projection. The full state (18-d pose plus velocities and contacts) is far too large to sample
uniformly, so, as is usual for legged RRTs, the tree is steered in a low-dimensional projection:
the body's world position and yaw, p = (x, y, z, yaw) from omega[0], omega[1], omega[2], omega[5].

- Sampling box: x from `start_x - behind_start_m` to `goal_x + beyond_goal_m`; y within
  `half_width_y_m` of `start_y`; z from the start body height minus `z_margin_m` to the start body
  height plus the tallest box plus `z_margin_m` (so the box covers standing on every step); yaw
  within `yaw_half_range_deg` of the start heading.
- Goal pose: x = `goal_x + beyond_goal_m`, y = `start_y`, z = the start's body height above the
  ground added to the terrain height there, yaw = the start heading. It lies beyond the goal line
  because the goal test needs the rear feet, 7.5 cm behind the body centre, past goal_x too.
- Distance: d(p, q)^2 = (dx^2 + dy^2) + (z_weight dz)^2 + (yaw_weight_m_per_rad dyaw)^2, in metres,
  with dyaw wrapped to [-pi, pi]. The yaw weight says how many metres of position a radian of
  heading is worth; z is weighted separately because height is constrained by the terrain and the
  legs, not chosen freely.

Determinism. Randomness comes from one `numpy.random.Generator` seeded with `seed`; moves are
deterministic (`CompactState` restores the simulator bit-identically in any process) and
`executor.map` returns results in job order, so with `budget_s=None` the tree and the path depend
on the seed only, not on the executor or its number of workers. With a wall-clock budget the
search is still the same sequence of extensions, cut where the time ran out.

The result carries a `planner.PlanResult` whose best node is the path to the goal (or, on
failure, to the node with the largest CG x), so `plan_io.write_plan` and `quadclimb replay` work
on it as on a beam-search plan. Its `width` is 0: it is not a beam search.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from quadclimb.config import TerrainConfig
from quadclimb.highlevel.mdp import FootstepMDP, PlannerSettings, PlanState
from quadclimb.highlevel.planner import ExpandJob, PlanResult, run_expand_jobs
from quadclimb.highlevel.search import Node, SearchResult, Transition
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.parallel import Executor, SerialExecutor

__all__ = ["RRTProgress", "RRTResult", "RRTSettings", "rrt_plan"]


@dataclass(frozen=True)
class RRTSettings:
    """The RRT's tuning (see the module docstring for the projection they act on).

    goal_bias: probability that an iteration steers toward the goal pose instead of a uniform
        sample; higher is greedier (faster on easy terrain, stuck sooner in front of a step).
    actions_per_extension: placements of the 15 simulated per extension, drawn at random and run
        in one parallel batch; more makes each extension likelier to survive and closer to its
        target, at that many moves of simulation.
    max_expansions: the deterministic budget, in extensions.
    budget_s: an optional wall-clock budget (s) measured from the first extension; None for none.
    seed: seeds the sampler and the placement draws.
    behind_start_m, beyond_goal_m: the sampling box's x range, start_x - behind_start_m to
        goal_x + beyond_goal_m; the goal pose sits at its far end.
    half_width_y_m: the box's y range around start_y (m).
    z_margin_m: the box's z range reaches this far below the start body height and this far
        above the start body height plus the tallest box (m).
    yaw_half_range_deg: the box's yaw range around the start heading (deg).
    z_weight: metres of distance per metre of body height difference.
    yaw_weight_m_per_rad: metres of distance per radian of heading difference.
    """

    goal_bias: float = 0.2
    actions_per_extension: int = 3
    max_expansions: int = 2000
    budget_s: float | None = None
    seed: int = 0
    behind_start_m: float = 0.05
    beyond_goal_m: float = 0.15
    half_width_y_m: float = 0.10
    z_margin_m: float = 0.03
    yaw_half_range_deg: float = 15.0
    z_weight: float = 1.0
    yaw_weight_m_per_rad: float = 0.1

    def __post_init__(self) -> None:
        if not 0.0 <= self.goal_bias <= 1.0:
            raise ValueError(f"goal_bias must be in [0, 1], got {self.goal_bias!r}")
        if int(self.actions_per_extension) != self.actions_per_extension or self.actions_per_extension < 1:
            raise ValueError(f"actions_per_extension must be an integer >= 1, got {self.actions_per_extension!r}")
        if int(self.max_expansions) != self.max_expansions or self.max_expansions < 0:
            raise ValueError(f"max_expansions must be an integer >= 0, got {self.max_expansions!r}")
        if self.budget_s is not None and not self.budget_s > 0.0:
            raise ValueError(f"budget_s must be positive or None, got {self.budget_s!r}")
        for name in ("behind_start_m", "beyond_goal_m", "half_width_y_m", "z_margin_m", "yaw_half_range_deg",
                     "z_weight", "yaw_weight_m_per_rad"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class RRTProgress:
    """Passed to `on_progress` after every extension."""

    expansions: int
    moves_simulated: int
    failed_moves: int
    tree_size: int
    best_cg_x: float  # m, the furthest CG x of any tree node
    elapsed_s: float


@dataclass(frozen=True, eq=False)
class TreeNode:
    state: PlanState
    parent: int | None  # index in the tree; None for the root
    transition: Transition | None  # the move from the parent; None for the root
    depth: int  # footsteps from the root


@dataclass
class RRTResult:
    """What an RRT run did. `plan.best` is the path to the goal, or to the node with the largest
    CG x when the goal was not reached; pass `plan` to `plan_io.write_plan` to save it."""

    success: bool
    wall_s: float  # s, from the first extension to the stop
    time_to_goal_s: float | None  # s of wall time until the goal was reached; None if it was not
    expansions: int
    moves_simulated: int
    failed_moves: int
    tree_size: int  # nodes, the root included
    best_cg_x: float  # m
    stop_reason: str  # "goal" | "max_expansions" | "budget"
    plan: PlanResult
    settings: RRTSettings


def project(state: PlanState) -> np.ndarray:
    """(4,) the body's world (x, y, z, yaw): the space the tree is steered in."""
    return np.array([state.omega[0], state.omega[1], state.omega[2], state.omega[5]])


class PoseSampler:
    """The sampling box and the goal pose on one terrain (module docstring, "The projection")."""

    def __init__(self, mdp: FootstepMDP, root: PlanState, settings: RRTSettings):
        cfg = mdp.cfg
        self.settings = settings
        root_pose = project(root)
        ground_under_start = float(mdp.world.terrain.height(root_pose[None, :2])[0])
        body_height = root_pose[2] - ground_under_start
        tallest = max([b.top for b in cfg.boxes] + [0.0])
        self.low = np.array([
            cfg.start_x - settings.behind_start_m,
            cfg.start_y - settings.half_width_y_m,
            root_pose[2] - settings.z_margin_m,
            mdp.heading - math.radians(settings.yaw_half_range_deg),
        ])
        self.high = np.array([
            cfg.goal_x + settings.beyond_goal_m,
            cfg.start_y + settings.half_width_y_m,
            root_pose[2] + tallest + settings.z_margin_m,
            mdp.heading + math.radians(settings.yaw_half_range_deg),
        ])
        goal_xy = np.array([[cfg.goal_x + settings.beyond_goal_m, cfg.start_y]])
        goal_z = body_height + float(mdp.world.terrain.height(goal_xy)[0])
        self.goal = np.array([goal_xy[0, 0], goal_xy[0, 1], goal_z, mdp.heading])

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        # Both branches draw the same numbers in the same order whichever is taken, so the
        # stream stays aligned and a change of goal_bias does not reshuffle the placements.
        toward_goal = rng.random() < self.settings.goal_bias
        uniform = rng.uniform(self.low, self.high)
        return self.goal.copy() if toward_goal else uniform


def weighted_distance(poses: np.ndarray, target: np.ndarray, settings: RRTSettings) -> np.ndarray:
    """(N,) m: the distance of each (N, 4) projected pose to the (4,) target."""
    diff = poses - target
    yaw = (diff[:, 3] + math.pi) % (2.0 * math.pi) - math.pi
    return np.sqrt(
        diff[:, 0] ** 2 + diff[:, 1] ** 2 + (settings.z_weight * diff[:, 2]) ** 2
        + (settings.yaw_weight_m_per_rad * yaw) ** 2
    )


class Tree:
    """The RRT's nodes with their projected poses in one array for the nearest-node query."""

    def __init__(self, root: PlanState, max_steps: int):
        self.nodes: list[TreeNode] = []
        self.max_steps = max_steps
        self._poses = np.zeros((64, 4))
        self._cg_x = np.zeros(64)
        self._extendable = np.zeros(64, bool)
        self.add(TreeNode(root, None, None, 0))

    def __len__(self) -> int:
        return len(self.nodes)

    def add(self, node: TreeNode) -> int:
        k = len(self.nodes)
        if k == len(self._poses):  # grow by doubling: appends stay O(1) amortised
            self._poses = np.concatenate([self._poses, np.zeros_like(self._poses)])
            self._cg_x = np.concatenate([self._cg_x, np.zeros_like(self._cg_x)])
            self._extendable = np.concatenate([self._extendable, np.zeros_like(self._extendable)])
        self.nodes.append(node)
        self._poses[k] = project(node.state)
        self._cg_x[k] = node.state.cg[0]
        terminal = node.transition is not None and node.transition.terminal
        self._extendable[k] = node.depth < self.max_steps and not terminal
        return k

    def nearest(self, target: np.ndarray, settings: RRTSettings) -> int:
        """The extendable node closest to target; ties to the oldest node."""
        n = len(self.nodes)
        distance = weighted_distance(self._poses[:n], target, settings)
        distance[~self._extendable[:n]] = np.inf
        return int(np.argmin(distance))

    def furthest(self) -> int:
        """The node with the largest CG x; ties to the oldest."""
        return int(np.argmax(self._cg_x[: len(self.nodes)]))

    @property
    def best_cg_x(self) -> float:
        return float(self._cg_x[: len(self.nodes)].max())

    @property
    def max_depth(self) -> int:
        return max(node.depth for node in self.nodes)

    def path_node(self, index: int, gamma: float) -> Node:
        """The root-to-node path as a `search.Node`, scored by its discounted return like a
        beam-search plan (score = g: the RRT has no value estimate for the future)."""
        transitions: list[Transition] = []
        k: int | None = index
        while k is not None and self.nodes[k].transition is not None:
            transitions.append(self.nodes[k].transition)
            k = self.nodes[k].parent
        transitions.reverse()
        g = sum(gamma**d * float(t.reward) for d, t in enumerate(transitions))
        return Node(
            state=self.nodes[index].state,
            depth=len(transitions),
            g=g,
            path=tuple(t.action for t in transitions),
            transitions=tuple(transitions),
            score=g,
        )


def rrt_plan(
    terrain_cfg: TerrainConfig,
    params: ControllerParams,
    executor: Executor | None = None,
    settings: RRTSettings = RRTSettings(),
    planner_settings: PlannerSettings = PlannerSettings(),
    on_progress: Callable[[RRTProgress], None] | None = None,
) -> RRTResult:
    """Grow an RRT from the terrain's start pose until it reaches the goal or a budget runs out.

    Args:
        terrain_cfg: a terrain loaded from a file (workers load it by path).
        params: the low-level controller's parameters.
        executor: runs the moves of an extension in parallel; SerialExecutor if None.
        settings: the RRT's tuning and budgets.
        planner_settings: the footstep MDP (placement grid, reward, max_steps caps a path's length).
        on_progress: called after every extension.

    Returns:
        An RRTResult; `result.plan` can be written with `plan_io.write_plan`.
    """
    if terrain_cfg.path is None:
        raise ValueError("the terrain must come from a file (workers load it by path)")
    if settings.actions_per_extension > planner_settings.n_actions:
        raise ValueError(
            f"actions_per_extension = {settings.actions_per_extension} exceeds the "
            f"{planner_settings.n_actions} placements of the action grid"
        )
    if planner_settings.max_steps < 1:
        raise ValueError(f"max_steps must be >= 1 for the tree to grow, got {planner_settings.max_steps}")
    executor = executor or SerialExecutor()
    rng = np.random.default_rng(settings.seed)
    mdp = FootstepMDP(terrain_cfg, params, planner_settings)
    try:
        root = mdp.root()
        sampler = PoseSampler(mdp, root, settings)
        tree = Tree(root, planner_settings.max_steps)
        expansions = failed_moves = 0
        goal_index: int | None = None
        time_to_goal: float | None = None
        start = time.perf_counter()
        while True:
            if expansions >= settings.max_expansions:
                stop_reason = "max_expansions"
                break
            if settings.budget_s is not None and time.perf_counter() - start >= settings.budget_s:
                stop_reason = "budget"
                break
            target = sampler.sample(rng)
            parent_index = tree.nearest(target, settings)
            parent = tree.nodes[parent_index]
            actions = mdp.actions(parent.state)
            # Sorted so a batch reads in grid order; which placements were drawn is what matters.
            chosen = np.sort(rng.choice(len(actions), size=settings.actions_per_extension, replace=False))
            jobs = [ExpandJob.of(mdp, parent.state, actions[i]) for i in chosen]
            transitions: list[Transition] = run_expand_jobs(executor, jobs)
            expansions += 1
            survivors = [t for t in transitions if not t.failed]
            failed_moves += len(transitions) - len(survivors)
            reached = [t for t in survivors if t.success]
            if reached:
                goal_index = tree.add(TreeNode(reached[0].state, parent_index, reached[0], parent.depth + 1))
                time_to_goal = time.perf_counter() - start
            elif survivors:
                poses = np.stack([project(t.state) for t in survivors])
                closest = survivors[int(np.argmin(weighted_distance(poses, target, settings)))]
                tree.add(TreeNode(closest.state, parent_index, closest, parent.depth + 1))
            if on_progress is not None:
                on_progress(RRTProgress(
                    expansions, expansions * settings.actions_per_extension, failed_moves, len(tree), tree.best_cg_x,
                    time.perf_counter() - start,
                ))
            if goal_index is not None:
                stop_reason = "goal"
                break
        wall = time.perf_counter() - start
    finally:
        mdp.close()

    best_index = goal_index if goal_index is not None else tree.furthest()
    moves = expansions * settings.actions_per_extension
    search = SearchResult(
        success=goal_index is not None,
        best=tree.path_node(best_index, planner_settings.gamma),
        n_expanded=expansions,
        n_expand_calls=expansions,
        n_generated=moves,
        n_failed=failed_moves,
        depth_reached=tree.max_depth,
        stop_reason=stop_reason,
        log=(),
        failures=(),  # failed moves are counted, not kept: each holds a whole move's traces
    )
    plan = PlanResult(search, root, wall, moves, planner_settings, width=0)
    return RRTResult(
        success=goal_index is not None,
        wall_s=wall,
        time_to_goal_s=time_to_goal,
        expansions=expansions,
        moves_simulated=moves,
        failed_moves=failed_moves,
        tree_size=len(tree),
        best_cg_x=tree.best_cg_x,
        stop_reason=stop_reason,
        plan=plan,
        settings=settings,
    )
