"""The robustness runs of a suite (issue 12, quadclimb/experiments/robustness.py): open-loop replay
and closed loop in one noisy world per seed, records kept across reruns, rates.

The runs are on a short flat course (goal at x = 0.06 m) whose nominal plan is made once here
(width 1 over 5 placements), so a run takes a few seconds: what they check does not depend on
the obstacle.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from quadclimb.artifacts import provenance
from quadclimb.config import dump_terrain
from quadclimb.experiments import robustness as rb
from quadclimb.experiments.runner import SuiteRun, cell_dir
from quadclimb.experiments.suites import load_suite
from quadclimb.highlevel.commands import planner_settings
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.plan_io import check_terrain, load_plan, write_plan
from quadclimb.highlevel.planner import plan_footsteps
from quadclimb.highlevel.replay import replay
from quadclimb.highlevel.value import load_value
from quadclimb.lowlevel.params import load_params
from quadclimb.parallel import SerialExecutor
from quadclimb.resources import configs_dir
from quadclimb.scenarios import draw_world_noise, load_noise_level
from quadclimb.sim import SimSettings

# As tests/test_execute.py: parameters pinned to a committed file, so a retraining of the shipped
# controller does not decide whether the short course can be planned at width 1.
PARAMS = Path(__file__).resolve().parents[1] / "results" / "lowlevel_eval" / "lowlevel_before_issue11.yaml"
VALUE = configs_dir() / "params" / "value.yaml"


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> dict:
    """A short flat course with a nominal plan that climbs and one that stops after a footstep."""
    root = tmp_path_factory.mktemp("robust")
    terrain = dump_terrain({"name": "flat_short", "start": {"x": 0.0}, "goal": {"x": 0.06}, "boxes": []},
                           root / "flat_short.yaml")
    params = load_params(PARAMS)
    fit = load_value(VALUE, FEATURE_NAMES)
    settings = planner_settings(5, gamma=fit.gamma)
    climbs = plan_footsteps(terrain, params, fit.value, width=1, settings=settings)
    assert climbs.success
    short = plan_footsteps(terrain, params, fit.value, width=1, settings=planner_settings(5, max_steps=1, gamma=fit.gamma))
    assert not short.success
    prov = provenance(command="test")
    return {"root": root, "terrain_path": root / "flat_short.yaml", "terrain": terrain,
            "plan": write_plan(climbs, root / "plan", terrain, params, prov, SimSettings()),
            "short_plan": write_plan(short, root / "short", terrain, params, prov, SimSettings())}


def job(course: dict, tmp: Path, level: str, seed: int, mode: str, plan_key: str = "plan") -> rb.RunJob:
    plan = course[plan_key]
    inputs = rb.run_inputs(plan, level, seed, mode, load_params(PARAMS).to_record(), VALUE)
    return rb.RunJob("flat_short", "file", level, seed, mode, str(plan), str(PARAMS), str(VALUE),
                     str(tmp / f"{level}__{mode}__seed{seed}.json"), inputs)


def test_a_none_level_world_replays_as_the_nominal_replay(course):
    plan = load_plan(course["plan"])
    cfg = check_terrain(plan)
    nominal = replay(plan, cfg)
    at_none = replay(plan, cfg, world_noise=draw_world_noise(load_noise_level("none"), 3, cfg))
    assert nominal.success and at_none.success and at_none.noise_level == "none"
    assert np.array_equal(nominal.base_pos, at_none.base_pos)
    with pytest.raises(ValueError, match="not both"):
        replay(plan, cfg, noise_seed=1, world_noise=draw_world_noise(load_noise_level("none"), 3, cfg))


def test_a_level_moves_the_replays_world(course):
    # At `hard` the seed's world differs (boxes, friction, masses, servo noise): the replay's path
    # is not the nominal one, and the same seed gives the same path again.
    plan = load_plan(course["plan"])
    cfg = check_terrain(plan)
    hard = load_noise_level("hard")
    first = replay(plan, cfg, world_noise=draw_world_noise(hard, 4, cfg))
    again = replay(plan, cfg, world_noise=draw_world_noise(hard, 4, cfg))
    assert np.array_equal(first.base_pos, again.base_pos)
    assert not np.allclose(first.base_pos, replay(plan, cfg).base_pos, atol=1e-6)
    assert first.servo_noise_std == hard.servo_noise_rad


def test_both_modes_of_a_seed_meet_one_world_and_finished_runs_are_kept(course, tmp_path: Path):
    records = {mode: rb.run_one(job(course, tmp_path, "mild", 1, mode)) for mode in rb.MODES}
    assert records["open_loop"]["world"] == records["closed_loop"]["world"]
    assert records["open_loop"]["world"] == draw_world_noise(load_noise_level("mild"), 1, course["terrain"]).to_dict()
    closed = records["closed_loop"]
    execution = json.loads((tmp_path / closed["execution"].split("/", 1)[1]).read_text())
    assert execution["noise"]["level"] == "mild" and execution["success"] == closed["success"]
    assert not (tmp_path / "mild__closed_loop__seed1" / "trajectory.npz").exists()  # remade by `execute`, not kept
    for mode, record in records.items():
        path = tmp_path / f"mild__{mode}__seed1.json"
        kept, why = rb.load_run(path, job(course, tmp_path, "mild", 1, mode).inputs)
        assert kept == json.loads(path.read_text()) and why is None
        assert rb.load_run(path, job(course, tmp_path, "mild", 2, mode).inputs) == (None, "seed changed")
        assert record["success"] == (record["failure_kind"] is None)


def test_no_climb_in_the_planners_world_is_no_plan_in_both_modes(course, tmp_path: Path):
    for mode in rb.MODES:
        record = rb.run_one(job(course, tmp_path, "mild", 1, mode, plan_key="short_plan"))
        assert record["success"] is False and record["failure_kind"] == "no_plan" and record["footsteps"] == 0


def test_open_loop_failure_kinds_name_the_gravest_reason():
    assert rb.open_loop_failure_kind(["feet not beyond goal x = 0.120 m: lr",
                                      "non-foot link lr_tibia touched the terrain at t = 3.00 s"]) == "fall:non_foot_contact"
    assert rb.open_loop_failure_kind(["|roll| = 20.0 deg, not below 15 deg"]) == "fall:tip_over"
    assert rb.open_loop_failure_kind(["feet not touching the terrain at the end: lf"]) == "not_standing"
    assert rb.open_loop_failure_kind(["CG x = 0.100 m not beyond goal x = 0.120 m"]) == "short_of_goal"


def test_rates_count_runs_per_family_mode_and_level():
    def run(family, mode, noise, success, kind=None, footsteps=10, replans=0, wall=1.0):
        return {"obstacle": family + "_a", "family": family, "mode": mode, "noise": noise, "success": success,
                "failure_kind": kind, "footsteps": footsteps, "replans": replans, "wall_s": wall}

    runs = [run("step", "closed_loop", "mild", True, footsteps=10, replans=1, wall=10.0),
            run("step", "closed_loop", "mild", True, footsteps=12, replans=3, wall=30.0),
            run("step", "closed_loop", "mild", False, "fall:tip_over"),
            run("step", "open_loop", "mild", False, "short_of_goal"),
            run("step", "open_loop", "mild", False, "short_of_goal")]
    table = {(r["mode"], r["noise"]): r for r in rb.rates(runs)}
    closed, opened = table[("closed_loop", "mild")], table[("open_loop", "mild")]
    assert (closed["runs"], closed["climbs"], closed["failure_kinds"]) == (3, 2, {"fall:tip_over": 1})
    assert (closed["median_footsteps"], closed["median_replans"], closed["median_wall_s"]) == (11.0, 2.0, 20.0)
    assert (opened["climbs"], opened["failure_kinds"], opened["median_wall_s"]) == (0, {"short_of_goal": 2}, None)


SUITE = """\
schema_version: 1
kind: bench_suite
name: robust_tiny
obstacles:
  - {{obstacle: {terrain}}}
