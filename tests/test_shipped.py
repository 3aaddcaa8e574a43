"""The learned artifacts under configs/ (and the committed plans) load and still do their job
on a small case. Regenerating them is `make artifacts`, not a test."""

from __future__ import annotations

import numpy as np
import pytest

from quadclimb.artifacts import read_artifact
from quadclimb.config import resolve_obstacle
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.labels import load_labels
from quadclimb.highlevel.plan_io import check_terrain, load_plan
from quadclimb.highlevel.replay import replay
from quadclimb.highlevel.value import load_value, margins_for
from quadclimb.lowlevel.params import read_params_artifact
from quadclimb.lowlevel.rollout import WorldPool, run_task_move
from quadclimb.lowlevel.tasks import FootTask
from quadclimb.robot import PACKAGE_ROOT
from quadclimb.scenarios import make_scenarios

CONFIGS = PACKAGE_ROOT / "configs"


@pytest.mark.parametrize("name", ["lowlevel", "lowlevel_hard"])
def test_shipped_lowlevel_parameters_load_with_their_recipe_and_step_up(name: str):
    params, prov = read_params_artifact(CONFIGS / "params" / f"{name}.yaml")
    assert prov["command"].startswith("quadclimb train-lowlevel")
    assert prov["seed"] == 0 and prov["scenarios"] >= 3
    assert params.pitch_weight > 0  # trained with DESIGN.md's named pitch term
    task = FootTask("lf_up_4", resolve_obstacle("step4cm"), 0, (-0.005, 0.0), 0.0, np.zeros((4, 2)), (0.06, 0.0))
    pool = WorldPool()
    try:
        outcome = run_task_move(pool, task, params, make_scenarios(0, 1)[0])
    finally:
        pool.close()
    assert outcome.reached, outcome.status
    assert outcome.max_support_drift < 0.01


def test_shipped_labels_and_value_rank_the_demonstration_first():
    data, document = load_labels(CONFIGS / "labels" / "step2_6cm.yaml")
    assert len(document["states"]) >= 10 and len(data.r_opt) >= 200
    assert "label-footsteps" in document["provenance"]["command"]
    fit = load_value(CONFIGS / "params" / "value.yaml", FEATURE_NAMES)
    assert fit.method == "qp"
    margins = margins_for(fit.theta, data, fit.gamma)
    # eq. 8 holds for most tuples, and for as many as the fit recorded when it was made (576 of
    # 664: a linear V̂ cannot separate them all).
    document_value = read_artifact(CONFIGS / "params" / "value.yaml", "value_weights")
    assert np.count_nonzero(margins > 0) == document_value["diagnostics"]["n_satisfied"]
    assert np.mean(margins > 0) > 0.8


@pytest.mark.parametrize("plan_dir", ["step4cm", "irregular_6_3", "angled_step4cm_20deg", "step6cm", "four_heights_w2"])
def test_committed_plan_replays_open_loop_to_what_the_planner_found(plan_dir):
    # With artifacts made from flat and the 2.6 cm step only, the paper's headline cases climb at
    # width 10 and the +20 deg and 6 cm steps at the fallback width 30; the four heights at
    # width 2 does not (README), and its partial plan replays to that failure.
    plan = load_plan(PACKAGE_ROOT / "results" / "plans" / plan_dir / "plan.json")
    cfg = check_terrain(plan)
    result = replay(plan, cfg)
    assert result.success == plan.document["success"], result
    if plan_dir != "four_heights_w2":
        assert result.success, result


def test_shipped_artifacts_were_made_from_the_configs_shipped_beside_them():
    """Each artifact's provenance hashes match today's files: change a config, regenerate."""
    from quadclimb.artifacts import config_mismatches, read_artifact

    params = CONFIGS / "params" / "lowlevel.yaml"
    labels = CONFIGS / "labels" / "step2_6cm.yaml"
    checks = {
        (params, "lowlevel_params"): {"tasks": CONFIGS / "lowlevel" / "tasks.yaml", "initial_params": CONFIGS / "params" / "lowlevel_initial.yaml"},
        (labels, "footstep_labels"): {"obstacle": CONFIGS / "obstacles" / "step2_6cm.yaml", "params": params},
        (CONFIGS / "params" / "value.yaml", "value_weights"): {"labels": labels},
        # Trained from the shipped controller in the worlds of the hard noise level (not the default).
        (CONFIGS / "params" / "lowlevel_hard.yaml", "lowlevel_params"): {
            "tasks": CONFIGS / "lowlevel" / "tasks.yaml", "initial_params": params, "scenario_noise": CONFIGS / "noise" / "hard.yaml"},
    }
    for (path, kind), configs in checks.items():
        assert config_mismatches(read_artifact(path, kind), configs) == [], path
