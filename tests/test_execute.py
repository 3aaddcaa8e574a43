"""Tests of closed-loop execution (`quadclimb execute`, quadclimb/highlevel/execute.py).

The runs are small on purpose: a short flat course (goal at x = 0.06 m), a nominal plan of
width 1 over 5 placements per footstep, replans of width 2 and depth 2. What they check does
not depend on the size: following a plan, replanning, the record, determinism, falls, bad input
and interrupts.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from quadclimb.artifacts import atomic_save_npz, load_npz, other_blas_kernels, provenance, read_artifact, sha256_file
from quadclimb.cli import app
from quadclimb.config import dump_terrain, load_terrain
from quadclimb.highlevel import execute as ex
from quadclimb.highlevel.commands import planner_settings
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.mdp import PlannerSettings
from quadclimb.highlevel.plan_io import check_terrain, load_plan, write_plan
from quadclimb.highlevel.planner import plan_footsteps
from quadclimb.highlevel.value import load_value
from quadclimb.lowlevel.move import move_foot
from quadclimb.lowlevel.params import ControllerParams, load_params
from quadclimb.parallel import SerialExecutor, make_executor
from quadclimb.resources import configs_dir
from quadclimb.scenarios import draw_world_noise, load_noise_level
from quadclimb.sim import SimSettings, World

runner = CliRunner()
# Trained parameters pinned to a committed file (the controller shipped before issue 11):
# `configs/params/lowlevel.yaml` is retrained from time to time, and a retraining must not decide
# whether these tests can plan the short course (the hand-set `lowlevel_initial.yaml` cannot, at
# width 1 over 5 placements, and neither can the controller retrained on flat and step2_6cm).
PINNED_PARAMS_FILE = Path(__file__).resolve().parents[1] / "results" / "lowlevel_eval" / "lowlevel_before_issue11.yaml"
VALUE = configs_dir() / "params" / "value.yaml"
NOISE_DIR = configs_dir() / "noise"
# Without the partner back-step (session 28), as the tests of the loop before it ran; its own
# tests below turn it on.
SMALL = ex.ExecuteSettings(plan_width=1, replan_width=2, replan_horizon=2, max_moves=16, stuck_partner_back_dx=())
# Record fields that time the run on this machine: everything else must repeat exactly.
WALL_FIELDS = ("planning_wall_s", "nominal_plan_wall_s", "wall_s")


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> dict:
    """A short flat course, its planner settings and a nominal plan of it written to disk."""
    root = tmp_path_factory.mktemp("course")
    params_path = PINNED_PARAMS_FILE
    terrain = dump_terrain({"name": "flat_short", "start": {"x": 0.0}, "goal": {"x": 0.06}, "boxes": []},
                           root / "flat_short.yaml")
    params = load_params(params_path)
    fit = load_value(VALUE, FEATURE_NAMES)
    settings = planner_settings(5, gamma=fit.gamma)
    result = plan_footsteps(terrain, params, fit.value, width=1, settings=settings)
    assert result.success, "the nominal plan of the short course must reach the goal"
    plan_json = write_plan(result, root / "plan", terrain, params, provenance(command="test"), SimSettings())
    return {"root": root, "terrain": terrain, "params": params, "params_path": params_path, "value": fit.value,
            "settings": settings, "plan_json": plan_json}


def run_course(course: dict, out: Path, noise: str, seed: int, executor=None, settings: ex.ExecuteSettings = SMALL,
               **kwargs) -> ex.ExecutionResult:
    return ex.execute(course["terrain"], course["params"], course["value"], load_noise_level(noise), seed, out,
                      provenance(command="test", seed=seed), course["settings"], settings, executor,
                      load_plan(course["plan_json"]), **kwargs)


def without_wall_times(record: dict) -> dict:
    record = json.loads(json.dumps(record, default=lambda array: np.asarray(array).tolist()))
    for name in WALL_FIELDS:
        record["totals"].pop(name)
    for step in record["footsteps"]:
        step.pop("planning_wall_s")
    return record


def test_noise_none_follows_the_plans_footsteps(course, tmp_path: Path):
    # At `none` the robot's world is the planner's, but the planner restarts every footstep from
    # a saved state, which drops PyBullet's contact manifolds, and the robot's world keeps them.
    # Restarting them as the planner does (`restart_contacts`), the footsteps are the plan's,
    # every move reached, with no replan. The odometry cannot see the feet creep, which the
    # planner's controller, working from the true state, pushes back against: the body ends a
    # few mm from the plan's, well inside the drift that replans.
    result = run_course(course, tmp_path / "run", "none", 0, settings=replace(SMALL, restart_contacts=True))
    plan = load_plan(course["plan_json"])
    planned = [(f["foot"], f["target"]) for f in plan.document["footsteps"]]
    done = [(f["foot"], f["target"]) for f in result.record["footsteps"]]
    assert result.success and result.failure_kind is None and result.reasons == []
    assert done == planned
    assert result.record["totals"]["replans"] == 0
    assert all(f["drift_from_plan_m"] < SMALL.drift_tolerance_m for f in result.record["footsteps"])
    # Fed the readings, the true state at `none`, the controller moves as the planner's did.
    readings = run_course(course, tmp_path / "readings", "none", 0,
                          settings=replace(SMALL, restart_contacts=True, estimator="readings"))
    assert readings.success and [(f["foot"], f["target"]) for f in readings.record["footsteps"]] == planned
    assert all(f["drift_from_plan_m"] < 1e-3 for f in readings.record["footsteps"])

    document = read_artifact(tmp_path / "run" / "execution.json", ex.EXECUTION_KIND)
    assert document["noise"]["level"] == "none" and document["totals"]["stop_reason"] == "climbed"
    arrays = load_npz(tmp_path / "run" / "trajectory.npz")
    n = arrays["q_target"].shape[0]
    assert arrays["base_quat"].shape == (n, 4) and np.allclose(np.linalg.norm(arrays["base_quat"], axis=1), 1.0)
    final = document["rests"][-1]  # success is judged after resting on the last targets
    start, stop = final["control_rows"]
    assert final["reason"] == "final" and stop == n and final["duration_s"] == pytest.approx(SMALL.rest_s, abs=0.02)
    assert (arrays["footstep_index"][start:stop] == -1).all()
    assert document["trajectory_sha256"] == sha256_file(tmp_path / "run" / "trajectory.npz")


def test_at_none_with_the_planners_contact_restarts_the_4cm_plan_is_made_move_for_move(tmp_path: Path):
    """Why `none` need not repeat a plan (issue 12): the planner restarts every footstep from a
    saved state, which drops PyBullet's contact manifolds; the robot's world keeps them. Dropping
    them before each move as the planner does (`restart_contacts`) and feeding the controller the
    true state as the planner's moves do (the readings at `none`), the shipped 4 cm plan is made
    with its own footsteps and control rows, move for move, without a replan (without it the run
    drifts from the first move on: README, "Closed loop under noise")."""
    plan = load_plan(Path(__file__).resolve().parents[1] / "results" / "plans" / "step4cm" / "plan.json")
    if why := other_blas_kernels(plan.document["provenance"]):
        pytest.skip(why)
    params = ControllerParams.from_record(plan.document["params"], plan.plan_json)
    fit = load_value(VALUE, FEATURE_NAMES)
    settings = PlannerSettings.from_dict(plan.document["settings"])
    result = ex.execute(check_terrain(plan), params, fit.value, load_noise_level("none"), 0, tmp_path / "run",
                        provenance(command="test"), settings,
                        replace(ex.ExecuteSettings(), restart_contacts=True, estimator="readings"), None, plan)
    assert result.success and result.record["totals"]["replans"] == 0
    planned = [(f["foot"], f["action_index"], f["control_rows"][1] - f["control_rows"][0]) for f in plan.document["footsteps"]]
    done = [(f["foot"], f["action_index"], f["control_rows"][1] - f["control_rows"][0]) for f in result.record["footsteps"]]
    rest = round(settings.rest_s / SimSettings().control_dt)  # the plan's last move includes its rest
    assert done[:-1] == planned[:-1] and done[-1][:2] == planned[-1][:2] and done[-1][2] + rest == planned[-1][2]


def test_a_climb_made_by_the_last_move_allowed_is_a_climb(course, tmp_path: Path):
    """Out of moves the robot is judged at rest as at the end of a plan: with `max_moves` the
    plan's own footstep count, the course's plan made move for move (the planner's contact
    restarts, at `none`) climbs on its last allowed move, and that is a climb. Before session
    13 it was `max_moves`, with every part of the success rule met."""
    footsteps = len(load_plan(course["plan_json"]).document["footsteps"])
    result = run_course(course, tmp_path / "run", "none", 0,
                        settings=replace(SMALL, restart_contacts=True, max_moves=footsteps))
    assert result.record["totals"]["footsteps"] == footsteps and result.record["totals"]["replans"] == 0
    assert result.success and result.record["totals"]["stop_reason"] == "climbed"
    assert result.record["rests"][-1]["reason"] == "final"


def test_replaying_the_plans_targets_at_none_retraces_the_plan_row_for_row(tmp_path: Path):
    """`replay_targets`: a planned footstep is made by sending the planner's servo targets. At
    `none`, with the planner's contact restarts, the robot's world then passes through the plan's
    own states, control row for control row, and climbs without a replan."""
    plan = load_plan(Path(__file__).resolve().parents[1] / "results" / "plans" / "step4cm" / "plan.json")
    params = ControllerParams.from_record(plan.document["params"], plan.plan_json)
    fit = load_value(VALUE, FEATURE_NAMES)
    settings = PlannerSettings.from_dict(plan.document["settings"])
    result = ex.execute(check_terrain(plan), params, fit.value, load_noise_level("none"), 0, tmp_path / "run",
                        provenance(command="test"), settings, ex.ExecuteSettings(restart_contacts=True, replay_targets=True),
                        None, plan)
    assert result.success and result.record["totals"]["replans"] == 0
    assert [f["control_rows"] for f in result.record["footsteps"]] == [f["control_rows"] for f in plan.document["footsteps"]]
    rows = plan.footstep_rows[-1][1]
    done = load_npz(tmp_path / "run" / "trajectory.npz")
    np.testing.assert_array_equal(done["q_target"][:rows], plan.arrays["q_target"][:rows])
    np.testing.assert_array_equal(done["base_pos"][:rows], plan.arrays["base_pos"][:rows])


def test_the_robots_world_is_the_drawn_one_and_the_trajectory_says_so(course, tmp_path: Path):
    """At `mild` the trajectory carries the world the seed drew: per-foot friction, link masses,
    torque caps, the moved boxes (none here), and the noise record carries the draws."""
    seed = 4
    interrupted_after = 1

    def stop(run: ex.ClosedLoopRun) -> None:
        if len(run.footsteps) == interrupted_after:
            raise KeyboardInterrupt

    with pytest.raises(ex.ExecutionInterrupted):
        run_course(course, tmp_path / "run", "mild", seed, on_footstep=stop)
    noise = draw_world_noise(load_noise_level("mild"), seed, course["terrain"])
    arrays = load_npz(tmp_path / "run" / "trajectory.npz")
    nominal = SimSettings()
    assert np.array_equal(arrays["foot_frictions"], nominal.foot_friction * np.array(noise.foot_friction_scales))
    assert np.allclose(arrays["servo_forces"], nominal.servo_force * np.array(noise.torque_cap_scales))
    assert np.array_equal(arrays["link_mass_scales"], noise.link_mass_scales)
    assert arrays["box_centers"].shape == (0, 3)
    document = read_artifact(tmp_path / "run" / "execution.json", ex.EXECUTION_KIND)
    assert document["noise"]["draws"] == noise.to_dict()


def test_an_interrupt_keeps_a_valid_record_of_the_footsteps_done(course, tmp_path: Path):
    def stop(run: ex.ClosedLoopRun) -> None:
        if len(run.footsteps) == 2:
            raise KeyboardInterrupt

    with pytest.raises(ex.ExecutionInterrupted) as caught:
        run_course(course, tmp_path / "run", "mild", 1, on_footstep=stop)
    assert "2 footsteps" in caught.value.kept
    document = read_artifact(tmp_path / "run" / "execution.json", ex.EXECUTION_KIND)
    assert len(document["footsteps"]) == 2 and document["totals"]["stop_reason"] == "interrupted"
    assert document["success"] is False and document["failure_kind"] == "interrupted"
    arrays = load_npz(tmp_path / "run" / "trajectory.npz")
    last_row = max([f["control_rows"][1] for f in document["footsteps"]]
                   + [r["control_rows"][1] for r in document["rests"]])
    assert arrays["q_target"].shape[0] == last_row
    assert document["trajectory_sha256"] == sha256_file(tmp_path / "run" / "trajectory.npz")
    summary = (tmp_path / "run" / "summary.md").read_text()
    assert "| 1 |" in summary and "| 2 |" not in summary  # one table row per footstep done


@pytest.mark.slow
def test_the_same_seed_gives_the_same_record_with_one_or_two_workers(course, tmp_path: Path):
    """Hard noise, so the run replans (the replans' expansions are what the workers share)."""
    first = run_course(course, tmp_path / "a", "hard", 2, SerialExecutor())
    with make_executor(2) as two:
        second = run_course(course, tmp_path / "b", "hard", 2, two)
    assert first.record["totals"]["replans"] > 0, "the comparison must cover a replan"
    assert without_wall_times(first.record) == without_wall_times(second.record)
    a, b = load_npz(tmp_path / "a" / "trajectory.npz"), load_npz(tmp_path / "b" / "trajectory.npz")
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def test_a_fall_is_exit_1_with_its_kind(course, tmp_path: Path):
    """A hand-made noise level whose servos have a tenth of their torque: the robot sinks onto
    its belly, which is a fall with its kind, not an exception. (White servo-target noise does
    not do it: 0.4 rad per target, filtered by the servos' 5 rad/s, only made every move slip.)"""
    level = yaml.safe_load((NOISE_DIR / "none.yaml").read_text())
    level.update(name="weak", torque_cap_scale=[0.1, 0.1])
    noise_file = tmp_path / "weak.yaml"
    noise_file.write_text(yaml.safe_dump(level))
    result = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", str(noise_file),
                                 "--seed", "0", "--plan", str(course["plan_json"]), "--workers", "1",
                                 "--params", str(course["params_path"]),
                                 "--replan-width", "1", "--replan-horizon", "1", "-o", str(tmp_path / "run")])
    assert result.exit_code == 1, result.output
    assert "did not climb (fall:" in result.stdout and "Traceback" not in result.output
    document = read_artifact(tmp_path / "run" / "execution.json", ex.EXECUTION_KIND)
    kind = document["failure_kind"]
    assert kind.startswith("fall:") and kind.split(":")[1] in ex.FALL_KINDS
    assert document["totals"]["stop_reason"] == "fall"


