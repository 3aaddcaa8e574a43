"""The footstep MDP, the parallel beam expansion and the labelling rules (few, short moves)."""

from __future__ import annotations

import dataclasses
import types
from pathlib import Path

import numpy as np
import pytest

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.highlevel.commands import ACTION_GRIDS, planner_settings
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.labels import load_hand_labels, progress_heuristic, suboptimal_actions
from quadclimb.highlevel.mdp import FootAction, FootstepMDP, PlannerSettings, state_key
from quadclimb.highlevel.planner import BeamExpander, plan_footsteps
from quadclimb.lowlevel.params import DEFAULT_INITIAL
from quadclimb.parallel import ProcessExecutor, SerialExecutor
from quadclimb.robot import CRAWL_ORDER
from quadclimb.schema import ConfigError

PARAMS = DEFAULT_INITIAL


@pytest.fixture(scope="module")
def step_mdp():
    mdp = FootstepMDP(load_terrain(resolve_obstacle("step2_6cm")), PARAMS)
    yield mdp
    mdp.close()


def test_actions_are_the_grid_around_the_nominal_position_on_the_terrain(step_mdp):
    root = step_mdp.root()
    assert root.next_foot == CRAWL_ORDER[0] == 0
    actions = step_mdp.actions(root)
    assert len(actions) == PlannerSettings().n_actions == 15
    nominal = step_mdp.nominal_position(root, 0)
    r = step_mdp.world.robot.foot_radius
    for a in actions:
        assert a.foot == 0
        assert a.target[0] == pytest.approx(nominal[0] + a.offset[0], abs=1e-3)  # yaw ~ 0 at the start
        on_step = a.target[0] > 0.10
        assert a.target[2] == pytest.approx((0.026 if on_step else 0.0) + r)
    assert {a.index for a in actions} == set(range(15))


def test_step_is_deterministic_and_its_reward_adds_up(step_mdp):
    root = step_mdp.root()
    action = step_mdp.actions(root)[9]  # dx 0.05, dy 0: onto the step
    a = step_mdp.step(root, action)
    b = step_mdp.step(root, action)
    assert a.reward == b.reward
    assert np.array_equal(a.state.omega, b.state.omega)
    parts = a.info["record"].reward_parts
    assert a.reward == pytest.approx(sum(parts.values()))
    assert parts["progress"] == pytest.approx(100.0 * (a.state.cg[0] - root.cg[0]))
    assert a.state.steps == 1 and a.state.next_foot == CRAWL_ORDER[1]
    assert a.state.sim_time == pytest.approx(a.info["record"].duration)
    with pytest.raises(ValueError, match="is next"):
        step_mdp.step(a.state, action)  # LF again, but RR moves next


def test_goal_test_needs_all_feet_and_the_cg_past_the_line(step_mdp):
    root = step_mdp.root()
    assert not step_mdp.is_goal(root, np.ones(4, bool))
    shifted = type(root)(root.compact, root.omega, root.feet + [0.3, 0, 0], root.cg + [0.3, 0, 0], 0, 0.0)
    assert step_mdp.is_goal(shifted, np.ones(4, bool))
    assert not step_mdp.is_goal(shifted, np.array([True, True, True, False]))


def test_parallel_expansion_finds_the_same_plan_as_serial():
    cfg = load_terrain(resolve_obstacle("flat"))
    settings = planner_settings(9, max_steps=2)
    serial = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=2, settings=settings)
    with ProcessExecutor(2) as pool:
        parallel = plan_footsteps(cfg, PARAMS, progress_heuristic, pool, width=2, settings=settings)
    assert [a.index for a in serial.best.path] == [a.index for a in parallel.best.path]
    assert serial.best.g == parallel.best.g
    assert serial.moves_simulated == parallel.moves_simulated == 9 + 2 * 9


def test_the_expander_simulates_a_placement_once_however_often_it_is_asked():
    # A fallback search meets the first search's nodes again: their moves come from the record.
    cfg = load_terrain(resolve_obstacle("step2_6cm"))
    mdp = FootstepMDP(cfg, PARAMS, planner_settings(5))
    try:
        expander = BeamExpander(mdp, SerialExecutor())
        root = mdp.root()
        first = expander([root])[0]
        moves, screened = expander.moves, dict(expander.screened)
        again = expander([root])[0]
        assert expander.moves == moves > 0 and dict(expander.screened) == screened
        assert all(a is b for a, b in zip(first, again))
        child = next(t.state for t in first if not t.terminal)
        expander([child, root])
        assert expander.moves > moves  # a new state is simulated, the root is not
    finally:
        mdp.close()


