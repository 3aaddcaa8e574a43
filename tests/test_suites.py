"""Experiment suites (`quadclimb bench-suite`): files, terrain families, a tiny suite end to end,
resuming after a kill."""

from __future__ import annotations

import dataclasses
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from quadclimb.cli import app
from quadclimb.config import load_terrain, resolve_obstacle, terrain_config_from_dict
from quadclimb.experiments.runner import SuiteRun, cell_dir
from quadclimb.experiments.suites import (
    angled_step_terrain,
    four_heights_terrain,
    irregular_step_terrain,
    load_suite,
    step_terrain,
)
from quadclimb.highlevel.execute import ExecuteSettings
from quadclimb.lowlevel.params import load_params
from quadclimb.parallel import SerialExecutor
from quadclimb.schema import ConfigError

runner = CliRunner()

TINY = """\
schema_version: 1
kind: bench_suite
name: tiny
obstacles:
  - {family: step, height_cm: [0]}
  - {obstacle: step4cm}
methods:
  - {name: greedy, planner: greedy}
  - {name: beam2, planner: beam, width: 2}
replay_noise_seeds: 2
"""

# What the end-to-end tests run: flat ground and the 4 cm step (greedy only there, for time). With
# the controller trained on flat and the 2.6 cm step only, width 2 dead-ends on flat ground at
# depth 6 (as greedy does at depth 10), so beam2 falls back to width 10, which walks it.
TINY_RUN = TINY.replace("- {obstacle: step4cm}", "- {obstacle: step4cm, methods: [greedy]}").replace(
    "width: 2}", "width: 2, fallback_width: 10}")

CELL_KEYS = {"success", "failure_kind", "footsteps", "sim_time_s", "planning_wall_s", "rollouts", "min_cg_margin_m",
             "max_torque_fraction", "max_body_tilt_deg", "noisy_replays", "noisy_replay_successes"}


def timing_free(cell: dict) -> dict:
    return {k: v for k, v in cell.items() if k not in ("planning_wall_s", "cell_wall_s")}


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """The tiny suite run once through the CLI (two obstacles x two methods)."""
    root = tmp_path_factory.mktemp("suite")
    suite = root / "tiny.yaml"
    suite.write_text(TINY_RUN)
    out = root / "out"
    result = runner.invoke(app, ["bench-suite", "--suite", str(suite), "--workers", "1", "--out", str(out)])
    assert result.exit_code == 0, result.output
    return suite, out


@pytest.mark.slow  # the tiny suite: 40-90 s here; make test-all runs it
def test_tiny_suite_runs_end_to_end_with_every_metric(tiny_run):
    suite, out = tiny_run
    document = json.loads((out / "results.json").read_text())
    assert document["suite"] == "tiny"
    assert document["wall_s"] == pytest.approx(sum(c["cell_wall_s"] for c in document["cells"]), abs=0.2)
    cells = document["cells"]
    assert [(c["obstacle"], c["method"]) for c in cells] == [("step0cm", "greedy"), ("step0cm", "beam2"), ("step4cm", "greedy")]
    for c in cells:
        assert CELL_KEYS <= set(c), c
        assert c["rollouts"] > 0 and c["planning_wall_s"] > 0
        assert (out / c["plan"]).is_file() and (out / c["plan"]).with_name("top_view.png").is_file()
        if c["success"]:
            assert c["failure_kind"] is None and c["footsteps"] > 0 and 0 < c["max_torque_fraction"] <= 1.01
        else:
            assert c["failure_kind"]  # every miss says why
    widened = cells[1]
    assert widened["success"] and widened["widths_searched"] == [2, 10]  # flat ground is walked over to the goal
    # The generated terrain is saved with the results.
    assert load_terrain(out / "terrains" / "step0cm.yaml").boxes == ()
    table = (out / "results.md").read_text()
    assert "| `step4cm` | greedy |" in table
    for plot in ("success_vs_height.png", "planning_time.png", "learning_curve.png"):
        assert (out / plot).stat().st_size > 1000