def execute_the_course(course: dict, out: Path, *options: str):
    """`quadclimb execute` of the course's plan at `none`, seed 0, with short replans and `options`."""
    return runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", "none", "--seed", "0",
                               "--plan", str(course["plan_json"]), "--workers", "1", "--params", str(course["params_path"]),
                               "--replan-width", "1", "--replan-horizon", "1", *options, "-o", str(out)])


def test_the_estimator_is_chosen_on_the_command_line(course, tmp_path: Path):
    # `--estimator readings` feeds the controller the readings (the true state at `none`); the
    # record says so, since it decides the run. An unknown estimator is refused before a run.
    result = execute_the_course(course, tmp_path / "run", "--estimator", "readings")
    assert result.exit_code in (0, 1) and "Traceback" not in result.output, result.output
    document = read_artifact(tmp_path / "run" / "execution.json", ex.EXECUTION_KIND)
    assert document["settings"]["estimator"] == "readings"
    unknown = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", "none", "--seed", "0",
                                  "--workers", "1", "--estimator", "kalman", "-o", str(tmp_path / "other")])
    assert unknown.exit_code == 2 and "--estimator" in unknown.output and not (tmp_path / "other").exists()


def test_the_stuck_partners_back_steps_are_given_on_the_command_line(course, tmp_path: Path):
    # `--stuck-partner-back M` (m behind the nominal place, repeated) is the setting's negative
    # dx, recorded; a distance that is not behind is one line and exit 2, before a run.
    result = execute_the_course(course, tmp_path / "run", "--stuck-partner-back", "0.07", "--stuck-partner-back", "0.03")
    assert result.exit_code in (0, 1) and "Traceback" not in result.output, result.output
    document = read_artifact(tmp_path / "run" / "execution.json", ex.EXECUTION_KIND)
    assert document["settings"]["stuck_partner_back_dx"] == [-0.07, -0.03]
    zero = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", "none", "--seed", "0",
                               "--workers", "1", "--stuck-partner-back", "0", "-o", str(tmp_path / "other")])
    assert zero.exit_code == 2 and not (tmp_path / "other").exists()
    (line,) = zero.stderr.splitlines()
    assert "--stuck-partner-back" in line and "Traceback" not in zero.output
    both = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", "none", "--seed", "0",
                               "--workers", "1", "--stuck-partner-back", "0.05", "--no-partner-back", "-o", str(tmp_path / "other")])
    assert both.exit_code == 2 and "--no-partner-back" in both.stderr and not (tmp_path / "other").exists()