@pytest.mark.parametrize(
    "stop_reason, success, widths",
    [("exhausted", False, (1, 3)), ("max_depth", False, (1,)), ("dominated", True, (1,))],
)
def test_a_fallback_width_searches_again_only_after_a_dead_end(monkeypatch: pytest.MonkeyPatch, stop_reason, success, widths):
    import quadclimb.highlevel.planner as planner_module

    searched = []
    real = planner_module.beam_search

    def first_one_ends(root, expand, value, width, **kwargs):
        searched.append(width)
        result = real(root, lambda states: [[] for _ in states], value, width, **kwargs)  # no move simulated
        return dataclasses.replace(result, stop_reason=stop_reason, success=success) if len(searched) == 1 else result

    monkeypatch.setattr(planner_module, "beam_search", first_one_ends)
    cfg = load_terrain(resolve_obstacle("flat"))
    result = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=1, settings=planner_settings(5), fallback_width=3)
    assert tuple(searched) == widths and result.widths_searched == widths and result.width == widths[-1]


def test_a_clearance_fails_moves_that_pass_closer_to_the_terrain_and_zero_is_the_paper_planner(step_mdp):
    # The tibias stand 8-15 mm above flat ground: a 2 cm clearance fails the first move at its
    # first control step, with its own kind; no clearance (the default) leaves the move as it was.
    terrain = load_terrain(resolve_obstacle("step2_6cm"))
    assert PlannerSettings().clearance_m == 0.0 and step_mdp.limits.clearance == 0.0
    strict = FootstepMDP(terrain, PARAMS, dataclasses.replace(PlannerSettings(), clearance_m=0.02))
    try:
        assert strict.limits.clearance == 0.02
        root = strict.root()
        action = strict.actions(root)[7]
        failed = strict.step(root, action)
        assert failed.terminal and not failed.success
        assert failed.info["record"].status == "clearance" and failed.info["record"].outcome.control_steps == 1
    finally:
        strict.close()
    plain = step_mdp.step(step_mdp.root(), step_mdp.actions(step_mdp.root())[7])
    assert plain.info["record"].status != "clearance"


def test_a_slip_tolerance_fails_planned_moves_whose_support_feet_drift_more(step_mdp):
    # From the root of step2_6cm, placement 3 lets a support foot drift about 6 mm and placement 1
    # about 2 mm: a 4 mm tolerance fails the first as a support slip and keeps the second; the
    # default (10 mm, the move's own limit) reaches both.
    terrain = load_terrain(resolve_obstacle("step2_6cm"))
    assert PlannerSettings().slip_tolerance_m == 0.010 and step_mdp.limits.slip_tolerance == 0.010
    strict = FootstepMDP(terrain, PARAMS, dataclasses.replace(PlannerSettings(), slip_tolerance_m=0.004))
    try:
        assert strict.limits.slip_tolerance == 0.004
        root = strict.root()
        drifted = strict.step(root, strict.actions(root)[3])
        assert drifted.terminal and not drifted.success and drifted.info["record"].status == "support_slip"
        assert drifted.info["record"].outcome.max_support_drift > 0.004
        steady = strict.step(root, strict.actions(root)[1])
        assert steady.info["record"].status == "reached"
    finally:
        strict.close()
    plain = step_mdp.step(step_mdp.root(), step_mdp.actions(step_mdp.root())[3])
    assert plain.info["record"].status == "reached" and 0.004 < plain.info["record"].outcome.max_support_drift < 0.010


def test_suboptimal_rules_cover_the_paper_kinds(step_mdp):
    root = step_mdp.root()
    best = step_mdp.actions(root)[9]
    alternatives = suboptimal_actions(step_mdp, root, best)
    rules = {rule for rule, _ in alternatives}
    assert rules == {"short", "backward", "edge", "destabilise", "overreach"}
    # 25 rules (31 with a face ahead, as here), less those that coincide with a* or one another
    assert 25 <= len(alternatives) <= 31
    assert len(alternatives) * 16 >= 400  # the paper's 400 tuples over 16 states
    offsets = [a.offset for _, a in alternatives]
    assert best.offset not in offsets and len(set(offsets)) == len(offsets)
    edge = [a for rule, a in alternatives if rule == "edge"]
    assert all(abs(abs(a.target[0] - 0.10) - 0.005) < 1e-3 for a in edge)


