"""The low-level commands end to end: train-lowlevel, eval-lowlevel, move, and their bad input."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from PIL import Image
from typer.testing import CliRunner

from quadclimb.cli import DEFAULT_INITIAL_PARAMS, app
from quadclimb.lowlevel.params import load_params, read_params_artifact

runner = CliRunner()

ONE_TASK = """\
schema_version: 1
kind: lowlevel_tasks
tasks:
  - {name: lf_flat, obstacle: flat, foot: lf, goal: [0.03, 0.0]}
"""


def one_line_error(result) -> str:
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.output
    return lines[0]


def test_train_lowlevel_writes_parameters_curve_and_provenance(tmp_path: Path):
    tasks = tmp_path / "tasks.yaml"
    tasks.write_text(ONE_TASK)
    out = tmp_path / "trained.yaml"
    args = ["train-lowlevel", "--tasks", str(tasks), "--scenarios", "1", "--iterations", "1", "--coords", "1", "--seed", "4", "--out", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    params, prov = read_params_artifact(out)
    assert prov["seed"] == 4 and prov["iterations"] == 1 and prov["scenarios"] == 1
    assert "train-lowlevel" in prov["command"]
    assert set(prov["configs"]) == {"tasks", "initial_params"}
    assert (tmp_path / "trained.curve.csv").read_text().startswith("iteration,objective")
    assert Image.open(tmp_path / "trained.curve.png").size[0] > 100
    assert params != load_params(DEFAULT_INITIAL_PARAMS) or prov["objective"] is not None


def test_bad_parameter_files_exit_2_with_one_line(tmp_path: Path):
    document = yaml.safe_load(DEFAULT_INITIAL_PARAMS.read_text())
    cases = {
        "missing": lambda d: d["params"].pop("rho7"),
        "extra": lambda d: d["params"].update(rho17=1.0),
        "text": lambda d: d["params"].update(rho3="fast"),
    }
    for name, mutate in cases.items():
        doc = yaml.safe_load(yaml.safe_dump(document))
        mutate(doc)
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump(doc))
        result = runner.invoke(app, ["eval-lowlevel", "--params", str(path), "--scenarios", "1"])
        assert result.exit_code == 2, (name, result.output)
        line = one_line_error(result)
        assert str(path) in line
        key = {"missing": "rho7", "extra": "rho17", "text": "rho3"}[name]
        assert key in line
    result = runner.invoke(app, ["check", str(tmp_path / "text.yaml")])
    assert result.exit_code == 2 and "rho3" in one_line_error(result)


def test_move_prints_outcome_and_renders_gif(tmp_path: Path):
    gif = tmp_path / "move.gif"
    result = runner.invoke(
        app,
        ["move", "--obstacle", "flat", "--foot", "rr", "--goal", "0.03", "0.0", "--params", str(DEFAULT_INITIAL_PARAMS), "--gif", str(gif)],
    )
    assert result.exit_code == 0, result.output
    assert "status reached" in result.stdout
    assert "reward" in result.stdout and "time" in result.stdout and "failure" in result.stdout
    with Image.open(gif) as image:
        assert image.n_frames > 5


def test_move_from_a_task_file_and_bad_task_names(tmp_path: Path):
    tasks = tmp_path / "tasks.yaml"
    tasks.write_text(ONE_TASK)
    ok = runner.invoke(app, ["move", "--tasks", str(tasks), "--task", "lf_flat", "--params", str(DEFAULT_INITIAL_PARAMS)])
    assert ok.exit_code == 0, ok.output
    assert "task lf_flat" in ok.stdout
    bad = runner.invoke(app, ["move", "--tasks", str(tasks), "--task", "nope"])
    assert bad.exit_code == 2 and "nope" in one_line_error(bad)
    foot = runner.invoke(app, ["move", "--obstacle", "flat", "--foot", "xx"])
    assert foot.exit_code == 2 and "--foot" in one_line_error(foot)


@pytest.mark.parametrize(
    "text, key",
    [
        (ONE_TASK.replace("foot: lf", "foot: lx"), "tasks[0].foot"),
        (ONE_TASK.replace("goal: [0.03, 0.0]", "goal: [0.03]"), "tasks[0].goal"),
        (ONE_TASK.replace("obstacle: flat", "obstacle: nosuch"), "tasks[0].obstacle"),
        (ONE_TASK.replace("lowlevel_tasks", "tasks"), "kind"),
        (ONE_TASK.replace("goal:", "gaol:"), "tasks[0].gaol"),
        # a start stance no leg can take (the LF foot 9 cm further out than nominal)
        (ONE_TASK.replace("foot: lf,", "stance: {lf: [0.0, 0.09]}, foot: lf,"), "tasks[0].stance"),
        # crawl postures: 11 joints, a knee far past its limit, a posture beside a body
        (ONE_TASK.replace("foot: lf,", f"posture: {{body: [0, 0, 0.075], rpy_deg: [0, 0, 0], joints: {[0.2] * 11}}}, foot: lf,"),
         "tasks[0].posture.joints"),
        (ONE_TASK.replace("foot: lf,", f"posture: {{body: [0, 0, 0.075], rpy_deg: [0, 0, 0], joints: {[0.2] * 11 + [3.5]}}}, foot: lf,"),
         "tasks[0].posture.joints[11]"),
        (ONE_TASK.replace("foot: lf,", f"body: {{x: 0.0}}, posture: {{body: [0, 0, 0.075], rpy_deg: [0, 0, 0], joints: {[0.2] * 12}}}, foot: lf,"),
         "tasks[0].body"),
    ],
)
def test_bad_task_files_exit_2(tmp_path: Path, text: str, key: str):
    path = tmp_path / "tasks.yaml"
    path.write_text(text)
    result = runner.invoke(app, ["eval-lowlevel", "--tasks", str(path), "--params", str(DEFAULT_INITIAL_PARAMS)])
    assert result.exit_code == 2, result.output
    line = one_line_error(result)
    assert str(path) in line and key in line