def test_the_touch_maps_tolerance_is_given_on_the_command_line(course, tmp_path: Path):
    # `--touch-map M` corrects the planner's map by touch (tests/test_touch_map.py), recorded; the
    # flat course has no box to correct. `--no-touch-map` keeps the file's map (the loop before
    # session 30), and not with --touch-map. A negative tolerance is exit 2 before a run.
    result = execute_the_course(course, tmp_path / "run", "--touch-map", "0.003")
    assert result.exit_code in (0, 1) and "Traceback" not in result.output, result.output
    document = read_artifact(tmp_path / "run" / "execution.json", ex.EXECUTION_KIND)
    assert document["settings"]["touch_map_tolerance_m"] == 0.003 and document["map_corrections"] == []
    result = execute_the_course(course, tmp_path / "off", "--no-touch-map")
    assert result.exit_code in (0, 1) and "Traceback" not in result.output, result.output
    assert read_artifact(tmp_path / "off" / "execution.json", ex.EXECUTION_KIND)["settings"]["touch_map_tolerance_m"] is None
    both = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", "none", "--seed", "0",
                               "--workers", "1", "--touch-map", "0.002", "--no-touch-map", "-o", str(tmp_path / "other")])
    assert both.exit_code == 2 and "--no-touch-map" in both.stderr and not (tmp_path / "other").exists()
    negative = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", "none", "--seed", "0",
                                   "--workers", "1", "--touch-map", "-0.001", "-o", str(tmp_path / "other")])
    assert negative.exit_code == 2 and "--touch-map" in negative.output and not (tmp_path / "other").exists()