def test_action_grids_and_bad_action_counts():
    for n, (dx, dy) in ACTION_GRIDS.items():
        assert planner_settings(n).n_actions == n == len(dx) * len(dy)
    with pytest.raises(ConfigError, match="--actions"):
        planner_settings(7)


def test_hand_labels_file(tmp_path: Path):
    good = tmp_path / "hand.yaml"
    good.write_text("schema_version: 1\nkind: footstep_hand_labels\nsteps: [[0.05, 0.0], [0.07, 0.015]]\n")
    assert load_hand_labels(good) == [(0.05, 0.0), (0.07, 0.015)]
    bad = tmp_path / "bad.yaml"
    bad.write_text("schema_version: 1\nkind: footstep_hand_labels\nsteps: [[0.05], [0.07, 0.015]]\n")
    with pytest.raises(ConfigError, match=r"steps\[0\]"):
        load_hand_labels(bad)


def test_progress_heuristic_prefers_progress():
    phi = np.zeros((2, len(FEATURE_NAMES)))
    phi[:, FEATURE_NAMES.index("cg_to_goal")] = [0.2, 0.1]
    values = progress_heuristic(phi)
    assert values[1] > values[0]


def _same_transition(a, b) -> bool:
    oa, ob = a.info["record"].outcome, b.info["record"].outcome
    return (
        oa.status == ob.status
        and a.reward == b.reward
        and np.array_equal(oa.targets, ob.targets)
        and np.array_equal(oa.base_positions, ob.base_positions)
        and np.array_equal(oa.joint_positions, ob.joint_positions)
        and np.array_equal(oa.support_margin_trace, ob.support_margin_trace)
        and np.array_equal(a.state.omega, b.state.omega)
        and oa.final_foot_error == ob.final_foot_error
        and oa.min_face_distance == ob.min_face_distance
    )


@pytest.mark.parametrize("settings", [PlannerSettings.exhaustive(), PlannerSettings()], ids=["plain", "early_ends"])
def test_step_many_shares_the_centering_and_changes_nothing(settings):
    mdp = FootstepMDP(load_terrain(resolve_obstacle("step4cm")), PARAMS, settings)
    try:
        root = mdp.root()
        actions = mdp.actions(root)[::2]  # 8 placements, on the ground and onto the step
        single = [mdp.step(root, a) for a in actions]
        shared = mdp.step_many(root, actions)
        assert all(_same_transition(a, b) for a, b in zip(single, shared))
        records = [t.info["record"] for t in shared]
        # the centering phase was simulated once: the seconds actually simulated are fewer
        assert sum(r.simulated_s for r in records) < sum(r.duration for r in records) - 0.1 * (len(actions) - 1)
    finally:
        mdp.close()


def test_step_many_runs_apart_a_goal_the_shared_steps_would_have_reached(step_mdp):
    root = step_mdp.root()
    far = step_mdp.actions(root)[9]
    foot = root.feet[root.next_foot]
    here = FootAction(99, root.next_foot, (0.0, 0.0), (float(foot[0]), float(foot[1]), float(foot[2])))
    single = [step_mdp.step(root, a) for a in (far, here)]
    shared = step_mdp.step_many(root, [far, here])
    assert single[1].info["record"].status == "reached" and single[1].info["record"].duration < 0.1
    assert all(_same_transition(a, b) for a, b in zip(single, shared))


def test_planner_settings_round_trip_through_a_plan_file():
    import dataclasses
    import json

    for settings in (PlannerSettings(), PlannerSettings.exhaustive(), PlannerSettings(siblings_per_job=1)):
        recorded = json.loads(json.dumps(dataclasses.asdict(settings)))
        assert PlannerSettings.from_dict(recorded) == settings
    old = {k: v for k, v in dataclasses.asdict(PlannerSettings()).items() if k not in ("lookahead", "early_ends", "siblings_per_job")}
    assert PlannerSettings.from_dict(old) == PlannerSettings.exhaustive(siblings_per_job=1)  # the planner before them
    with pytest.raises(TypeError, match="unknown"):
        PlannerSettings.from_dict({**old, "beam_temperature": 1.0})


