"""label-footsteps -> fit-value -> plan -> replay end to end, on a tiny case (a few dozen moves);
a solver failure, bad input, and a real SIGTERM to a running `plan`."""

from __future__ import annotations

import json
import os
import pty
import re
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

import quadclimb.highlevel.commands as commands
from quadclimb.cli import DEFAULT_INITIAL_PARAMS, app
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.labels import load_labels
from quadclimb.highlevel.plan_io import load_plan
from quadclimb.highlevel.value import ValueFit, ValueFitError, load_value, read_value_artifact, save_value
from quadclimb.resources import data_root

runner = CliRunner()

HAND = "schema_version: 1\nkind: footstep_hand_labels\nsteps: [[0.03, 0.0], [0.05, 0.0]]\n"


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory):
    root = tmp_path_factory.mktemp("pipeline")
    hand = root / "hand.yaml"
    hand.write_text(HAND)
    labels = root / "labels.yaml"
    result = runner.invoke(
        app,
        [
            "label-footsteps",
            "--obstacle",
            "step2_6cm",
            "--hand-labels",
            str(hand),
            "--params",
            str(DEFAULT_INITIAL_PARAMS),
            "--beam-width",
            "3",
            "--workers",
            "1",
            "-o",
            str(labels),
        ],
    )
    assert result.exit_code == 0, result.output
    # What it is doing went to the (absent) progress bar, not to stdout: the result line only.
    assert result.stderr == ""
    (line,) = result.stdout.splitlines()
    assert line.startswith(f"wrote {labels}: 2 states, ")
    value = root / "value.yaml"
    fit = runner.invoke(app, ["fit-value", "--labels", str(labels), "--beta", "0.01", "--alpha", "0.001", "--out", str(value)])
    assert fit.exit_code == 0, fit.output
    return root, labels, value, fit.stdout


def test_labels_hold_two_states_and_their_alternatives(pipeline):
    _, labels, _, _ = pipeline
    data, document = load_labels(labels)
    assert len(document["states"]) == 2
    assert len(data.r_opt) == sum(len(s["suboptimal"]) for s in document["states"]) >= 40
    rules = {sub["rule"] for s in document["states"] for sub in s["suboptimal"]}
    assert {"short", "backward", "overreach", "destabilise"} <= rules
    command = document["provenance"]["command"]
    assert command.startswith("quadclimb label-footsteps --obstacle step2_6cm ")
    assert "--beam-width 3" in command and "--workers 1" in command
    assert "--params configs/params/lowlevel_initial.yaml" in command  # a shipped file, never absolute
    assert str(data_root()) not in command


def test_fit_value_reports_margins_and_writes_weights(pipeline):
    _, _, value, stdout = pipeline
    assert "margin delta" in stdout and "margin constraints holding" in stdout
    fit = load_value(value, FEATURE_NAMES)
    assert fit.method == "qp" and len(fit.theta) == len(FEATURE_NAMES)


def test_supervised_only_and_bellman_only_variants(pipeline, tmp_path: Path):
    _, labels, _, _ = pipeline
    supervised, bellman = tmp_path / "supervised.yaml", tmp_path / "bellman.yaml"
    for args, out in ((["--beta", "0"], supervised), (["--method", "bellman"], bellman)):
        result = runner.invoke(app, ["fit-value", "--labels", str(labels), *args, "--out", str(out)])
        assert result.exit_code == 0, result.output
    supervised_fit, bellman_fit = load_value(supervised, FEATURE_NAMES), load_value(bellman, FEATURE_NAMES)
    assert (supervised_fit.method, supervised_fit.beta) == ("qp", 0.0)
    assert bellman_fit.method == "bellman"
    assert not np.allclose(supervised_fit.theta, bellman_fit.theta)


def test_fit_value_records_the_shipped_labels_relative(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["fit-value", "-o", "v.yaml"])  # the shipped labels by default
    assert result.exit_code == 0, result.output
    command = read_value_artifact(tmp_path / "v.yaml", FEATURE_NAMES)[1]["command"]
    assert command.startswith("quadclimb fit-value --labels configs/labels/step2_6cm.yaml --method qp ")
    assert command.endswith(" --out v.yaml --td-episodes 20 --td-epochs 200 --td-lr 0.01 --seed 0")
    assert str(data_root()) not in command