def test_a_bad_noise_file_is_one_line_and_exit_2(course, tmp_path: Path):
    level = yaml.safe_load((NOISE_DIR / "mild.yaml").read_text())
    level["state_estimate"]["joint_sigma_rad"] = -0.001
    noise_file = tmp_path / "bad.yaml"
    noise_file.write_text(yaml.safe_dump(level))
    result = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", str(noise_file),
                                 "--seed", "0", "--workers", "1", "-o", str(tmp_path / "run")])
    assert result.exit_code == 2, result.output
    (line,) = result.stderr.splitlines()
    assert "bad.yaml" in line and "state_estimate.joint_sigma_rad" in line and "Traceback" not in result.output
    assert not (tmp_path / "run").exists()
    other = runner.invoke(app, ["execute", "--obstacle", "step4cm", "--noise", "mild", "--seed", "0", "--workers", "1",
                                "--plan", str(course["plan_json"]), "-o", str(tmp_path / "run")])
    assert other.exit_code == 2 and "sha256" in other.stderr  # a plan of another terrain
    margins = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", "mild", "--seed", "0",
                                  "--workers", "1", "--plan", str(course["plan_json"]), "--clearance", "0.005", "-o", str(tmp_path / "run")])
    assert margins.exit_code == 2, margins.output
    (line,) = margins.stderr.splitlines()
    assert "--clearance" in line and "--plan" in line and not (tmp_path / "run").exists()
    slip = runner.invoke(app, ["execute", "--obstacle", str(course["terrain"].path), "--noise", "mild", "--seed", "0",
                               "--workers", "1", "--plan", str(course["plan_json"]), "--slip-tolerance", "0.006", "-o", str(tmp_path / "run")])
    assert slip.exit_code == 2 and "--slip-tolerance" in slip.stderr and not (tmp_path / "run").exists()


def test_replans_search_with_the_settings_of_the_plan_followed(course):
    # A robust plan's margins must hold in its replans: they come from the plan file, gamma from the value.
    plan = load_plan(course["plan_json"])
    settings = ex.plan_settings(plan, 0.8)
    assert settings.gamma == 0.8
    assert replace(settings, gamma=plan.document["settings"]["gamma"]) == PlannerSettings.from_dict(plan.document["settings"])


def test_replans_take_the_loops_perturbed_worlds_and_slip_tolerance_where_it_gives_them():
    # A plan held to 6 mm of support slip in 3 perturbed worlds (the robustness suite's robust10).
    robust = PlannerSettings(perturbed_worlds=3, slip_tolerance_m=0.006, clearance_m=0.005)
    kept = ex.replan_planner_settings(robust, ex.ExecuteSettings(replan_perturbed_worlds=None, replan_slip_tolerance_m=None))
    assert kept == robust
    loosened = ex.replan_planner_settings(robust, ex.ExecuteSettings(replan_perturbed_worlds=0, replan_slip_tolerance_m=0.010))
    assert loosened == replace(robust, perturbed_worlds=0, slip_tolerance_m=0.010)  # the clearance stays the plan's