def test_planner_goal_line_is_a_margin_beyond_the_goal_and_old_plans_had_none(step_mdp):
    root = step_mdp.root()
    assert step_mdp.goal_line_x == pytest.approx(step_mdp.cfg.goal_x + 0.02)
    # 1 cm past goal.x: a climb by DESIGN.md's rule, not yet one by the planner's goal test.
    past = step_mdp.cfg.goal_x + 0.01 - root.feet[:, 0].min()
    shifted = type(root)(root.compact, root.omega, root.feet + [past, 0, 0], root.cg + [past + 0.05, 0, 0], 0, 0.0)
    assert not step_mdp.is_goal(shifted, np.ones(4, bool))
    no_margin = FootstepMDP(step_mdp.cfg, PARAMS, PlannerSettings(goal_margin_m=0.0))
    try:
        assert no_margin.is_goal(shifted, np.ones(4, bool))
    finally:
        no_margin.close()
    import dataclasses

    before = {k: v for k, v in dataclasses.asdict(PlannerSettings()).items() if k not in ("goal_margin_m", "rest_s")}
    old = PlannerSettings.from_dict(before)
    assert (old.goal_margin_m, old.rest_s) == (0.0, 0.0)


def test_a_move_reaching_the_goal_line_rests_on_its_last_targets_before_it_is_judged():
    # A goal line 30 cm behind flat ground's goal, which the start already passes: the first
    # completed move is a goal.
    cfg = load_terrain(resolve_obstacle("flat"))
    runs = {}
    for rest_s in (0.0, 0.5):
        mdp = FootstepMDP(cfg, PARAMS, PlannerSettings(goal_margin_m=-0.3, rest_s=rest_s))
        try:
            root = mdp.root()
            runs[rest_s] = mdp.step(root, mdp.actions(root)[7])  # dx 0.03, dy 0
        finally:
            mdp.close()
    moved, rested = runs[0.0], runs[0.5]
    assert moved.success and rested.success and rested.terminal
    a, b = moved.info["record"].outcome, rested.info["record"].outcome
    n = b.control_steps - a.control_steps
    assert n == 30 and b.duration == pytest.approx(a.duration + 0.5)  # 0.5 s at 60 Hz control
    np.testing.assert_array_equal(b.targets[: a.control_steps], a.targets)  # the move itself is unchanged
    np.testing.assert_array_equal(b.targets[a.control_steps:], np.tile(a.targets[-1], (n, 1)))  # then it holds
    assert not np.array_equal(b.joint_positions[-1], a.joint_positions[-1])  # and the robot settles meanwhile
    assert rested.reward == moved.reward  # resting costs no reward
    assert rested.state.sim_time == pytest.approx(moved.state.sim_time + 0.5)


def _noise_file(tmp_path: Path, name: str, **changes) -> Path:
    """configs/noise/mild.yaml with some keys changed, as a file of its own."""
    import yaml

    document = yaml.safe_load((Path(__file__).parents[1] / "configs" / "noise" / "mild.yaml").read_text())
    document.update(name=name, **changes)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


def test_a_move_must_also_succeed_in_the_perturbed_worlds(tmp_path: Path, step_mdp):
    # The first move onto the step, reached in the planner's world, is run again in two copies
    # of it: in copies at `none` it is reached there too and the transition is the plain one;
    # on feet with a twentieth of their friction it slips there, and the transition fails with
    # the failure penalty and the perturbed world's kind. The plain move is made in the module's
    # MDP, after the moves of the tests above: its root must not remember them.
    terrain = load_terrain(resolve_obstacle("step2_6cm"))
    root = step_mdp.root()
    action = step_mdp.actions(root)[9]
    plain = step_mdp.step(root, action)
    assert plain.info["record"].status == "reached" and plain.info["record"].perturbed_moves == 0
    calm = FootstepMDP(terrain, PARAMS, dataclasses.replace(PlannerSettings(), perturbed_worlds=2, perturbed_noise="none"))
    icy = FootstepMDP(terrain, PARAMS, dataclasses.replace(
        PlannerSettings(), perturbed_worlds=2, perturbed_noise=str(_noise_file(tmp_path, "icy", friction_scale=[0.05, 0.05]))))
    try:
        checked = calm.step(calm.root(), action)
        assert _same_transition(plain, checked)
        record = checked.info["record"]
        assert record.perturbed_moves == 2 and record.simulated_s == pytest.approx(3 * record.duration)
        failed = icy.step(icy.root(), action)
        record = failed.info["record"]
        assert record.status.startswith("perturbed_") and record.status != "perturbed_reached"
        assert failed.terminal and not failed.success
        assert record.reward_parts["failure"] == -PlannerSettings().failure_penalty
        assert record.perturbed_moves == 1  # the first world that fails decides
        # The planner's own world is untouched by the copies: the state after is the plain move's.
        assert np.array_equal(failed.state.omega, plain.state.omega)
    finally:
        calm.close()
        icy.close()


