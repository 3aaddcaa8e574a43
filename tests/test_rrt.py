"""The RRT baseline (section V) on flat ground with the goal line moved close to the start.

Moves take ~50 ms each, so every run here is a handful of extensions; the whole file takes seconds.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from quadclimb.artifacts import provenance
from quadclimb.baselines.rrt import RRTProgress, RRTResult, RRTSettings, rrt_plan, weighted_distance
from quadclimb.config import dump_terrain, load_terrain, resolve_obstacle
from quadclimb.highlevel.mdp import FootstepMDP, PlannerSettings
from quadclimb.highlevel.plan_io import load_plan, write_plan
from quadclimb.lowlevel.params import load_params
from quadclimb.parallel import SerialExecutor
from quadclimb.robot import CRAWL_ORDER
from quadclimb.sim import SimSettings

REPO = Path(__file__).resolve().parents[1]
# A committed controller, not the shipped one, so a retraining cannot decide whether a 40-node
# tree reaches the goal: the one shipped before issue 11 does in 20 extensions; the one retrained
# on flat and the 2.6 cm step did not in 80 (its moves to these random placements fail more).
PARAMS_PATH = REPO / "results" / "lowlevel_eval" / "lowlevel_before_issue11.yaml"
# Just past the start: the rear feet (7.5 cm behind the body centre) still have to cross it, a
# few footsteps of walking that a short random tree manages.
NEAR_GOAL_X = 0.005
SHORT = RRTSettings(max_expansions=8, seed=0)


@pytest.fixture(scope="module")
def params():
    return load_params(PARAMS_PATH)


@pytest.fixture(scope="module")
def near_flat(tmp_path_factory):
    """flat.yaml with the goal line at NEAR_GOAL_X, written to a file: workers load terrains by path."""
    flat = load_terrain(resolve_obstacle("flat"))
    near = dataclasses.replace(flat, name="flat_near_goal", goal_x=NEAR_GOAL_X)
    return dump_terrain(near, tmp_path_factory.mktemp("terrain") / "flat_near_goal.yaml")


@pytest.fixture(scope="module")
def short_run(near_flat, params):
    progress: list[RRTProgress] = []
    result = rrt_plan(near_flat, params, SerialExecutor(), SHORT, on_progress=progress.append)
    return result, progress


@pytest.fixture(scope="module")
def goal_run(near_flat, params) -> RRTResult:
    # The goal line itself (no planner margin past it): what "a few footsteps" above means.
    return rrt_plan(near_flat, params, SerialExecutor(), RRTSettings(max_expansions=40, seed=1),
                    planner_settings=PlannerSettings(goal_margin_m=0.0))


def check_path_replays(result: RRTResult, terrain, params) -> None:
    """The returned path is a chain of good moves from the root: re-simulating its actions from
    the root, each in turn from the previous transition's state, gives exactly its states."""
    transitions = result.plan.best.transitions
    mdp = FootstepMDP(terrain, params, result.plan.settings)
    try:
        state = mdp.root()
        assert np.array_equal(state.omega, result.plan.root.omega)
        for k, tr in enumerate(transitions):
            assert not tr.failed
            assert tr.action.foot == CRAWL_ORDER[k % 4] == state.next_foot
            again = mdp.step(state, tr.action)
            assert np.array_equal(again.state.omega, tr.state.omega)
            assert again.state.steps == tr.state.steps == k + 1
            state = tr.state
    finally:
        mdp.close()
    assert result.plan.best.state is (transitions[-1].state if transitions else result.plan.root)
    assert result.plan.best.path == tuple(t.action for t in transitions)