def test_replans_take_the_loops_rise_clearance_on_the_plans_rim_screen():
    # The plan's 30 mm rim screen stays on drops; a riser's foot is kept 15 mm clear in replans.
    robust = PlannerSettings(lookahead=replace(PlannerSettings().lookahead, edge_clearance=0.03))
    apart = ex.replan_planner_settings(robust, ex.ExecuteSettings(replan_rise_clearance_m=0.015))
    assert apart.lookahead == replace(robust.lookahead, rise_clearance=0.015)
    assert ex.replan_planner_settings(robust, ex.ExecuteSettings(replan_rise_clearance_m=None)).lookahead == robust.lookahead
    # A plan made without the screens has no rim screen to change.
    unscreened = PlannerSettings.exhaustive()
    assert ex.replan_planner_settings(unscreened, ex.ExecuteSettings(replan_rise_clearance_m=0.015)).lookahead is None
    with pytest.raises(ValueError, match="replan_rise_clearance_m"):
        ex.ExecuteSettings(replan_rise_clearance_m=-0.01)


def test_replans_hold_the_stance_to_the_nominal_plans_longest_plus_the_slack(course, tmp_path: Path):
    """`replan_stance_slack_m`: adopting the nominal plan sets the replans' `long_stance` limit
    from the plan's own start and predicted feet; a replan then screens out the placements that
    stretch the stance past it (here, with the limit at the start's own stance, every placement
    of the first foot in the crawl, the left front, that steps forward), and the record says so."""
    from quadclimb.highlevel.lookahead import stance_length

    plan = load_plan(course["plan_json"])
    steps = ex.nominal_steps_of_plan(plan)
    limits, first_failures = {}, {}
    for slack in (None, 0.01, 0.0):
        run = ex.ClosedLoopRun(course["terrain"], course["params"], course["value"], load_noise_level("none"), 0,
                               course["settings"], replace(SMALL, replan_stance_slack_m=slack), SerialExecutor(),
                               tmp_path / str(slack), provenance(command="test"))
        try:
            # With no slack, a plan that predicts no feet (a plan file without orientations): the
            # limit is the start's own stance.
            run.adopt(steps if slack != 0.0 else [replace(steps[0], feet=None)], plan.planned_success)
            start = stance_length(run.mdp.root().feet)
            limits[slack] = (run.stance_limit_m, run.mdp.lookahead.max_stance_m, run.payload()["stance_limit_m"])
            if slack is not None:
                longest = max([start] + [stance_length(s.feet) for s in steps]) if slack else start
                assert run.stance_limit_m == pytest.approx(longest + slack)
            assert run.replan("plan_exhausted", run.estimate_now())
            first_failures[slack] = run.pending_replan.root_failures
            if slack is not None:  # what the replan chose keeps to the limit (its feet land within mm of their targets)
                assert all(stance_length(step.feet) <= run.stance_limit_m + 0.005 for step in run.queue)
        finally:
            run.close()
    assert limits[None] == (None, None, None)
    assert limits[0.01][0] == limits[0.01][1] == limits[0.01][2] > limits[0.0][0]
    assert "long_stance" not in first_failures[None] and "long_stance" not in first_failures[0.01]
    forward = sum(1 for dx in course["settings"].stride_dx if dx > 0)
    assert first_failures[0.0].get("long_stance") == forward > 0


def test_replans_without_the_screens_have_no_stance_limit(course, tmp_path: Path):
    """A plan made without the screens (`--no-screen`) is replanned without them: the stance limit,
    a screen, is not applied, and the record says so (null)."""
    run = ex.ClosedLoopRun(course["terrain"], course["params"], course["value"], load_noise_level("none"), 0,
                           replace(course["settings"], lookahead=None), SMALL, SerialExecutor(), tmp_path / "run",
                           provenance(command="test"))
    try:
        run.adopt(ex.nominal_steps_of_plan(load_plan(course["plan_json"])), True)
        assert SMALL.replan_stance_slack_m is not None and run.mdp.lookahead is None
        assert run.stance_limit_m is None and run.payload()["stance_limit_m"] is None
    finally:
        run.close()
    with pytest.raises(ValueError, match="replan_stance_slack_m"):
        replace(SMALL, replan_stance_slack_m=-0.01)


def test_an_identity_observation_leaves_a_move_as_it_was(course):
    """The observation hook and the terrain model only change what the controller sees: with
    the world itself as both, a move is bit for bit the move without them."""
    cfg = load_terrain(Path(configs_dir() / "obstacles" / "flat.yaml"))
    params = course["params"]
    outcomes = []
    for hook in (None, np.copy):
        with World(cfg) as world:
            goal = world.foot_positions()[0] + np.array([0.02, 0.0, 0.0])
            goal[2] = world.robot.foot_radius
            terrain = None if hook is None else world.terrain
            outcomes.append(move_foot(world, 0, goal, params, np.random.default_rng(0), observe=hook, terrain_model=terrain))
    plain, hooked = outcomes
    assert plain.reached and plain.status == hooked.status and plain.control_steps == hooked.control_steps
    assert np.array_equal(plain.targets, hooked.targets) and np.array_equal(plain.base_positions, hooked.base_positions)