def test_perturbed_verdicts_do_not_depend_on_how_the_moves_are_run():
    # With servo noise in the copies, each (state, placement) draws its own fixed stream: moves
    # run one by one, again, or sharing their centering phase get the same verdicts.
    settings = dataclasses.replace(PlannerSettings(), perturbed_worlds=2, perturbed_noise="hard")
    mdp = FootstepMDP(load_terrain(resolve_obstacle("step4cm")), PARAMS, settings)
    try:
        root = mdp.root()
        actions = mdp.actions(root)[::3]
        single = [mdp.step(root, a) for a in actions]
        shared = mdp.step_many(root, list(reversed(actions)))[::-1]
        again = [mdp.step(root, a) for a in actions]
        for a, b, c in zip(single, shared, again):
            assert _same_transition(a, b) and _same_transition(a, c)
            assert a.info["record"].perturbed_moves == b.info["record"].perturbed_moves
        statuses = {t.info["record"].status for t in single}
        assert "reached" in statuses and any(s.startswith("perturbed_") for s in statuses)  # both verdicts met
    finally:
        mdp.close()


def test_perturbed_worlds_must_not_be_negative_and_old_plans_had_none():
    with pytest.raises(ValueError, match="perturbed_worlds"):
        PlannerSettings(perturbed_worlds=-1)
    recorded = {k: v for k, v in dataclasses.asdict(PlannerSettings()).items() if not k.startswith("perturbed_")}
    assert PlannerSettings.from_dict(recorded).perturbed_worlds == 0


def test_a_plan_with_no_move_surviving_the_perturbed_worlds_is_searched_again_without(tmp_path: Path):
    # On feet with a twentieth of their friction the search with the perturbed worlds finds no
    # plan, and the plan is the plain search's, its counts over both searches and the fallback
    # recorded.
    cfg = load_terrain(resolve_obstacle("flat"))
    base = planner_settings(9, max_steps=2)
    plain = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=2, settings=base)
    icy = str(_noise_file(tmp_path, "icy", friction_scale=[0.05, 0.05]))
    fell_back = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=2,
                               settings=dataclasses.replace(base, perturbed_worlds=2, perturbed_noise=icy))
    assert [a.index for a in fell_back.best.path] == [a.index for a in plain.best.path] and fell_back.best.g == plain.best.g
    assert fell_back.perturbed_fallback_from == 2 and fell_back.settings.perturbed_worlds == 0
    # the first search's first depth at least, then the plain one's moves, simulated or carried over
    assert fell_back.moves_simulated + fell_back.moves_carried >= 9 + plain.moves_simulated
    assert fell_back.perturbed_moves > 0 and any(k.startswith("perturbed_") for k in fell_back.move_outcomes)