def test_a_short_run_keeps_a_consistent_tree_and_a_valid_path(short_run, near_flat, params):
    result, progress = short_run
    assert result.stop_reason == "max_expansions" and not result.success and result.time_to_goal_s is None
    assert result.expansions == SHORT.max_expansions
    assert result.moves_simulated == result.expansions * SHORT.actions_per_extension
    assert result.plan.moves_simulated == result.moves_simulated
    # One progress report per extension. An extension adds exactly one node when at least one of
    # its moves survived and none when all failed; failures happen (so that rule is exercised).
    assert [p.expansions for p in progress] == list(range(1, result.expansions + 1))
    assert progress[-1].failed_moves == result.failed_moves > 0
    previous = RRTProgress(expansions=0, moves_simulated=0, failed_moves=0, tree_size=1, best_cg_x=0.0, elapsed_s=0.0)
    for p in progress:
        assert p.moves_simulated - previous.moves_simulated == SHORT.actions_per_extension
        failed_now = p.failed_moves - previous.failed_moves
        assert p.tree_size - previous.tree_size == (1 if failed_now < SHORT.actions_per_extension else 0)
        previous = p
    assert progress[-1].tree_size == result.tree_size
    # Without the goal, the plan is the path to the furthest node.
    assert result.tree_size > 1, "no extension survived: the path check below would be vacuous"
    assert result.plan.best.state.cg[0] == result.best_cg_x == max(p.best_cg_x for p in progress)
    check_path_replays(result, near_flat, params)


def test_reaching_the_goal_stops_with_a_successful_path(goal_run, near_flat, params):
    result = goal_run
    assert result.success and result.plan.success and result.stop_reason == "goal"
    assert result.expansions < 40 and result.time_to_goal_s is not None
    assert result.time_to_goal_s <= result.wall_s
    path = result.plan.best.transitions
    assert path[-1].success and not any(t.terminal for t in path[:-1])
    final = result.plan.best.state
    assert np.all(final.feet[:, 0] > NEAR_GOAL_X) and final.cg[0] > NEAR_GOAL_X
    check_path_replays(result, near_flat, params)
    gamma = result.plan.settings.gamma
    assert result.plan.best.g == pytest.approx(sum(gamma**k * t.reward for k, t in enumerate(path)))


def test_the_same_seed_gives_the_same_tree_and_another_seed_another(short_run, near_flat, params):
    first, _ = short_run
    again = rrt_plan(near_flat, params, SerialExecutor(), SHORT)
    other = rrt_plan(near_flat, params, SerialExecutor(), dataclasses.replace(SHORT, seed=7))

    def fingerprint(r: RRTResult):
        return ([a.index for a in r.plan.best.path], r.tree_size, r.failed_moves, r.best_cg_x)

    assert fingerprint(again) == fingerprint(first)
    assert np.array_equal(again.plan.best.state.omega, first.plan.best.state.omega)
    assert fingerprint(other) != fingerprint(first)


def test_the_plan_is_written_and_read_back_by_the_replay(goal_run, near_flat, params, tmp_path):
    prov = provenance(command="test_rrt", seed=goal_run.settings.seed, configs={"obstacle": near_flat.path},
                      rrt_settings=dataclasses.asdict(goal_run.settings))
    plan_json = write_plan(goal_run.plan, tmp_path / "plan", near_flat, params, prov, SimSettings())
    loaded = load_plan(plan_json)
    doc = loaded.document
    assert doc["success"] is True
    assert doc["totals"]["stop_reason"] == "goal"
    assert doc["totals"]["moves_simulated"] == goal_run.moves_simulated
    assert [f["action_index"] for f in doc["footsteps"]] == [a.index for a in goal_run.plan.best.path]
    rows = sum(t.info["record"].outcome.control_steps for t in goal_run.plan.best.transitions)
    assert loaded.arrays["q"].shape == (rows, 12)


def test_distance_wraps_yaw_and_weights_height_and_heading():
    settings = RRTSettings(z_weight=2.0, yaw_weight_m_per_rad=0.1)
    target = np.array([0.0, 0.0, 0.0, math.radians(179.0)])
    poses = np.array([
        [0.0, 0.0, 0.0, math.radians(-179.0)],  # 2 degrees away across the wrap, not 358
        [0.03, 0.04, 0.0, target[3]],
        [0.0, 0.0, 0.01, target[3]],
    ])
    d = weighted_distance(poses, target, settings)
    assert d == pytest.approx([0.1 * math.radians(2.0), 0.05, 0.02])


def test_bad_settings_are_refused(near_flat, params):
    with pytest.raises(ValueError, match="goal_bias"):
        RRTSettings(goal_bias=1.5)
    with pytest.raises(ValueError, match="budget_s"):
        RRTSettings(budget_s=0.0)
    with pytest.raises(ValueError, match="placements"):
        rrt_plan(near_flat, params, settings=RRTSettings(actions_per_extension=16))
    with pytest.raises(ValueError, match="from a file"):
        rrt_plan(dataclasses.replace(near_flat, path=None), params)