def test_plans_carry_base_quat_rows_and_older_plans_still_load(course, tmp_path: Path):
    plan = load_plan(course["plan_json"])
    quat, n = plan.arrays["base_quat"], plan.n_rows
    assert quat.shape == (n, 4) and np.allclose(np.linalg.norm(quat, axis=1), 1.0)
    # An older plan: the same files without the base_quat rows (and the hash that goes with them).
    old = tmp_path / "old"
    old.mkdir()
    arrays = {k: v for k, v in load_npz(plan.trajectory_path).items() if k != "base_quat"}
    atomic_save_npz(old / "trajectory.npz", **arrays)
    document = json.loads(Path(course["plan_json"]).read_text())
    document["trajectory_sha256"] = sha256_file(old / "trajectory.npz")
    (old / "plan.json").write_text(json.dumps(document))
    older = load_plan(old / "plan.json")
    assert "base_quat" not in older.arrays and older.n_rows == n
    steps = ex.nominal_steps_of_plan(older)
    assert all(s.feet is None for s in steps)  # drift is then judged on the body position alone
    assert all(s.feet is not None for s in ex.nominal_steps_of_plan(plan))


def test_settings_refuse_nonsense():
    with pytest.raises(ValueError, match="replan_width"):
        replace(SMALL, replan_width=0)
    with pytest.raises(ValueError, match="drift_tolerance_m"):
        replace(SMALL, drift_tolerance_m=-1.0)
    with pytest.raises(ValueError, match="replan_slip_tolerance_m"):
        replace(SMALL, replan_slip_tolerance_m=0.0)
    with pytest.raises(ValueError, match="estimator"):
        replace(SMALL, estimator="kalman")
    with pytest.raises(ValueError, match="progress_window"):
        replace(SMALL, progress_window=0)
    with pytest.raises(ValueError, match="progress_min_m"):
        replace(SMALL, progress_min_m=-0.001)


def test_no_progress_is_the_last_window_getting_no_farther_than_the_footsteps_before_it():
    assert not ex.made_no_progress([0.0, 0.0, 0.0], window=3, min_advance_m=0.005)  # no footsteps before the window yet
    assert ex.made_no_progress([0.0, 0.01, 0.012, 0.014], window=2, min_advance_m=0.005)  # 4 mm past the farthest before
    assert not ex.made_no_progress([0.0, 0.01, 0.012, 0.016], window=2, min_advance_m=0.005)  # 6 mm
    # The farthest before the window counts, not the first: a run that fell back and came back is no farther.
    assert ex.made_no_progress([0.0, 0.05, 0.02, 0.04, 0.052], window=3, min_advance_m=0.005)
    assert not ex.made_no_progress([0.05, 0.0, 0.056], window=1, min_advance_m=0.005)


def test_a_run_whose_body_gets_no_farther_ends_as_no_progress_judged_at_rest(course, tmp_path: Path):
    """`progress_window`: with 2 footsteps that must carry the body 1 m, the course's run (at
    `none`, the plan made move for move) ends after its third footstep, before its plan does:
    rested, judged, not a climb, `no_progress`."""
    footsteps = len(load_plan(course["plan_json"]).document["footsteps"])
    assert footsteps > 3
    settings = replace(SMALL, restart_contacts=True, progress_window=2, progress_min_m=1.0)
    result = run_course(course, tmp_path / "run", "none", 0, settings=settings)
    totals = result.record["totals"]
    assert (totals["footsteps"], totals["stop_reason"], result.failure_kind) == (3, "no_progress", "no_progress")
    assert not result.success and result.record["rests"][-1]["reason"] == "final"
    assert result.record["settings"]["progress_window"] == 2
    # Without it the same run climbs on the plan's footsteps.
    assert run_course(course, tmp_path / "off", "none", 0, settings=replace(settings, progress_window=None)).success


def test_a_gif_draws_the_footholds_and_changes_nothing_else(course, tmp_path: Path):
    """The planned footholds are drawn as visual-only markers: the run with a GIF is the run
    without one, record for record."""
    plain = run_course(course, tmp_path / "plain", "mild", 5)
    gif = tmp_path / "climb.gif"
    pictured = run_course(course, tmp_path / "pictured", "mild", 5, gif=gif)
    assert gif.is_file() and gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    assert without_wall_times(plain.record) == without_wall_times(pictured.record)


def test_when_no_placement_of_the_foot_whose_turn_it_is_works_the_next_foot_goes(course, tmp_path: Path, monkeypatch):
    """`other_feet_when_stuck`: a replan whose every placement of the next foot fails searches
    again from the same state with the next foot of the crawl order, and the crawl goes on from
    that foot; without it the replan is stuck (no simulated failure to fall back on here). The
    record of the replan says how the stuck foot's placements failed."""
    from quadclimb.highlevel.mdp import StepRecord
    from quadclimb.highlevel.search import Node, Transition
    from quadclimb.robot import CRAWL_ORDER

    real_search = ex.beam_search
    stuck_foot = CRAWL_ORDER[0]

    def screened_out(root, kind: str) -> Node:
        record = StepRecord(kind, 0.0, {}, None)  # never simulated: nothing to fall back on
        t = Transition(None, -100.0, root, terminal=True, success=False, info={"record": record})
        return Node(root, 1, -100.0, (None,), (t,), -100.0)

    def search_with_a_stuck_foot(root, *args, **kwargs):
        if root.next_foot != stuck_foot:
            return real_search(root, *args, **kwargs)
        result = real_search(root, *args, **{**kwargs, "max_depth": 1, "on_depth": None})
        # every placement of that foot failed, and none was simulated to fall back on
        nothing = Node(root, 0, 0.0, (), (), 0.0)
        failed = tuple(screened_out(root, kind) for kind in ("unsupported", "on_edge", "unsupported"))
        return replace(result, success=False, best=nothing, failures=failed)

    monkeypatch.setattr(ex, "beam_search", search_with_a_stuck_foot)
    feet, why = {}, {}
    for other_feet in (False, True):
        settings = replace(SMALL, other_feet_when_stuck=other_feet)
        run = ex.ClosedLoopRun(course["terrain"], course["params"], course["value"], load_noise_level("none"), 0,
                               course["settings"], settings, SerialExecutor(), tmp_path / str(other_feet),
                               provenance(command="test"))
        try:
            found = run.replan("plan_exhausted", run.estimate_now())
            feet[other_feet] = (found, [s.action.foot for s in run.queue], run.steps_reached)
            why[other_feet] = run.pending_replan.root_failures
        finally:
            run.close()
    assert feet[False] == (False, [], 0)
    found, queued, steps_reached = feet[True]
    assert found and steps_reached == 1
    assert why[False] == why[True] == {"on_edge": 1, "unsupported": 2}
    assert queued[: 3] == [CRAWL_ORDER[k % 4] for k in range(1, 4)][: len(queued[:3])]