def test_without_the_perturbed_worlds_the_tight_slip_tolerance_is_searched_before_the_default(monkeypatch: pytest.MonkeyPatch):
    # The margins are given up in the order (worlds, slip) = (3, 6 mm), (3, default), (0, 6 mm),
    # (0, default), stopping at the first plan; before session 22 (0, 6 mm) was never searched.
    # Here only the searches without the perturbed worlds find a plan.
    import quadclimb.highlevel.planner as planner_module

    searched = []
    real = planner_module._plan_footsteps

    def plan_only_in_one_world(terrain, params, value, executor, width, settings, *rest):
        searched.append((settings.perturbed_worlds, settings.slip_tolerance_m))
        result = real(terrain, params, value, executor, width, settings, *rest)
        return dataclasses.replace(result, search=dataclasses.replace(result.search, success=settings.perturbed_worlds == 0))

    monkeypatch.setattr(planner_module, "_plan_footsteps", plan_only_in_one_world)
    cfg = load_terrain(resolve_obstacle("flat"))
    robust = dataclasses.replace(planner_settings(9, max_steps=1), perturbed_worlds=3, slip_tolerance_m=0.006)
    result = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=1, settings=robust)
    assert searched == [(3, 0.006), (3, 0.010), (0, 0.006)]
    assert result.perturbed_fallback_from == 3 and result.slip_fallback_from is None
    assert result.settings.perturbed_worlds == 0 and result.settings.slip_tolerance_m == 0.006


def test_a_plan_with_no_move_within_the_slip_tolerance_is_searched_again_at_the_default():
    # No placement from flat ground's start keeps every support foot within 0.1 mm: the plan is
    # the default search's, its counts over both searches and the tolerance given up recorded;
    # perturbed worlds are kept while the looser tolerance finds a plan.
    cfg = load_terrain(resolve_obstacle("flat"))
    base = planner_settings(9, max_steps=2)
    plain = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=2, settings=base)
    assert plain.slip_fallback_from is None
    fell_back = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=2,
                               settings=dataclasses.replace(base, slip_tolerance_m=0.0001))
    assert [a.index for a in fell_back.best.path] == [a.index for a in plain.best.path] and fell_back.best.g == plain.best.g
    assert fell_back.slip_fallback_from == 0.0001 and fell_back.settings.slip_tolerance_m == PlannerSettings().slip_tolerance_m
    assert fell_back.perturbed_fallback_from is None
    assert fell_back.moves_simulated >= 9 + plain.moves_simulated and fell_back.move_outcomes.get("support_slip", 0) >= 9


@pytest.mark.parametrize("given_up", ["slip", "worlds"])
def test_a_search_with_a_margin_given_up_takes_over_the_moves_that_end_the_same(tmp_path: Path, given_up: str):
    # A search at the default slip tolerance after one at 3 mm (some moves from flat ground's
    # start drift 3-10 mm, most less), or without perturbed worlds after one with two of `mild`'s
    # (some moves fail in them, most do not): its plan is the plain search's to the bit, and the
    # moves it took over are the ones it did not simulate.
    import quadclimb.highlevel.planner as planner_module

    cfg = load_terrain(resolve_obstacle("flat"))
    base = planner_settings(9, max_steps=2)
    plain = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=2, settings=base)
    if given_up == "slip":
        tight = dataclasses.replace(base, slip_tolerance_m=0.003)
    else:
        mild = str(_noise_file(tmp_path, "mildish", friction_scale=[0.5, 0.7]))
        tight = dataclasses.replace(base, perturbed_worlds=2, perturbed_noise=mild)
    first = planner_module._plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), 2, tight, False, None, None, None, [])
    statuses = first.move_outcomes
    assert statuses.get("reached", 0) > 0 and any(k in ("support_slip", "perturbed_support_slip") or k.startswith("perturbed_")
                                                  for k in statuses)  # both kinds of move met
    fell_back = plan_footsteps(cfg, PARAMS, progress_heuristic, SerialExecutor(), width=2, settings=tight)
    assert dataclasses.replace(fell_back.settings, perturbed_noise=base.perturbed_noise) == base and not first.success
    assert [a.index for a in fell_back.best.path] == [a.index for a in plain.best.path] and fell_back.best.g == plain.best.g
    assert state_key(fell_back.best.state) == state_key(plain.best.state)
    assert fell_back.moves_carried > 0
    assert fell_back.moves_simulated == first.moves_simulated + plain.moves_simulated - fell_back.moves_carried