def test_a_solver_failure_exits_1_with_one_line(pipeline, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    _, labels, _, _ = pipeline

    def fails(*args, **kwargs):
        raise ValueFitError("eq. 10 (alpha=0.001, beta=1, gamma=0.9): Clarabel failed: numerical trouble")

    monkeypatch.setattr(commands, "fit_qp", fails)
    out = tmp_path / "v.yaml"
    result = runner.invoke(app, ["fit-value", "--labels", str(labels), "--out", str(out)])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output and result.stdout == ""
    (line,) = result.stderr.splitlines()
    assert line.startswith("error: fit-value --method qp on ") and str(labels) in line
    assert line.endswith("the fit failed: eq. 10 (alpha=0.001, beta=1, gamma=0.9): Clarabel failed: numerical trouble")
    assert not out.exists()


def progress_value(path: Path) -> Path:
    """A hand-made V̂ that rewards progress only, so the tiny plan below surely takes steps."""
    theta = np.zeros(len(FEATURE_NAMES))
    theta[FEATURE_NAMES.index("cg_to_goal")] = theta[FEATURE_NAMES.index("feet_to_goal_mean")] = -50.0
    fit = ValueFit(theta, np.ones_like(theta), "qp", 0.0, 0.0, 0.9, None, None, 0, None, None, "hand-made")
    return save_value(path, fit, FEATURE_NAMES, {"command": "test: progress-only value"})


def test_plan_writes_artifacts_and_replay_runs_them(tmp_path: Path):
    value = progress_value(tmp_path / "progress.yaml")
    out, gif = tmp_path / "plan", tmp_path / "media" / "climb.gif"
    result = runner.invoke(
        app,
        [
            "plan",
            "--obstacle",
            "flat",
            "--params",
            str(DEFAULT_INITIAL_PARAMS),
            "--value",
            str(value),
            "--beam-width",
            "1",
            "--actions",
            "5",
            "--max-steps",
            "2",
            "--workers",
            "1",
            "-o",
            str(out),
            "--gif",
            str(gif),
        ],
    )
    assert result.exit_code == 1, result.output  # two footsteps cannot reach the goal: exit 1, said so
    assert result.stderr == ""  # no progress bar when stderr is not a terminal
    first, second = result.stdout.splitlines()
    assert first.startswith("did not reach the goal (max_depth): 2 footsteps") and second == f"wrote {out} and {gif}"
    plan = json.loads((out / "plan.json").read_text())
    assert plan["kind"] == "footstep_plan" and plan["success"] is False
    assert len(plan["footsteps"]) == 2 and all(f["status"] == "reached" for f in plan["footsteps"])
    assert "--params configs/params/lowlevel_initial.yaml" in plan["provenance"]["command"]
    assert (out / "trajectory.npz").exists() and (out / "summary.md").read_text().startswith("# Footstep plan")
    with Image.open(gif) as image:
        assert image.n_frames > 5
    replayed = runner.invoke(app, ["replay", str(out / "plan.json")])
    assert replayed.exit_code == 1, replayed.output  # the replay is not a climb either
    noisy = runner.invoke(app, ["replay", str(out / "plan.json"), "--noise-seed", "3"])
    assert noisy.exit_code in (0, 1) and "noise seed 3" in noisy.stdout, noisy.output
    wrong = runner.invoke(app, ["replay", str(out / "plan.json"), "--obstacle", "step4cm"])
    assert wrong.exit_code == 2 and "Traceback" not in wrong.output


def test_bad_inputs_exit_2(tmp_path: Path):
    missing = runner.invoke(app, ["fit-value", "--labels", str(tmp_path / "none.yaml")])
    assert missing.exit_code == 2 and "none.yaml" in missing.stderr
    bad_hand = tmp_path / "hand.yaml"
    bad_hand.write_text("schema_version: 1\nkind: footstep_hand_labels\nsteps: [[0.03]]\n")
    result = runner.invoke(app, ["label-footsteps", "--hand-labels", str(bad_hand), "--out", str(tmp_path / "l.yaml")])
    assert result.exit_code == 2 and "steps[0]" in result.stderr
    value = progress_value(tmp_path / "v.yaml")  # a good value file: the placement count is what is wrong
    actions = runner.invoke(app, ["plan", "--obstacle", "flat", "--actions", "7", "--value", str(value), "--out", str(tmp_path / "p")])
    assert actions.exit_code == 2, actions.output
    (line,) = actions.stderr.splitlines()
    assert "--actions" in line and "[5, 9, 15, 25]" in line and "Traceback" not in actions.output
    no_value = runner.invoke(app, ["plan", "--obstacle", "flat", "--value", str(tmp_path / "nope.yaml")])
    assert no_value.exit_code == 2 and "nope.yaml" in no_value.stderr
    assert not (tmp_path / "p").exists()


def test_td_baseline_learns_from_its_own_experience(pipeline, tmp_path: Path):
    """--method td gathers random-placement episodes on the labels' terrain and runs TD(0); the
    labelled margins are only reported, not used."""
    _, labels, _, _ = pipeline
    out = tmp_path / "td.yaml"
    result = runner.invoke(
        app, ["fit-value", "--labels", str(labels), "--method", "td", "--td-episodes", "1", "--td-epochs", "20", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    fit = load_value(out, FEATURE_NAMES)
    assert fit.method == "td" and np.all(np.isfinite(fit.theta)) and np.any(fit.theta != 0)
    assert "margin constraints holding" in result.stdout


# ---------------------------------------------------------------------------------------------
# a real SIGTERM to a running plan

ESCAPES = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]|\r")


def live_processes_in_group(pgid: int, wait_s: float = 10.0) -> list[str]:
    """Processes of the group still running (zombies awaiting their reaper excluded)."""
    deadline = time.monotonic() + wait_s
    while True:
        listing = subprocess.run(["ps", "-o", "stat=,args=", "-g", str(pgid)], capture_output=True, text=True).stdout
        live = [line for line in listing.splitlines() if line.strip() and not line.strip().startswith("Z")]
        if not live or time.monotonic() > deadline:
            return live
        time.sleep(0.2)


def test_sigterm_during_plan_keeps_the_best_partial_plan(tmp_path: Path):
    """`plan` on two workers, its progress bar on a pseudo-terminal: SIGTERM once a depth is done
    stops the workers, writes the best plan so far (not a success, stop_reason interrupted),
    says so in one line and exits 130."""
    value = progress_value(tmp_path / "progress.yaml")
    out = tmp_path / "plan"
    args = [
        sys.executable,
        "-m",
        "quadclimb.cli",
        "plan",
        "--obstacle",
        "flat",
        "--params",
        str(DEFAULT_INITIAL_PARAMS),
        "--value",
        str(value),
        "--beam-width",
        "1",
        "--actions",
        "5",
        "--max-steps",
        "30",
        "--workers",
        "2",
        "--out",
        str(out),
    ]
    master, slave = pty.openpty()
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=slave, start_new_session=True)
    os.close(slave)
    shown, signalled = "", False
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        if not signalled and re.search(r"depth\D*[1-9]\d*/30", ESCAPES.sub("", shown)):  # a depth is done
            assert proc.poll() is None, "the plan finished before it could be interrupted"
            proc.send_signal(signal.SIGTERM)
            signalled = True
        if select.select([master], [], [], 0.2)[0]:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the terminal closed: the process has exited
                chunk = b""
            if not chunk:
                break
            shown += chunk.decode(errors="replace")
        elif proc.poll() is not None:
            break
    os.close(master)
    stdout = proc.communicate(timeout=60)[0]
    assert signalled, ESCAPES.sub("", shown)[-2000:]
    assert proc.returncode == 130, ESCAPES.sub("", shown)[-2000:]
    assert stdout == b""  # results only on stdout, and there is none
    text = ESCAPES.sub("", shown)
    assert "Traceback" not in text
    (line,) = [line for line in text.splitlines() if "interrupted" in line]
    assert line.startswith(f"interrupted: wrote the best plan so far to {out / 'plan.json'} ")
    assert not live_processes_in_group(proc.pid)  # the workers went with it
    plan = load_plan(out / "plan.json")  # a complete, valid plan directory
    assert plan.document["success"] is False and plan.document["totals"]["stop_reason"] == "interrupted"
    assert 1 <= len(plan.document["footsteps"]) < 30
    assert all(f["status"] == "reached" for f in plan.document["footsteps"])


EDGE_STEP = """name: edge_step
description: A 3 cm step whose face lies where the front feet's third placement lands.
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.30}
friction: 1.0
boxes:
  - {name: step, center: [0.255, 0.0, 0.015], size: [0.30, 0.80, 0.03], yaw_deg: 0.0}
"""


def test_plan_screens_placements_and_no_screen_simulates_them(tmp_path: Path):
    """The left front foot's placements at dx = -1, 1, 3, 5, 7 cm from x = 0.075 m: the 3 cm one
    lands on the rim at x = 0.105 m and is screened out `on_edge`; --no-screen simulates it."""
    obstacle = tmp_path / "edge_step.yaml"
    obstacle.write_text(EDGE_STEP)
    value = progress_value(tmp_path / "progress.yaml")
    plans = {}
    for flag in ([], ["--no-screen"]):
        out = tmp_path / ("exhaustive" if flag else "screened")
        args = ["plan", "--obstacle", str(obstacle), "--params", str(DEFAULT_INITIAL_PARAMS), "--value", str(value),
                "--beam-width", "1", "--actions", "5", "--max-steps", "1", "--workers", "1", "-o", str(out), *flag]
        result = runner.invoke(app, args)
        assert result.exit_code == 1, result.output  # one footstep does not climb
        plans[out.name] = json.loads((out / "plan.json").read_text())["totals"]
    screened, exhaustive = plans["screened"], plans["exhaustive"]
    assert screened["planner"] == "screened" and exhaustive["planner"] == "exhaustive"
    assert screened["placements_screened"] == {"on_edge": 1} and exhaustive["placements_screened"] == {}
    assert screened["moves_simulated"] == 4 and exhaustive["moves_simulated"] == 5
    assert sum(screened["move_outcomes"].values()) == 4 and sum(exhaustive["move_outcomes"].values()) == 5
    assert screened["placements_skipped"] == exhaustive["placements_skipped"] == 0
    # both share a centering phase among the placements they simulate; one fewer continuation
    assert 0 < screened["moves_simulated_s"] < exhaustive["moves_simulated_s"]


def test_plan_searches_with_the_values_own_gamma(tmp_path: Path):
    theta = np.zeros(len(FEATURE_NAMES))
    theta[FEATURE_NAMES.index("cg_to_goal")] = -50.0
    fit = ValueFit(theta, np.ones_like(theta), "qp", 0.0, 0.0, 0.95, None, None, 0, None, None, "hand-made")
    value = save_value(tmp_path / "v95.yaml", fit, FEATURE_NAMES, {"command": "test: gamma 0.95"})
    base = ["plan", "--obstacle", "flat", "--params", str(DEFAULT_INITIAL_PARAMS), "--value", str(value), "--beam-width", "1",
            "--actions", "5", "--max-steps", "1", "--workers", "1"]
    result = runner.invoke(app, [*base, "-o", str(tmp_path / "p")])
    assert result.exit_code == 1, result.output  # one footstep does not reach the goal
    assert json.loads((tmp_path / "p" / "plan.json").read_text())["settings"]["gamma"] == 0.95
    agreeing = runner.invoke(app, [*base, "--gamma", "0.95", "-o", str(tmp_path / "q")])
    assert agreeing.exit_code == 1, agreeing.output
    refused = runner.invoke(app, [*base, "--gamma", "0.9", "-o", str(tmp_path / "r")])
    assert refused.exit_code == 2 and "--gamma" in refused.output and "0.95" in refused.output
    assert len(refused.output.strip().splitlines()) == 1 and not (tmp_path / "r").exists()
    robust = runner.invoke(app, [*base, "--clearance", "0.005", "--edge-clearance", "0.012", "-o", str(tmp_path / "s")])
    assert robust.exit_code == 1, robust.output
    recorded = json.loads((tmp_path / "s" / "plan.json").read_text())["settings"]
    assert recorded["clearance_m"] == 0.005 and recorded["lookahead"]["edge_clearance"] == 0.012
    assert recorded["slip_tolerance_m"] == 0.010  # the default
    slipless = runner.invoke(app, [*base, "--slip-tolerance", "0.006", "-o", str(tmp_path / "s6")])
    assert slipless.exit_code == 1, slipless.output
    # One footstep never reaches the goal, so the search ran again at the default tolerance, and says so.
    document = json.loads((tmp_path / "s6" / "plan.json").read_text())
    assert document["settings"]["slip_tolerance_m"] == 0.010 and document["totals"]["slip_fallback_from"] == 0.006
    screenless = runner.invoke(app, [*base, "--no-screen", "--edge-clearance", "0.012", "-o", str(tmp_path / "t")])
    assert screenless.exit_code == 2 and "--edge-clearance" in screenless.stderr and not (tmp_path / "t").exists()
    checked = runner.invoke(app, [*base, "--perturbed-worlds", "2", "--perturbed-noise", "hard", "-o", str(tmp_path / "u")])
    assert checked.exit_code == 1, checked.output
    document = json.loads((tmp_path / "u" / "plan.json").read_text())
    # One footstep never reaches the goal, so the search ran again without the perturbed worlds:
    # the plan's settings are that search's, its totals say what was asked.
    assert document["settings"]["perturbed_worlds"] == 0 and document["settings"]["perturbed_noise"] == "hard"
    assert document["totals"]["perturbed_fallback_from"] == 2
    assert document["totals"]["perturbed_moves"] > 0  # the reached moves of the first search ran again in the copies
    unknown = runner.invoke(app, [*base, "--perturbed-worlds", "2", "--perturbed-noise", "nosuch", "-o", str(tmp_path / "v")])
    assert unknown.exit_code == 2 and "nosuch" in unknown.stderr and not (tmp_path / "v").exists()
    assert len(unknown.stderr.strip().splitlines()) == 1