def test_a_stuck_foot_held_by_the_diagonal_has_its_partner_step_back_first(course, tmp_path: Path, monkeypatch):
    """`stuck_partner_back_dx`: when every placement of the foot whose turn it is fails, mostly
    `unsupported`, the search runs from the turn of the other foot at its end, whose placements
    are back-steps behind its nominal place; its path is taken only when it moves the stuck foot
    too (the third footstep from there), else the feet are passed over as before."""
    from quadclimb.highlevel.mdp import StepRecord
    from quadclimb.highlevel.search import Node, Transition
    from quadclimb.robot import CRAWL_ORDER

    real_search = ex.beam_search
    stuck_foot = CRAWL_ORDER[0]  # the first foot of the crawl: lf, whose partner is rf
    partner = 1
    offered: list[list] = []
    path_depth = {"n": 3}

    def screened_out(root, kind: str) -> Node:
        record = StepRecord(kind, 0.0, {}, None)
        t = Transition(None, -100.0, root, terminal=True, success=False, info={"record": record})
        return Node(root, 1, -100.0, (None,), (t,), -100.0)

    def search(root, expander, score, width, **kwargs):
        if root.next_foot == stuck_foot:
            result = real_search(root, expander, score, width, **{**kwargs, "max_depth": 1, "on_depth": None})
            failed = tuple(screened_out(root, kind) for kind in ("unsupported", "on_edge", "unsupported"))
            return replace(result, success=False, best=Node(root, 0, 0.0, (), (), 0.0), failures=failed)
        if expander.root_placements is None or expander.root_placements[0] is not root:
            return real_search(root, expander, score, width, **{**kwargs, "max_depth": 1})
        offered.append(expander.root_placements[1])
        beams: list = []
        result = real_search(root, expander, score, width, **{**kwargs, "max_depth": 1,
                                                               "on_depth": lambda depth, beam, best: beams.extend(beam)})
        # A path as deep as the test asks, made of a back-step of the partner's that reached
        # (what is checked is how deep it goes and what its first footstep is).
        t = beams[0].transitions[0]
        return replace(result, success=True, best=Node(t.state, path_depth["n"], 0.0, (t.action,) * path_depth["n"],
                                                       (t,) * path_depth["n"], 0.0))

    monkeypatch.setattr(ex, "beam_search", search)

    def replan(backs: tuple[float, ...], depth: int):
        path_depth["n"] = depth
        settings = replace(SMALL, replan_horizon=4, stuck_partner_back_dx=backs)
        run = ex.ClosedLoopRun(course["terrain"], course["params"], course["value"], load_noise_level("none"), 0,
                               course["settings"], settings, SerialExecutor(), tmp_path / f"{backs}-{depth}",
                               provenance(command="test"))
        try:
            assert run.replan("plan_exhausted", run.estimate_now())
            return run.queue, run.steps_reached
        finally:
            run.close()

    # The shortest back-step first; its path moves the stuck foot, so it is taken.
    queue, steps_reached = replan((-0.05, -0.03), 3)
    (placements,) = offered
    grid = course["settings"]
    assert [a.offset for a in placements] == [(-0.03, dy) for dy in grid.stride_dy]
    assert all(a.foot == partner for a in placements)
    assert [a.index for a in placements] == list(range(grid.n_actions + len(grid.stride_dy), grid.n_actions + 2 * len(grid.stride_dy)))
    assert queue[0].source == "replan_partner_back" and queue[0].action in placements
    assert [s.source for s in queue[1:]] == ["replan"] * 2
    assert steps_reached == (CRAWL_ORDER.index(partner) - CRAWL_ORDER.index(stuck_foot)) % 4 == 2
    # A path that ends before the stuck foot moves is not taken: the next back-step is searched,
    # then the next foot of the crawl goes.
    offered.clear()
    queue, steps_reached = replan((-0.05, -0.03), 2)
    assert [[a.offset[0] for a in placements][0] for placements in offered] == [-0.03, -0.05]
    assert steps_reached == 1 and queue[0].action.foot == CRAWL_ORDER[1]
    assert all(s.source == "replan" for s in queue)
    # Off (the default): no partner search at all.
    offered.clear()
    queue, steps_reached = replan((), 3)
    assert offered == [] and steps_reached == 1