def test_a_robust_beam_search_runs_in_the_perturbed_worlds_only_the_moves_its_beam_can_take(tmp_path: Path):
    # Judging every reached move in the perturbed worlds, or only those the beam search asks
    # for (`defer_perturbed`), gives the same plan to the bit, with fewer perturbed runs.
    from quadclimb.highlevel.search import beam_search

    cfg = load_terrain(resolve_obstacle("flat"))
    slippery = str(_noise_file(tmp_path, "slippery", friction_scale=[0.5, 0.7]))
    settings = dataclasses.replace(planner_settings(9, max_steps=2), perturbed_worlds=2, perturbed_noise=slippery)
    results, expanders = [], []
    for defer in (False, True):
        mdp = FootstepMDP(cfg, PARAMS, settings)
        try:
            expander = BeamExpander(mdp, SerialExecutor(), defer_perturbed=defer)
            score = lambda states: progress_heuristic(np.stack([mdp.features(s) for s in states]))  # noqa: E731
            results.append(beam_search(mdp.root(), expander, score, 2, max_depth=2, gamma=settings.gamma,
                                       confirm=expander.confirm if defer else None))
            expanders.append(expander)
        finally:
            mdp.close()
    eager, deferred = results
    assert [a.index for a in deferred.best.path] == [a.index for a in eager.best.path] and deferred.best.g == eager.best.g
    assert state_key(deferred.best.state) == state_key(eager.best.state)
    assert deferred.best.transitions and all(t.info["record"].perturbed_moves == 2 for t in deferred.best.transitions)
    assert any(k.startswith("perturbed_") for k in expanders[0].outcomes)  # some moves fail in the worlds
    assert expanders[1].unjudged() > 0 and expanders[1].perturbed_moves < expanders[0].perturbed_moves
    assert expanders[0].unjudged() == 0 and expanders[1].moves == expanders[0].moves


def _record(status: str, drift: float = 0.002):
    return types.SimpleNamespace(status=status, outcome=types.SimpleNamespace(max_support_drift=drift))


def test_which_moves_carry_over_to_a_search_with_a_margin_given_up():
    from quadclimb.highlevel.planner import carries_over

    tight = PlannerSettings(slip_tolerance_m=0.006, perturbed_worlds=3)
    loose, alone, alone_tight = (dataclasses.replace(tight, slip_tolerance_m=0.010), dataclasses.replace(tight, perturbed_worlds=0),
                                 dataclasses.replace(tight, slip_tolerance_m=0.010, perturbed_worlds=0))
    # a looser tolerance, the same worlds: everything but a slip
    assert carries_over(_record("reached"), tight, loose) and carries_over(_record("clearance"), tight, loose)
    assert carries_over(_record("perturbed_tip_over"), tight, loose)
    assert not carries_over(_record("support_slip"), tight, loose)
    assert not carries_over(_record("perturbed_support_slip"), tight, loose)
    # a tighter tolerance: only moves whose feet stayed within it, never the perturbed runs' verdicts
    assert carries_over(_record("clearance", 0.005), alone_tight, alone) and not carries_over(_record("clearance", 0.007), alone_tight, alone)
    assert not carries_over(_record("reached", 0.005), loose, tight)
    assert carries_over(_record("reached", 0.005), loose, alone)
    # without the worlds: a move that reached in all of them or failed before them
    assert carries_over(_record("reached"), tight, alone) and carries_over(_record("non_foot_contact"), tight, alone)
    assert not carries_over(_record("perturbed_clearance"), tight, alone)
    # with worlds a search without them never ran; other settings than the two margins; screened
    assert not carries_over(_record("reached"), alone, tight) and carries_over(_record("clearance"), alone, tight)
    assert not carries_over(_record("reached"), tight, dataclasses.replace(loose, clearance_m=0.005))
    assert not carries_over(types.SimpleNamespace(status="on_edge", outcome=None), tight, loose)


def test_perturbed_worlds_are_drawn_from_seeds_no_robustness_run_is_judged_with():
    # Drawn from the seeds a suite judges runs with, a planning world would be a test world.
    from quadclimb.experiments.suites import load_suite

    suite = load_suite(Path(__file__).parents[1] / "configs" / "suites" / "robustness.yaml")
    assert PlannerSettings().perturbed_first_seed > max(suite.robustness.seeds)
    # The session-14 plans name no first seed: they drew seeds 1, 2, ... (stale in the suite now).
    recorded = {k: v for k, v in dataclasses.asdict(PlannerSettings(perturbed_worlds=3)).items() if k != "perturbed_first_seed"}
    assert PlannerSettings.from_dict(recorded).perturbed_first_seed == 1
