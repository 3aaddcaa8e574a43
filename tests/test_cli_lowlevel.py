"""The low-level commands end to end: train-lowlevel, eval-lowlevel, move, and their bad input;
progress bars on a terminal's stderr only."""

from __future__ import annotations

import csv
import os
import pty
import re
import select
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image
from typer.testing import CliRunner

import quadclimb.cli as cli
from quadclimb.cli import DEFAULT_INITIAL_PARAMS, app
from quadclimb.lowlevel.params import PARAM_NAMES, load_params, read_params_artifact
from quadclimb.parallel import SerialExecutor
from quadclimb.resources import data_root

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


# A move the controller cannot make: the foot 15 cm ahead (a support foot slips).
FAR_TASK = "  - {name: lf_far, obstacle: flat, foot: lf, goal: [0.15, 0.0]}\n"


def test_train_lowlevel_writes_parameters_curve_and_provenance(tmp_path: Path):
    tasks = tmp_path / "tasks.yaml"
    tasks.write_text(ONE_TASK)
    out = tmp_path / "trained.yaml"
    args = [
        "train-lowlevel",
        "--tasks",
        str(tasks),
        "--scenarios",
        "1",
        "--iterations",
        "1",
        "--coords",
        "1",
        "--seed",
        "4",
        "-o",
        str(out),
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert result.stderr == ""  # no progress bar: stderr is not a terminal
    params, prov = read_params_artifact(out)
    assert prov["seed"] == 4 and prov["iterations"] == 1 and prov["scenarios"] == 1
    assert set(prov["configs"]) == {"tasks", "initial_params"}
    # every option spelled out, the shipped default repository-relative, --workers the core count
    command = prov["command"]
    assert command.startswith("quadclimb train-lowlevel --tasks ")
    assert "--initial configs/params/lowlevel_initial.yaml" in command and f"--workers {os.cpu_count()}" in command
    assert str(data_root()) not in command
    assert Image.open(tmp_path / "trained.curve.png").size[0] > 100
    with (tmp_path / "trained.curve.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [int(r["iteration"]) for r in rows] == [0, 1]
    assert prov["objective"] == pytest.approx(float(rows[1]["objective"]))
    assert float(rows[1]["objective"]) >= float(rows[0]["objective"])  # hill climbing never goes down
    # The written parameters are the initial ones with exactly the accepted step applied, if any.
    initial = load_params(DEFAULT_INITIAL_PARAMS)
    changed = {n for n in PARAM_NAMES if not np.isclose(getattr(params, n), getattr(initial, n), rtol=1e-9, atol=0.0)}
    accepted = rows[1]["accepted"]  # e.g. "rho3+", or empty when no candidate beat the start
    if accepted:
        name = accepted[:-1]
        assert changed == {name}
        assert (getattr(params, name) > getattr(initial, name)) == accepted.endswith("+")
        assert float(rows[1]["objective"]) > float(rows[0]["objective"])
    else:
        assert changed == set()
        assert float(rows[1]["objective"]) == float(rows[0]["objective"])


def eval_args(tasks: Path, *extra: str) -> list[str]:
    return ["eval-lowlevel", "--tasks", str(tasks), "--params", str(DEFAULT_INITIAL_PARAMS), "--scenarios", "1", *extra]


def test_eval_lowlevel_exits_1_below_min_success(tmp_path: Path):
    tasks = tmp_path / "tasks.yaml"
    tasks.write_text(ONE_TASK + FAR_TASK)  # one move reached, one failed: 50%
    at = runner.invoke(app, eval_args(tasks, "--workers", "1", "--min-success", "0.5"))
    assert at.exit_code == 0, at.output
    assert "reached 50.0%" in at.stdout and "failed: lf_far" in at.stdout
    assert at.stderr == ""
    below = runner.invoke(app, eval_args(tasks, "--workers", "1", "--min-success", "0.6"))
    assert below.exit_code == 1, below.output
    assert "below --min-success: reached 50.0% < 60.0%" in below.stdout
    assert runner.invoke(app, eval_args(tasks, "--workers", "1")).exit_code == 0  # no threshold by default
    assert runner.invoke(app, eval_args(tasks, "--min-success", "1.5")).exit_code == 2  # a fraction


def test_workers_default_is_the_core_count(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    tasks = tmp_path / "tasks.yaml"
    tasks.write_text(ONE_TASK)
    asked: list[int] = []

    def serial(workers: int) -> SerialExecutor:
        asked.append(workers)
        return SerialExecutor()

    monkeypatch.setattr(cli, "make_executor", serial)
    result = runner.invoke(app, eval_args(tasks))
    assert result.exit_code == 0, result.output
    assert asked == [os.cpu_count()]


ESCAPES = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]|\r")


def run_on_terminal(args: list[str], timeout: float = 180.0) -> tuple[int, str, str]:
    """Run `python -m quadclimb.cli ARGS` with stderr on a pseudo-terminal and stdout on a pipe:
    (exit code, stdout, what the terminal showed without its escape codes)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "quadclimb.cli", *args], stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    shown = b""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if select.select([master], [], [], 0.2)[0]:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the terminal closed: the process has exited
                chunk = b""
            if not chunk:
                break
            shown += chunk
        elif proc.poll() is not None:
            break
    os.close(master)
    stdout = proc.communicate(timeout=30)[0]
    return proc.returncode, stdout.decode(), ESCAPES.sub("", shown.decode(errors="replace"))


def test_progress_bar_goes_to_a_terminal_on_stderr_and_stdout_stays_clean(tmp_path: Path):
    tasks = tmp_path / "tasks.yaml"
    tasks.write_text(ONE_TASK)
    args = eval_args(tasks, "--scenarios", "2", "--workers", "1")
    piped = runner.invoke(app, args)
    assert piped.exit_code == 0 and piped.stderr == ""  # not a terminal: no bar at all
    code, stdout, terminal = run_on_terminal(args)
    assert code == 0, terminal
    assert stdout == piped.stdout  # the same result lines, nothing else
    assert "rollouts" in terminal and "2/2" in terminal
    code, stdout, terminal = run_on_terminal([*args, "--quiet"])
    assert code == 0 and stdout == piped.stdout and terminal.strip() == ""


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


def test_scenario_noise_is_recorded_by_train_and_named_by_eval_and_a_bad_level_exits_2(tmp_path: Path):
    tasks = tmp_path / "tasks.yaml"
    tasks.write_text(ONE_TASK)
    out = tmp_path / "trained.yaml"
    args = ["train-lowlevel", "--tasks", str(tasks), "--scenarios", "2", "--iterations", "0", "--workers", "1"]
    result = runner.invoke(app, [*args, "--scenario-noise", "hard", "-o", str(out)])
    assert result.exit_code == 0, result.output
    _, prov = read_params_artifact(out)
    assert prov["configs"]["scenario_noise"]["path"] == "configs/noise/hard.yaml"
    assert "--scenario-noise hard" in prov["command"]
    evaluated = runner.invoke(app, eval_args(tasks, "--workers", "1", "--scenarios", "2", "--scenario-noise", "mild"))
    assert evaluated.exit_code == 0, evaluated.output
    assert "in the worlds of noise level mild" in evaluated.stdout
    for command in (args + ["-o", str(tmp_path / "bad.yaml")], eval_args(tasks, "--workers", "1")):
        bad = runner.invoke(app, [*command, "--scenario-noise", "stormy"])
        assert bad.exit_code == 2, bad.output
        assert "stormy" in one_line_error(bad)
    assert not (tmp_path / "bad.yaml").exists()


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
        (
            ONE_TASK.replace("foot: lf,", f"posture: {{body: [0, 0, 0.075], rpy_deg: [0, 0, 0], joints: {[0.2] * 11}}}, foot: lf,"),
            "tasks[0].posture.joints",
        ),
        (
            ONE_TASK.replace("foot: lf,", f"posture: {{body: [0, 0, 0.075], rpy_deg: [0, 0, 0], joints: {[0.2] * 11 + [3.5]}}}, foot: lf,"),
            "tasks[0].posture.joints[11]",
        ),
        (
            ONE_TASK.replace(
                "foot: lf,", f"body: {{x: 0.0}}, posture: {{body: [0, 0, 0.075], rpy_deg: [0, 0, 0], joints: {[0.2] * 12}}}, foot: lf,"
            ),
            "tasks[0].body",
        ),
    ],
)
def test_bad_task_files_exit_2(tmp_path: Path, text: str, key: str):
    path = tmp_path / "tasks.yaml"
    path.write_text(text)
    result = runner.invoke(app, ["eval-lowlevel", "--tasks", str(path), "--params", str(DEFAULT_INITIAL_PARAMS)])
    assert result.exit_code == 2, result.output
    line = one_line_error(result)
    assert str(path) in line and key in line