def test_only_a_foot_that_failed_mostly_for_want_of_support_has_its_partner_step_back():
    # A foot held by the diagonal fails `unsupported`; one on a rim or near a riser fails the
    # screens or the clearance, and stepping its partner back would not lift it.
    assert ex.failed_mostly_unsupported({"on_edge": 3, "unsupported": 12})
    assert not ex.failed_mostly_unsupported({"clearance": 9, "on_edge": 6})
    assert not ex.failed_mostly_unsupported({"on_edge": 6, "unsupported": 6})  # the first of equal counts
    assert not ex.failed_mostly_unsupported({})


def test_stuck_partner_back_steps_are_behind_the_nominal_place_and_read_from_records():
    assert ex.ExecuteSettings(stuck_partner_back_dx=[-0.07, -0.05]).stuck_partner_back_dx == (-0.07, -0.05)
    assert ex.ExecuteSettings.from_record({}).stuck_partner_back_dx == ()  # records from before: off
    assert ex.ExecuteSettings().stuck_partner_back_dx == (-0.07, -0.05, -0.03)  # on since session 28
    with pytest.raises(ValueError, match="stuck_partner_back_dx"):
        ex.ExecuteSettings(stuck_partner_back_dx=(0.01,))


def test_a_replan_whose_narrow_beam_dies_searches_again_at_the_fallback_width(course, tmp_path: Path, monkeypatch):
    """`replan_fallback_width`: a replan whose beam empties after its first footstep searches
    again, wider, and the record says which widths ran; a replan with no placement of the root
    succeeding does not widen (a wider beam keeps nothing more), nor does one without the field."""
    real_search = ex.beam_search
    calls: list[int] = []
    root_dead = {"flag": False}

    def narrow_beams_die(root, expander, score, width, **kwargs):
        calls.append(width)
        if width >= 4:
            return real_search(root, expander, score, width, **kwargs)
        on_depth = kwargs.pop("on_depth")
        result = real_search(root, expander, score, width, **{**kwargs, "max_depth": 1})
        if root_dead["flag"]:  # no child of the root succeeded: nothing for the deepest beam
            return replace(result, success=False, stop_reason="exhausted")
        on_depth(1, [result.best], result.best)  # one footstep deep, then every child failed
        return replace(result, success=False, stop_reason="exhausted")

    monkeypatch.setattr(ex, "beam_search", narrow_beams_die)

    def replan(fallback: int | None, dead_root: bool):
        calls.clear()
        root_dead["flag"] = dead_root
        settings = replace(SMALL, replan_width=2, replan_fallback_width=fallback, other_feet_when_stuck=False)
        run = ex.ClosedLoopRun(course["terrain"], course["params"], course["value"], load_noise_level("none"), 0,
                               course["settings"], settings, SerialExecutor(), tmp_path / f"{fallback}_{dead_root}",
                               provenance(command="test"))
        try:
            run.replan("plan_exhausted", run.estimate_now())
            return list(calls), run.pending_replan.widths, len(run.queue)
        finally:
            run.close()

    calls_made, recorded, queued = replan(6, dead_root=False)
    assert calls_made == [2, 6] and recorded == [2, 6]
    assert queued == SMALL.replan_horizon  # the wide beam's plan, to the horizon, not the one-deep one
    assert replan(None, dead_root=False)[:2] == ([2], [2])
    assert replan(6, dead_root=True)[:2] == ([2], [2])


def test_a_foot_that_touches_the_surface_under_its_target_aims_there():
    # `touchdown_guard`: a foot aimed 6 mm below a box's mapped top (z 48 mm) that touches it at
    # 52 mm, near the target, stops pressing deeper; touches elsewhere leave its goal.
    target, depth = np.array([0.10, 0.12, 0.048]), 0.006
    goal = target - np.array([0.0, 0.0, depth])
    raised = ex.guarded_goal(goal, np.array([0.105, 0.12, 0.052]), target, depth)
    np.testing.assert_allclose(raised, [0.10, 0.12, 0.052])
    assert ex.guarded_goal(goal, np.array([0.13, 0.12, 0.052]), target, depth) is goal  # 3 cm away: the rim
    assert ex.guarded_goal(goal, np.array([0.10, 0.12, 0.030]), target, depth) is goal  # below the goal: a face
    assert ex.guarded_goal(goal, np.array([0.10, 0.12, 0.060]), target, depth) is goal  # above any box's top


def test_the_touchdown_guard_lets_a_foot_aimed_below_the_ground_land_on_it(course, tmp_path: Path):
    # Aimed 5 mm below the course's flat ground with no vertical slack, a foot touches the ground
    # short of the 4 mm tolerance of its goal and presses on: the body rises on it and a support
    # foot slips. With `touchdown_guard` its goal rises to the ground it touched, and it is
    # reached there. (On the true state, the readings at `none`: the odometry, anchored on the
    # support feet, does not see the body rise as the leg presses on.)
    first = ex.nominal_steps_of_plan(load_plan(course["plan_json"]))[0]
    status = {}
    for guard in (False, True):
        settings = replace(SMALL, touchdown_depth_m=0.005, touchdown_slack_m=0.0, touchdown_guard=guard, estimator="readings")
        run = ex.ClosedLoopRun(course["terrain"], course["params"], course["value"], load_noise_level("none"), 0,
                               course["settings"], settings, SerialExecutor(), tmp_path / str(guard), provenance(command="test"))
        try:
            status[guard] = run.run_move(first).status
        finally:
            run.close()
    assert status == {False: "support_slip", True: "reached"}
