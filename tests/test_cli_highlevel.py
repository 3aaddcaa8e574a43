"""label-footsteps -> fit-value -> plan -> replay end to end, on a tiny case (a few dozen moves)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from quadclimb.cli import DEFAULT_INITIAL_PARAMS, app
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.labels import load_labels
from quadclimb.highlevel.value import ValueFit, load_value, save_value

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
        ["label-footsteps", "--obstacle", "step2_6cm", "--hand-labels", str(hand), "--params", str(DEFAULT_INITIAL_PARAMS), "--out", str(labels)],
    )
    assert result.exit_code == 0, result.output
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
    assert "label-footsteps" in document["provenance"]["command"]


def test_fit_value_reports_margins_and_writes_weights(pipeline):
    _, _, value, stdout = pipeline
    assert "margin delta" in stdout and "margin constraints holding" in stdout
    fit = load_value(value, FEATURE_NAMES)
    assert fit.method == "qp" and len(fit.theta) == len(FEATURE_NAMES)


def test_supervised_only_and_bellman_only_variants(pipeline, tmp_path: Path):
    _, labels, _, _ = pipeline
    for args in (["--beta", "0"], ["--method", "bellman"]):
        out = tmp_path / f"v{len(args)}.yaml"
        result = runner.invoke(app, ["fit-value", "--labels", str(labels), *args, "--out", str(out)])
        assert result.exit_code == 0, result.output
    assert load_value(tmp_path / "v2.yaml", FEATURE_NAMES).method in {"qp", "bellman"}


def progress_value(path: Path) -> Path:
    """A hand-made V̂ that rewards progress only, so the tiny plan below surely takes steps."""
    theta = np.zeros(len(FEATURE_NAMES))
    theta[FEATURE_NAMES.index("cg_to_goal")] = theta[FEATURE_NAMES.index("feet_to_goal_mean")] = -50.0
    fit = ValueFit(theta, np.ones_like(theta), "qp", 0.0, 0.0, 0.9, None, None, 0, None, None, "hand-made")
    return save_value(path, fit, FEATURE_NAMES, {"command": "test: progress-only value"})


def test_plan_writes_artifacts_and_replay_runs_them(tmp_path: Path):
    value = progress_value(tmp_path / "progress.yaml")
    out = tmp_path / "plan"
    result = runner.invoke(
        app,
        ["plan", "--obstacle", "flat", "--params", str(DEFAULT_INITIAL_PARAMS), "--value", str(value),
         "--beam-width", "1", "--actions", "5", "--max-steps", "2", "--workers", "1", "--out", str(out)],
    )
    assert result.exit_code == 1, result.output  # two footsteps cannot reach the goal: exit 1, said so
    assert "did not reach the goal" in result.stdout
    plan = json.loads((out / "plan.json").read_text())
    assert plan["kind"] == "footstep_plan" and plan["success"] is False
    assert len(plan["footsteps"]) == 2 and all(f["status"] == "reached" for f in plan["footsteps"])
    assert (out / "trajectory.npz").exists() and (out / "summary.md").read_text().startswith("# Footstep plan")
    replayed = runner.invoke(app, ["replay", str(out / "plan.json")])
    assert replayed.exit_code == 1, replayed.output  # the replay is not a climb either
    wrong = runner.invoke(app, ["replay", str(out / "plan.json"), "--obstacle", "step4cm"])
    assert wrong.exit_code == 2 and "Traceback" not in wrong.output


def test_bad_inputs_exit_2(tmp_path: Path):
    missing = runner.invoke(app, ["fit-value", "--labels", str(tmp_path / "none.yaml")])
    assert missing.exit_code == 2 and "none.yaml" in missing.stderr
    bad_hand = tmp_path / "hand.yaml"
    bad_hand.write_text("schema_version: 1\nkind: footstep_hand_labels\nsteps: [[0.03]]\n")
    result = runner.invoke(app, ["label-footsteps", "--hand-labels", str(bad_hand), "--out", str(tmp_path / "l.yaml")])
    assert result.exit_code == 2 and "steps[0]" in result.stderr
    actions = runner.invoke(app, ["plan", "--obstacle", "flat", "--actions", "7", "--value", str(tmp_path / "v.yaml")])
    assert actions.exit_code == 2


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