@pytest.mark.slow  # the tiny suite: 40-90 s here; make test-all runs it
def test_rerun_keeps_finished_cells_and_recomputes_a_missing_one_identically(tiny_run):
    suite, out = tiny_run
    before = json.loads((out / "results.json").read_text())["cells"]
    # A cell that had not finished: its plan may be on disk, its cell.json is not.
    (cell_dir(out, "step4cm", "greedy") / "cell.json").unlink()
    run = SuiteRun(load_suite(suite), out, SerialExecutor())
    after = run.run()["cells"]
    assert run.recomputed == [("step4cm", "greedy")]
    assert [timing_free(c) for c in after] == [timing_free(c) for c in before]


@pytest.mark.slow  # the tiny suite: 40-90 s here; make test-all runs it
def test_a_killed_run_keeps_its_finished_cells(tmp_path: Path):
    suite = tmp_path / "tiny.yaml"
    suite.write_text(TINY)
    out = tmp_path / "out"
    first = cell_dir(out, "step0cm", "greedy") / "cell.json"
    process = subprocess.Popen([sys.executable, "-m", "quadclimb.cli", "bench-suite", "--suite", str(suite), "--workers", "1",
                                "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not first.is_file() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.2)
    assert first.is_file(), "the first cell never finished"
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=60) == 130
    kept = json.loads(first.read_text())
    run = SuiteRun(load_suite(suite), out, SerialExecutor())
    cells = run.run()["cells"]
    assert ("step0cm", "greedy") not in run.recomputed
    assert timing_free(cells[0]) == timing_free(kept)
    assert not list(out.rglob("*.tmp*"))  # no half-written file left behind


@pytest.mark.parametrize(
    "change, key",
    [
        (("- {name: greedy, planner: greedy}", "- {name: greedy, planner: astar}"), "methods[0].planner"),
        (("- {obstacle: step4cm}", "- {obstacle: nosuch}"), "obstacles[1].obstacle"),
        (("- {family: step, height_cm: [0]}", "- {family: stairs, height_cm: [0]}"), "obstacles[0].family"),
        (("- {obstacle: step4cm}", "- {obstacle: step4cm, methods: [beam9]}"), "obstacles"),
        (("replay_noise_seeds: 2", "replay_noise_seeds: two"), "replay_noise_seeds"),
        (("- {obstacle: step4cm}", "- {family: four_heights, heights_cm: [[1.5, 3]]}"), "obstacles[1].heights_cm[0]"),
        (("- {obstacle: step4cm}", "- {family: four_heights, heights_cm: [[1.5, 3, 0]]}"), "obstacles[1].heights_cm[0]"),
        (("replay_noise_seeds: 2", "robustness: {method: beam9, noise: [mild]}"), "robustness.method"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [nosuch]}"), "robustness.noise[0]"),
        (("replay_noise_seeds: 2", "robustness: {method: {mild: beam2}, noise: [mild, hard]}"), "robustness.method"),
        (("replay_noise_seeds: 2", "robustness: {method: {mild: beam9}, noise: [mild]}"), "robustness.method.mild"),
        (("- {obstacle: step4cm}\nmethods:\n  - {name: greedy, planner: greedy}\n  - {name: beam2, planner: beam, width: 2}\nreplay_noise_seeds: 2",
          "- {obstacle: step4cm, methods: [greedy]}\nmethods:\n  - {name: greedy, planner: greedy}\n  - {name: beam2, planner: beam, width: 2}\n"
          "robustness: {method: {mild: greedy, hard: beam2}, noise: [mild, hard]}"), "robustness.method.hard"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], seeds: 0}"), "robustness.seeds"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], modes: [sideways]}"), "robustness.modes"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], budget: 3}"), "robustness.budget"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], execute: {nosuch: 1}}"), "robustness.execute.nosuch"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], execute: [1]}"), "robustness.execute"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], execute: {replan_width: 0}}"),
         "robustness.execute.replan_width"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], execute: {touchdown_guard: 3}}"),
         "robustness.execute.touchdown_guard"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], execute: {slip_tolerance_m: true}}"),
         "robustness.execute.slip_tolerance_m"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], execute: {estimator: kalman}}"),
         "robustness.execute.estimator"),
        (("replay_noise_seeds: 2", "robustness: {method: beam2, noise: [mild], execute: {replan_width: 2.5}}"),
         "robustness.execute.replan_width"),
        (("width: 2}", "width: 2, fallback_width: 2}"), "methods[1].fallback_width"),
        (("planner: greedy}", "planner: greedy, fallback_width: 30}"), "methods[0].fallback_width"),
        (("width: 2}", "width: 2, clearance_m: -0.001}"), "methods[1].clearance_m"),
        (("width: 2}", "width: 2, edge_clearance_m: 0.5}"), "methods[1].edge_clearance_m"),
        (("width: 2}", "width: 2, clearance_m: five}"), "methods[1].clearance_m"),
        (("width: 2}", "width: 2, slip_tolerance_m: 0}"), "methods[1].slip_tolerance_m"),
        (("planner: greedy}", "planner: rrt, slip_tolerance_m: 0.006}"), "methods[0].slip_tolerance_m"),
        (("width: 2}", "width: 2, perturbed_worlds: -1}"), "methods[1].perturbed_worlds"),
        (("width: 2}", "width: 2, perturbed_worlds: 1.5}"), "methods[1].perturbed_worlds"),
        (("width: 2}", "width: 2, perturbed_noise: nosuch}"), "methods[1].perturbed_noise"),
        (("width: 2}", "width: 2, params: nosuch}"), "methods[1].params"),
        (("width: 2}", "width: 2, params: 3}"), "methods[1].params"),
        (("width: 2}", "width: 2, params: value}"), "methods[1].params"),  # a value file, not parameters
    ],
)
def test_bad_suite_files_exit_2_with_one_line(tmp_path: Path, change, key):
    path = tmp_path / "bad.yaml"
    path.write_text(TINY.replace(*change))
    result = runner.invoke(app, ["bench-suite", "--suite", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    # The exact key, not a substring: "obstacles" is in every obstacles[i]... message too.
    assert len(lines) == 1 and f"{path}: {key}: expected " in lines[0], lines
    assert not (tmp_path / "out").exists()


def test_a_suites_execute_changes_are_its_closed_loops_settings(tmp_path: Path):
    # `robustness.execute` changes fields of the shipped ExecuteSettings for the suite's closed
    # loop (so a loop of another session can be rerun); without it the shipped settings run.
    path = tmp_path / "loop.yaml"
    path.write_text(TINY.replace("replay_noise_seeds: 2", "replay_noise_seeds: 2\nrobustness: {method: beam2, noise: [mild], "
                                 "execute: {slip_tolerance_m: 0.015, touchdown_guard: false, replan_fallback_width: null}}"))
    spec = load_suite(path).robustness
    assert spec.execute == (("replan_fallback_width", None), ("slip_tolerance_m", 0.015), ("touchdown_guard", False))
    settings = spec.execute_settings()
    assert (settings.slip_tolerance_m, settings.touchdown_guard, settings.replan_fallback_width) == (0.015, False, None)
    assert dataclasses.replace(settings, slip_tolerance_m=0.030, touchdown_guard=True, replan_fallback_width=10) == ExecuteSettings()
    path.write_text(TINY.replace("replay_noise_seeds: 2", "replay_noise_seeds: 2\nrobustness: {method: beam2, noise: [mild]}"))
    assert load_suite(path).robustness.execute_settings() == ExecuteSettings()


def test_generated_terrains_match_the_shipped_ones():
    for generated, shipped in ((step_terrain(4), "step4cm"), (angled_step_terrain(4, 20), "angled_step4cm_20deg"),
                               (irregular_step_terrain(6, 3), "irregular_6_3"), (four_heights_terrain(1.5, 3, 4.5), "four_heights")):
        a, b = terrain_config_from_dict(generated), load_terrain(resolve_obstacle(shipped))
        assert (a.start_x, a.start_y, a.goal_x) == pytest.approx((b.start_x, b.start_y, b.goal_x))
        assert len(a.boxes) == len(b.boxes)
        for x, y in zip(a.boxes, b.boxes):
            assert np.allclose(x.center, y.center, atol=1e-6) and np.allclose(x.size, y.size)
            assert x.yaw_deg == pytest.approx(y.yaw_deg)
    # A mirrored angle mirrors the step and keeps the goal as far past the face.
    left, right = terrain_config_from_dict(angled_step_terrain(4, 20)), terrain_config_from_dict(angled_step_terrain(4, -20))
    assert right.goal_x == left.goal_x and right.start_x == left.start_x
    assert right.boxes[0].center[1] == pytest.approx(-left.boxes[0].center[1])


def test_four_heights_layouts_come_from_parameters(tmp_path: Path):
    path = tmp_path / "layouts.yaml"
    path.write_text(TINY.replace("- {obstacle: step4cm}", "- {family: four_heights, heights_cm: [[1.5, 3, 4.5], [3, 1.5, 4.5], [0, 2, 3]]}"))
    specs = [o for o in load_suite(path).obstacles if o.family == "four_heights"]
    assert [o.name for o in specs] == ["four_heights_1_5_3_4_5", "four_heights_3_1_5_4_5", "four_heights_0_2_3"]
    assert specs[1].parameters == {"left_cm": 3.0, "right_cm": 1.5, "far_cm": 4.5}
    flat_left = terrain_config_from_dict(specs[2].terrain)
    assert [b.name for b in flat_left.boxes] == ["right_2cm", "far_3cm"]  # a 0 cm block is the ground
    assert flat_left.goal_x == pytest.approx(0.27)


def test_shipped_suites_load():
    root = Path(__file__).resolve().parents[1] / "configs" / "suites"
    paper = load_suite(root / "paper.yaml")
    heights = sorted(o.parameters["height_cm"] for o in paper.obstacles if o.family == "step")
    assert heights == [0, 1, 2, 3, 4, 5, 6]
    angles = sorted(o.parameters["angle_deg"] for o in paper.obstacles if o.family == "angled_step")
    assert angles == [-30, -20, -10, 10, 20, 30]
    assert {m.value.label() for m in load_suite(root / "ablations.yaml").methods if m.value} == {"qp_beta0", "bellman", "td_lr0.002"}
    assert any(m.planner == "rrt" and m.budget_factor >= 10 for m in load_suite(root / "baselines.yaml").methods)
    # Issue 12: every family of the paper suite, >= 10 seeds, mild and hard, open vs closed loop.
    robustness = load_suite(root / "robustness.yaml")
    assert {o.family for o in robustness.obstacles} == {o.family for o in paper.obstacles} - {"file"} | {"four_heights"}
    assert len(robustness.robustness.seeds) >= 10 and robustness.robustness.noise == ("mild", "hard")
    assert robustness.robustness.modes == ("open_loop", "closed_loop")


def assert_cells_are_the_robustness_plans(results: Path, n_cells: int) -> None:
    """A suite that only runs the robustness suite's plans in other worlds or with another loop
    has one committed plan per cell, each results/robustness/'s byte for byte (copied, not replanned)."""
    plans = sorted((results / "cells").glob("*/plan.json"))
    assert len(plans) == n_cells
    for plan in plans:
        assert plan.read_bytes() == (results.parent / "robustness" / "cells" / plan.parent.name / "plan.json").read_bytes()


def test_the_seeds_11_20_suite_is_the_robustness_suite_on_other_worlds_with_its_plans():
    """configs/suites/robustness_seeds11_20.yaml measures the robustness suite's rates beyond its
    own seeds: the same obstacles, methods, levels and loop, other seeds, and its committed cells
    the robustness suite's plans byte for byte (copied, not replanned)."""
    repo = Path(__file__).resolve().parents[1]
    base = load_suite(repo / "configs" / "suites" / "robustness.yaml")
    more = load_suite(repo / "configs" / "suites" / "robustness_seeds11_20.yaml")
    assert more.obstacles == base.obstacles and more.methods == base.methods and more.cells == base.cells
    assert more.robustness.level_methods == base.robustness.level_methods
    assert more.robustness.noise == base.robustness.noise and more.robustness.modes == base.robustness.modes
    assert more.robustness.execute == base.robustness.execute
    assert more.robustness.seeds == tuple(range(11, 21)) and not set(more.robustness.seeds) & set(base.robustness.seeds)
    assert_cells_are_the_robustness_plans(repo / "results" / "robustness_seeds11_20", len(base.cells))


def test_the_rise_suite_is_the_robustness_suites_closed_loop_with_one_setting_changed():
    """configs/suites/robustness_rise.yaml measures `replan_rise_clearance_m` on the robustness
    suite's worlds: the same obstacles, methods and levels, seeds 1-20 (those of both committed
    suites), closed loop only, that one loop setting changed, and its committed cells the
    robustness suite's plans byte for byte."""
    repo = Path(__file__).resolve().parents[1]
    base = load_suite(repo / "configs" / "suites" / "robustness.yaml")
    more = load_suite(repo / "configs" / "suites" / "robustness_seeds11_20.yaml")
    rise = load_suite(repo / "configs" / "suites" / "robustness_rise.yaml")
    assert rise.obstacles == base.obstacles and rise.methods == base.methods and rise.cells == base.cells
    assert rise.robustness.level_methods == base.robustness.level_methods
    assert set(rise.robustness.noise) == set(base.robustness.noise) and rise.robustness.modes == ("closed_loop",)
    assert rise.robustness.seeds == base.robustness.seeds + more.robustness.seeds
    assert dict(rise.robustness.execute) == {**dict(base.robustness.execute), "replan_rise_clearance_m": 0.02}
    assert_cells_are_the_robustness_plans(repo / "results" / "robustness_rise", len(base.cells))


# ---------------------------------------------------------------------------------------------
# Stale cells: a finished cell is kept only while everything that decides it is unchanged


def finished_tiny(tmp_path: Path, **kwargs) -> SuiteRun:
    """A tiny suite whose every cell is on disk as finished (with the run's inputs), no physics."""
    suite = tmp_path / "tiny.yaml"
    suite.write_text(TINY)
    run = SuiteRun(load_suite(suite), tmp_path / "out", SerialExecutor(), **kwargs)
    for obstacle, method in run.suite.cells:
        directory = cell_dir(run.out, obstacle, method)
        directory.mkdir(parents=True)
        cell = {"obstacle": obstacle, "method": method, "success": True, "inputs": run.inputs(obstacle, method)}
        (directory / "cell.json").write_text(json.dumps(cell))
    return run


def test_nothing_changed_reruns_no_cell(tmp_path: Path):
    run = finished_tiny(tmp_path)
    fresh_look = SuiteRun(run.suite, run.out, SerialExecutor())
    document = fresh_look.run()  # would plan (minutes) if any cell were stale
    assert fresh_look.recomputed == [] and fresh_look.stale == {}
    assert len(document["cells"]) == 4


def test_changed_parameters_make_every_cell_stale(tmp_path: Path):
    from quadclimb.cli import DEFAULT_INITIAL_PARAMS

    run = finished_tiny(tmp_path)
    retrained = SuiteRun(run.suite, run.out, SerialExecutor(), params_path=DEFAULT_INITIAL_PARAMS)
    assert all(retrained.load_cell(o, m) is None for o, m in run.suite.cells)
    assert set(retrained.stale.values()) == {"params changed"}


def test_a_methods_own_parameters_key_its_cells_and_only_its_own(tmp_path: Path):
    """`params:` names another low-level parameter file: cells of that method record (and are
    keyed by) its parameters, the other methods' keep the suite run's."""
    from quadclimb.cli import DEFAULT_INITIAL_PARAMS

    run = finished_tiny(tmp_path)
    text = run.suite.path.read_text().replace("width: 2}", "width: 2, params: lowlevel_initial}")
    assert text != run.suite.path.read_text()
    own = tmp_path / "own.yaml"
    own.write_text(text)
    suite = load_suite(own)
    method = next(m for m in suite.methods if m.params is not None)
    again = SuiteRun(suite, run.out, SerialExecutor())
    assert again.params_for(method)[0] == DEFAULT_INITIAL_PARAMS.resolve()
    assert again.inputs(suite.cells[0][0], method.name)["params"] == load_params(DEFAULT_INITIAL_PARAMS).to_record()
    stale = {key for key in suite.cells if again.load_cell(*key) is None}
    assert stale == {key for key in suite.cells if key[1] == method.name}
    assert set(again.stale.values()) == {"method, params changed"}


def test_planner_settings_version_and_value_key_a_cell(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    import quadclimb.experiments.runner as runner_module

    run = finished_tiny(tmp_path)
    exhaustive = SuiteRun(run.suite, run.out, SerialExecutor(), exhaustive=True)
    assert exhaustive.load_cell("step4cm", "beam2") is None
    assert exhaustive.stale[("step4cm", "beam2")] == "planner_settings changed"
    monkeypatch.setattr(runner_module, "__version__", "9.9.9")
    later = SuiteRun(run.suite, run.out, SerialExecutor())
    assert later.load_cell("step4cm", "beam2") is None and later.stale[("step4cm", "beam2")] == "package_version changed"
    monkeypatch.undo()
    other_value = tmp_path / "value.yaml"
    other_value.write_text(runner_module.SHIPPED_VALUE.read_text() + "# the same weights in another file\n")
    monkeypatch.setattr(runner_module, "SHIPPED_VALUE", other_value)
    refit = SuiteRun(run.suite, run.out, SerialExecutor())
    assert refit.load_cell("step4cm", "beam2") is None and refit.stale[("step4cm", "beam2")] == "value_sha256 changed"


def test_a_fallback_width_makes_only_the_cells_without_a_first_search_plan_stale(tmp_path: Path):
    # The fallback search runs only after a first search found no plan: a cell that climbed at
    # its width is the same cell with a fallback, one that did not must be searched again.
    run = finished_tiny(tmp_path)
    failed = cell_dir(run.out, "step0cm", "beam2") / "cell.json"
    failed.write_text(json.dumps({**json.loads(failed.read_text()), "success": False}))
    suite = tmp_path / "widened.yaml"
    suite.write_text(TINY.replace("width: 2}", "width: 2, fallback_width: 6}"))
    widened = SuiteRun(load_suite(suite), run.out, SerialExecutor())
    assert widened.load_cell("step4cm", "beam2") is not None
    assert widened.load_cell("step0cm", "beam2") is None and widened.stale[("step0cm", "beam2")] == "method changed"
    assert widened.load_cell("step0cm", "greedy") is not None
    once_widened = cell_dir(run.out, "step4cm", "beam2") / "cell.json"  # climbed in its second search
    record = {**json.loads(once_widened.read_text()), "widths_searched": [2, 6], "inputs": widened.inputs("step4cm", "beam2")}
    once_widened.write_text(json.dumps(record))
    assert SuiteRun(load_suite(suite), run.out, SerialExecutor()).load_cell("step4cm", "beam2") is not None
    assert SuiteRun(run.suite, run.out, SerialExecutor()).load_cell("step4cm", "beam2") is None  # no fallback now


def test_only_a_cell_that_gave_up_both_margins_before_session_22_is_planned_again(tmp_path: Path):
    # Since session 22 `plan_footsteps` searches without the perturbed worlds at the tight slip
    # tolerance before the default: a plan found with either margin kept is the same plan, one
    # found with both given up may not be.
    run = finished_tiny(tmp_path)
    path = cell_dir(run.out, "step4cm", "beam2") / "cell.json"
    cell = json.loads(path.read_text())
    for gave_up, kept in (({"slip_fallback_from": 0.006}, True), ({"perturbed_fallback_from": 3}, True),
                          ({"slip_fallback_from": 0.006, "perturbed_fallback_from": 3}, False),
                          ({"slip_fallback_from": 0.006, "perturbed_fallback_from": 3, "margin_fallback_order": 2}, True)):
        path.write_text(json.dumps({**cell, **gave_up}))
        again = SuiteRun(run.suite, run.out, SerialExecutor())
        assert (again.load_cell("step4cm", "beam2") is not None) == kept, gave_up
        assert kept or "both robust margins" in again.stale[("step4cm", "beam2")]


def test_planner_settings_recorded_before_a_field_existed_keep_their_cells(tmp_path: Path):
    # A cell recorded before `clearance_m` existed was planned with no clearance, today's default.
    run = finished_tiny(tmp_path)
    path = cell_dir(run.out, "step4cm", "beam2") / "cell.json"
    cell = json.loads(path.read_text())
    del cell["inputs"]["planner_settings"]["clearance_m"]
    del cell["inputs"]["planner_settings"]["slip_tolerance_m"]  # nor `slip_tolerance_m` (session 19): 10 mm
    path.write_text(json.dumps(cell))
    assert SuiteRun(run.suite, run.out, SerialExecutor()).load_cell("step4cm", "beam2") is not None
    cell["inputs"]["planner_settings"]["clearance_m"] = 0.005
    path.write_text(json.dumps(cell))
    later = SuiteRun(run.suite, run.out, SerialExecutor())
    assert later.load_cell("step4cm", "beam2") is None and later.stale[("step4cm", "beam2")] == "planner_settings changed"


def test_a_methods_margins_are_its_cells_planner_settings_and_only_its_own(tmp_path: Path):
    # A robust method plans with its clearance, edge screen and perturbed worlds; the suite's other methods keep
    # the default planner, and their finished cells stay valid when the robust method is added.
    run = finished_tiny(tmp_path)
    suite = tmp_path / "robust.yaml"
    suite.write_text(TINY.replace("width: 2}", "width: 2}\n  - {name: robust, planner: beam, width: 2, clearance_m: 0.005, "
                                  "edge_clearance_m: 0.012, perturbed_worlds: 2, perturbed_noise: hard, slip_tolerance_m: 0.006}"))
    robust = SuiteRun(load_suite(suite), run.out, SerialExecutor())
    settings = robust.settings_for(robust.suite.method("robust"))
    assert settings.clearance_m == 0.005 and settings.lookahead.edge_clearance == 0.012
    assert settings.slip_tolerance_m == 0.006 and run.settings.slip_tolerance_m == 0.010
    assert settings.perturbed_worlds == 2 and settings.perturbed_noise == "hard"
    assert run.settings.perturbed_worlds == 0  # the other methods' plans are judged by one simulation
    assert robust.settings_for(robust.suite.method("beam2")) == run.settings
    assert robust.inputs("step4cm", "robust")["planner_settings"]["clearance_m"] == 0.005
    assert robust.inputs("step4cm", "robust")["planner_settings"]["perturbed_worlds"] == 2
    assert robust.load_cell("step4cm", "beam2") is not None and robust.load_cell("step4cm", "robust") is None
    exhaustive = SuiteRun(load_suite(suite), run.out, SerialExecutor(), exhaustive=True)
    with pytest.raises(ConfigError, match="edge_clearance_m"):
        exhaustive.settings_for(exhaustive.suite.method("robust"))


def test_fresh_and_cells_from_before_inputs_are_recomputed(tmp_path: Path):
    run = finished_tiny(tmp_path)
    fresh = SuiteRun(run.suite, run.out, SerialExecutor(), fresh=True)
    assert fresh.load_cell("step0cm", "greedy") is None and fresh.stale[("step0cm", "greedy")] == "--fresh"
    legacy = cell_dir(run.out, "step0cm", "greedy") / "cell.json"
    legacy.write_text(json.dumps({"obstacle": "step0cm", "method": "greedy", "success": True}))
    again = SuiteRun(run.suite, run.out, SerialExecutor())
    assert again.load_cell("step0cm", "greedy") is None
    assert again.stale[("step0cm", "greedy")] == "made before cells recorded their inputs"
    assert again.load_cell("step0cm", "beam2") is not None  # the others are kept


def test_success_rates_count_cells_per_family_and_method():
    from quadclimb.experiments.report import success_rates

    cells = [{"family": "four_heights", "method": m, "success": s}
             for m, s in (("qp_w2", True), ("qp_w2", False), ("beta0_w2", False), ("beta0_w2", False))]
    cells.append({"family": "obstacle", "method": "beam10", "success": True})  # one obstacle: no rate
    lines = success_rates(cells)
    assert "| four_heights | qp_w2 | 1/2 | 50% |" in lines and "| four_heights | beta0_w2 | 0/2 | 0% |" in lines
    assert not any("beam10" in line for line in lines)
    assert success_rates(cells[-1:]) == []


def test_a_cell_whose_plan_gave_up_a_margin_is_named_in_the_table():
    from quadclimb.experiments.report import margins_given_up

    kept = {"obstacle": "irregular_2_4", "method": "robust10", "slip_fallback_from": None, "perturbed_fallback_from": None}
    slip = {"obstacle": "step4cm", "method": "robust10", "slip_fallback_from": 0.006, "perturbed_fallback_from": None}
    both = {"obstacle": "step6cm", "method": "robust10", "slip_fallback_from": 0.006, "perturbed_fallback_from": 3}
    older = {"obstacle": "step2cm", "method": "robust10"}  # made before cells recorded it
    (line,) = [line for line in margins_given_up([kept, slip, both, older]) if line]
    assert "`step4cm` x robust10 (support slip 6 mm -> the default)" in line
    assert "`step6cm` x robust10 (support slip 6 mm -> the default, 3 perturbed worlds -> none)" in line
    assert "irregular_2_4" not in line and "step2cm" not in line
    assert margins_given_up([kept, older]) == []


def test_a_failed_cell_names_the_commonest_failure_of_the_deepest_failed_depth():
    """`runner.failure_kind`: the search's stop reason, then the commonest failure kind among
    the failed moves of the deepest depth where moves failed (shallower failures do not count)."""
    from types import SimpleNamespace

    from quadclimb.experiments.runner import failure_kind
    from quadclimb.highlevel.mdp import StepRecord
    from quadclimb.highlevel.search import Node, Transition

    def failed(depth: int, kind: str) -> Node:
        t = Transition(None, -100.0, None, terminal=True, success=False, info={"record": StepRecord(kind, 0.0, {}, None)})
        return Node(None, depth, -100.0, (None,) * depth, (t,) * depth, -100.0)

    nodes = [failed(1, "time_limit")] * 5 + [failed(3, "support_slip"), failed(3, "stalled"), failed(3, "stalled")]
    result = SimpleNamespace(search=SimpleNamespace(failures=nodes, stop_reason="exhausted"))
    assert failure_kind(result) == "exhausted; at depth 3 2 of 3 failed moves: stalled"
    assert failure_kind(SimpleNamespace(search=SimpleNamespace(failures=[], stop_reason="max_depth"))) == "max_depth"



@pytest.mark.slow  # the tiny suite, then its beam cell planned again
def test_a_committed_cell_planned_again_is_the_same_plan(tiny_run, tmp_path, capsys):
    # scripts/replan_cell.py: the cell's own inputs give its plan again, bit for bit, and it
    # says so (exit 0) with the counts of both searches.
    import importlib.util

    spec = importlib.util.spec_from_file_location("replan_cell", Path(__file__).parents[1] / "scripts" / "replan_cell.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    _, out = tiny_run
    assert module.main(["--cell", str(cell_dir(out, "step0cm", "beam2")), "--workers", "1", "--out", str(tmp_path / "again")]) == 0
    printed = capsys.readouterr().out
    assert "footsteps the same, trajectory the same to the bit" in printed and "moves_simulated" in printed