methods:
  - {{name: beam1, planner: beam, width: 1}}
replay_noise_seeds: 0
robustness: {{method: beam1, noise: [none], seeds: [1], modes: [open_loop, closed_loop]}}
"""


def test_a_suite_runs_its_robustness_runs_once_and_reports_them(course, tmp_path: Path):
    """The suite's cell is put on disk as finished (the course's plan), so only the runs simulate;
    a rerun keeps every run; results.md gets the rates."""
    suite = tmp_path / "suite.yaml"
    suite.write_text(SUITE.format(terrain=course["terrain_path"]))
    messages: list[str] = []
    run = SuiteRun(load_suite(suite), tmp_path / "out", SerialExecutor(), say=messages.append, params_path=PARAMS)
    directory = cell_dir(run.out, "flat_short", "beam1")
    shutil.copytree(course["plan"].parent, directory)
    cell = {"obstacle": "flat_short", "family": "file", "method": "beam1", "planner": "beam", "width": 1, "success": True,
            "footsteps": 1, "plan": "cells/flat_short__beam1/plan.json", "inputs": run.inputs("flat_short", "beam1")}
    (directory / "cell.json").write_text(json.dumps(cell))
    section = run.run()["robustness"]
    assert [(r["mode"], r["noise"], r["seed"]) for r in section["runs"]] == [("open_loop", "none", 1), ("closed_loop", "none", 1)]
    assert all(r["success"] for r in section["runs"]), section["runs"]  # the planner's own world
    assert {(r["mode"], r["climbs"], r["runs"]) for r in section["rates"]} == {("open_loop", 1, 1), ("closed_loop", 1, 1)}
    assert "robustness: 0 of 2 runs kept, running 2 ..." in messages

    again = SuiteRun(load_suite(suite), tmp_path / "out", SerialExecutor(), say=messages.append, params_path=PARAMS)
    assert again.run()["robustness"]["runs"] == section["runs"]
    assert messages[-1] == "robustness: 2 of 2 runs kept, running 0 ..."

    from quadclimb.experiments.report import robustness_markdown
    text = "\n".join(robustness_markdown(json.loads((tmp_path / "out" / "results.json").read_text())["robustness"]))
    assert "| `flat_short` | 1/1 | 1/1 |" in text and "open-loop replay vs closed loop" in text


def put_finished_cell(run: SuiteRun, course: dict) -> None:
    """The tiny suite's cell on disk as finished: the course's plan, with the metrics the cells'
    table of results.md reads, so only the robustness runs simulate."""
    directory = cell_dir(run.out, "flat_short", "beam1")
    shutil.copytree(course["plan"].parent, directory)
    cell = {"obstacle": "flat_short", "family": "file", "method": "beam1", "planner": "beam", "width": 1, "success": True,
            "footsteps": 1, "plan": "cells/flat_short__beam1/plan.json", "inputs": run.inputs("flat_short", "beam1"),
            "sim_time_s": 1.0, "time_to_goal_s": 1.0, "planning_wall_s": 1.0, "rollouts": 5, "min_cg_margin_m": None,
            "max_torque_fraction": None, "max_body_tilt_deg": None, "noisy_replays": 0, "noisy_replay_successes": 0,
            "failure_kind": None}
    (directory / "cell.json").write_text(json.dumps(cell))


class InterruptedAfterFirst(SerialExecutor):
    """Makes the first item of a map, then is interrupted as a worker pool is by Ctrl-C."""

    def map(self, fn, items, context=None, progress=None, chunksize=None):
        fn(items[0])
        raise KeyboardInterrupt


def test_an_interrupted_suite_writes_the_tables_of_the_runs_it_finished(course, tmp_path: Path):
    """A suite too long for one sitting: interrupted among its robustness runs, results.json and
    results.md hold the runs finished on disk and say how many are still to make; the same
    command continues with the rest and the note goes."""
    from quadclimb.experiments.report import robustness_markdown

    suite = tmp_path / "suite.yaml"
    suite.write_text(SUITE.format(terrain=course["terrain_path"]).replace("seeds: [1], modes: [open_loop, closed_loop]",
                                                                          "seeds: [1, 2], modes: [open_loop]"))

    def suite_run(executor) -> SuiteRun:
        run = SuiteRun(load_suite(suite), tmp_path / "out", executor, say=lambda _: None, params_path=PARAMS)
        if not cell_dir(run.out, "flat_short", "beam1").exists():
            put_finished_cell(run, course)
        return run

    with pytest.raises(KeyboardInterrupt):
        suite_run(InterruptedAfterFirst()).run()
    section = json.loads((tmp_path / "out" / "results.json").read_text())["robustness"]
    assert [r["seed"] for r in section["runs"]] == [1] and section["runs_pending"] == 1
    assert "**Partial: 1 of 2 runs not made yet**" in "\n".join(robustness_markdown(section))

    section = suite_run(SerialExecutor()).run()["robustness"]
    assert [r["seed"] for r in section["runs"]] == [1, 2] and section["runs_pending"] == 0
    assert "Partial" not in "\n".join(robustness_markdown(section))


def test_bench_suite_interrupted_writes_its_report_and_exits_130(course, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """`quadclimb bench-suite` stopped by Ctrl-C among the robustness runs: exit 130, and
    results.md says which part of the suite is made."""
    from typer.testing import CliRunner

    import quadclimb.cli as cli

    suite = tmp_path / "suite.yaml"
    suite.write_text(SUITE.format(terrain=course["terrain_path"]).replace("seeds: [1], modes: [open_loop, closed_loop]",
                                                                          "seeds: [1, 2], modes: [open_loop]"))
    out = tmp_path / "out"
    put_finished_cell(SuiteRun(load_suite(suite), out, SerialExecutor(), params_path=PARAMS), course)
    monkeypatch.setattr(cli, "make_executor", lambda workers: InterruptedAfterFirst())
    result = CliRunner().invoke(cli.app, ["bench-suite", "--suite", str(suite), "--out", str(out), "--params", str(PARAMS),
                                          "--workers", "1", "--quiet"])
    assert result.exit_code == 130, result.output
    assert "**Partial: 1 of 2 runs not made yet**" in (out / "results.md").read_text()


def test_report_only_writes_the_tables_of_what_is_on_disk_and_counts_the_rest(course, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """`bench-suite --report-only` computes nothing: a cell not made and the runs it would start
    are counted as to make; with the cell and one of its two runs made, the tables hold that run."""
    from typer.testing import CliRunner

    import quadclimb.cli as cli
    from quadclimb.experiments.report import robustness_markdown

    suite = tmp_path / "suite.yaml"
    suite.write_text(SUITE.format(terrain=course["terrain_path"]).replace("seeds: [1], modes: [open_loop, closed_loop]",
                                                                          "seeds: [1, 2], modes: [open_loop]"))
    out = tmp_path / "out"
    monkeypatch.setattr(rb, "run_one", lambda job: pytest.fail("--report-only ran a robustness run"))
    nothing = SuiteRun(load_suite(suite), out, SerialExecutor(), params_path=PARAMS).report_only()
    assert nothing["cells"] == [] and nothing["cells_pending"] == 1 and "robustness" not in nothing
    monkeypatch.undo()

    put_finished_cell(SuiteRun(load_suite(suite), out, SerialExecutor(), params_path=PARAMS), course)
    with pytest.raises(KeyboardInterrupt):
        SuiteRun(load_suite(suite), out, InterruptedAfterFirst(), params_path=PARAMS).run()
    (out / "results.json").unlink()
    result = CliRunner().invoke(cli.app, ["bench-suite", "--suite", str(suite), "--out", str(out), "--params", str(PARAMS),
                                          "--report-only"])
    assert result.exit_code == 0, result.output
    document = json.loads((out / "results.json").read_text())
    assert document["cells_pending"] == 0 and [r["seed"] for r in document["robustness"]["runs"]] == [1]
    assert document["robustness"]["runs_pending"] == 1
    assert "**Partial: 1 of 2 runs not made yet**" in "\n".join(robustness_markdown(document["robustness"]))
    assert "1 cells made, 0 to make; 1 robustness runs made, 1 to make" in result.output


def test_each_level_can_start_from_its_own_methods_plans(course, tmp_path: Path):
    """`robustness.method` as a mapping: each level's runs start from that method's cells (say a
    plan checked in that level's perturbed worlds) and are kept in those cells' directories."""
    suite = tmp_path / "suite.yaml"
    suite.write_text(SUITE.format(terrain=course["terrain_path"])
                     .replace("  - {name: beam1, planner: beam, width: 1}",
                              "  - {name: beam1, planner: beam, width: 1}\n"
                              "  - {name: beam1_mild, planner: beam, width: 1, params: lowlevel_initial}")
                     .replace("method: beam1, noise: [none], seeds: [1], modes: [open_loop, closed_loop]",
                              "method: {none: beam1, mild: beam1_mild}, noise: [none, mild], seeds: [1], modes: [open_loop]"))
    spec = load_suite(suite).robustness
    assert spec.methods == ("beam1", "beam1_mild") and spec.method_for("mild") == "beam1_mild"
    run = SuiteRun(load_suite(suite), tmp_path / "out", SerialExecutor(), say=lambda _: None, params_path=PARAMS)
    for method in spec.methods:
        directory = cell_dir(run.out, "flat_short", method)
        shutil.copytree(course["plan"].parent, directory)
        cell = {"obstacle": "flat_short", "family": "file", "method": method, "planner": "beam", "width": 1, "success": True,
                "footsteps": 1, "plan": f"cells/flat_short__{method}/plan.json", "inputs": run.inputs("flat_short", method)}
        (directory / "cell.json").write_text(json.dumps(cell))
    section = run.run()["robustness"]
    assert [(r["noise"], r["seed"]) for r in section["runs"]] == [("none", 1), ("mild", 1)]
    assert rb.run_file(cell_dir(run.out, "flat_short", "beam1"), "none", "open_loop", 1).is_file()
    assert rb.run_file(cell_dir(run.out, "flat_short", "beam1_mild"), "mild", "open_loop", 1).is_file()
    assert not rb.run_file(cell_dir(run.out, "flat_short", "beam1"), "mild", "open_loop", 1).exists()
    assert section["method"] == {"none": "beam1", "mild": "beam1_mild"}
    # Each level's runs are keyed by (and would execute with) their method's own controller.
    recorded = {r["noise"]: json.loads(rb.run_file(cell_dir(run.out, "flat_short", m), r["noise"], "open_loop", 1).read_text())
                for r, m in zip(section["runs"], ("beam1", "beam1_mild"))}
    assert recorded["none"]["inputs"]["params"] == load_params(PARAMS).to_record()
    assert recorded["mild"]["inputs"]["params"] == load_params(configs_dir() / "params" / "lowlevel_initial.yaml").to_record()

    from quadclimb.experiments.report import robustness_markdown
    assert "(beam1 at none, beam1_mild at mild nominal plans" in "\n".join(robustness_markdown(section))


def test_a_run_recorded_before_an_execute_setting_existed_is_kept(tmp_path: Path):
    # A field added to ExecuteSettings with its old behaviour as default must not make every
    # finished closed-loop run stale; a changed value must.
    from dataclasses import asdict

    current = {"seed": 1, "execute_settings": json.loads(json.dumps(asdict(rb.EXECUTE_SETTINGS)))}
    older = {"seed": 1, "execute_settings": {k: v for k, v in current["execute_settings"].items() if k != "restart_contacts"}}
    path = tmp_path / "run.json"
    path.write_text(json.dumps({"success": True, "inputs": older}))
    assert rb.load_run(path, current)[0] == {"success": True, "inputs": older}
    changed = {"seed": 1, "execute_settings": {**older, "replan_width": 7}}
    path.write_text(json.dumps({"success": True, "inputs": changed}))
    assert rb.load_run(path, current) == (None, "execute_settings changed")


def test_a_closed_loop_run_runs_with_the_settings_its_inputs_record(course, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    # A suite's `robustness.execute` changes reach the loop through the run's inputs, and a run
    # made with other settings is stale.
    from dataclasses import replace

    changed = replace(rb.EXECUTE_SETTINGS, slip_tolerance_m=0.015, touchdown_guard=False)
    inputs = rb.run_inputs(course["plan"], "mild", 1, "closed_loop", load_params(PARAMS).to_record(), VALUE, changed)
    shipped = rb.run_inputs(course["plan"], "mild", 1, "closed_loop", load_params(PARAMS).to_record(), VALUE)
    assert inputs["execute_settings"]["slip_tolerance_m"] == 0.015 and shipped["execute_settings"]["slip_tolerance_m"] == 0.030
    path = tmp_path / "run.json"
    path.write_text(json.dumps({"success": True, "inputs": shipped}))
    assert rb.load_run(path, inputs) == (None, "execute_settings changed")
    ran_with = []

    class Ran(Exception):
        pass

    def execute_records_its_settings(*args):
        ran_with.append(args[8])  # execute(terrain, params, value, level, seed, out, prov, planner settings, settings, ...)
        raise Ran

    monkeypatch.setattr(rb, "execute", execute_records_its_settings)
    job = rb.RunJob("flat_short", "file", "mild", 1, "closed_loop", str(course["plan"]), str(PARAMS), str(VALUE),
                    str(tmp_path / "mild__closed_loop__seed1.json"), inputs)
    with pytest.raises(Ran):
        rb.run_one(job)
    assert ran_with == [changed]
    from quadclimb.experiments.report import robustness_markdown

    section = {"runs": [], "rates": [], "seeds": [1], "method": "beam1", "noise": ["mild"], "wall_s": 0.0,
               "execute": {"slip_tolerance_m": 0.015, "touchdown_guard": False}}
    assert "except `slip_tolerance_m` = 0.015, `touchdown_guard` = False" in "\n".join(robustness_markdown(section))
    assert "except" not in "\n".join(robustness_markdown({**section, "execute": {}}))


@pytest.mark.parametrize("added", [("frame_gain", "other_feet_when_stuck"), ("replan_fallback_width",), ("replan_slip_tolerance_m",),
                                   ("touchdown_guard",), ("progress_window",), ("stuck_partner_back_dx",),
                                   ("touch_map_tolerance_m",)])
def test_a_run_recorded_before_a_loop_setting_existed_is_stale(tmp_path: Path, added):
    # frame_gain and other_feet_when_stuck (session 9), replan_fallback_width (session 10),
    # replan_slip_tolerance_m (session 20), touchdown_guard (session 21), progress_window (session 23),
    # stuck_partner_back_dx (session 28), touch_map_tolerance_m (added in session 29, on by
    # default since session 30) change the runs: a record
    # without them ran as the loop did before them
    # (`ExecuteSettings.BEFORE_FIELDS_EXISTED`) and must be run again.
    from dataclasses import asdict

    current = {"seed": 1, "execute_settings": json.loads(json.dumps(asdict(rb.EXECUTE_SETTINGS)))}
    for name in added:
        assert current["execute_settings"][name] != rb.EXECUTE_SETTINGS.BEFORE_FIELDS_EXISTED[name]
    older = {k: v for k, v in current["execute_settings"].items() if k not in added}
    path = tmp_path / "run.json"
    path.write_text(json.dumps({"success": True, "inputs": {"seed": 1, "execute_settings": older}}))
    assert rb.load_run(path, current) == (None, "execute_settings changed")
    # Written with today's values, the same record is kept.
    path.write_text(json.dumps({"success": True, "inputs": current}))
    assert rb.load_run(path, current)[0] is not None


@pytest.mark.parametrize("added", ["estimator", "replan_rise_clearance_m"])
def test_a_run_recorded_before_a_setting_that_changes_nothing_by_default_is_kept(tmp_path: Path, added):
    # Before `ExecuteSettings.estimator` (session 21) the loop fed the controller the odometry
    # at every level but `none`, and the suites' robustness runs are at mild and hard: their
    # records ran as today's default does. The opt-in rise clearance (session 27) is off by
    # default, as the loop was before it.
    from dataclasses import asdict

    current = {"seed": 1, "execute_settings": json.loads(json.dumps(asdict(rb.EXECUTE_SETTINGS)))}
    assert getattr(rb.EXECUTE_SETTINGS.from_record({}), added) == getattr(rb.EXECUTE_SETTINGS, added)
    older = {k: v for k, v in current["execute_settings"].items() if k != added}
    path = tmp_path / "run.json"
    path.write_text(json.dumps({"success": True, "inputs": {"seed": 1, "execute_settings": older}}))
    assert rb.load_run(path, current)[0] is not None
