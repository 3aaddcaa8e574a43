"""Tasks that start from a crawl's own posture (scripts/make_crawl_tasks.py)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from quadclimb.artifacts import other_blas_kernels
from quadclimb.kinematics import get_kinematics
from quadclimb.lowlevel.rollout import WorldPool
from quadclimb.lowlevel.tasks import load_tasks, task_start_feet
from quadclimb.scenarios import make_scenarios

ROOT = Path(__file__).resolve().parents[1]
PLAN = ROOT / "results" / "crawl_sources" / "step4cm"


def load_script():
    spec = importlib.util.spec_from_file_location("make_crawl_tasks", ROOT / "scripts" / "make_crawl_tasks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TRAINING_OBSTACLES = {"flat", "step2_6cm"}  # DESIGN.md "Training and test obstacles"


def test_committed_crawl_tasks_are_what_the_script_makes_from_their_sources():
    script, sources = load_script(), ROOT / "results" / "crawl_sources"
    lowlevel = ROOT / "configs" / "lowlevel"
    for source in ("step2_6cm_handset", "irregular_6_3_handset"):  # the script re-runs their footsteps
        if why := other_blas_kernels(json.loads((sources / source / "plan.json").read_text())["provenance"]):
            pytest.skip(why)
    training = [t for t in yaml.safe_load((lowlevel / "tasks.yaml").read_text())["tasks"] if t["name"].startswith("crawl_")]
    assert training == script.crawl_tasks(sources / "step2_6cm_handset", "step2_6cm")
    heldout = yaml.safe_load((lowlevel / "heldout_crawl.yaml").read_text())["tasks"]
    made = script.crawl_tasks(sources / "irregular_6_3_handset", "irregular_6_3")
    assert heldout[: len(made)] == made


def test_training_sees_only_flat_and_the_2_6cm_step():
    # Every learned artifact is made from flat and step2_6cm only; every other obstacle is a test
    # obstacle (held-out sets may use it, training never).
    lowlevel = ROOT / "configs" / "lowlevel"
    assert {t.obstacle.stem for t in load_tasks(lowlevel / "tasks.yaml")} <= TRAINING_OBSTACLES
    # crawl starts are named crawl_<source plan directory>_<footstep>
    crawl_sources = {t["name"][len("crawl_"):].rsplit("_", 1)[0]
                     for t in yaml.safe_load((lowlevel / "tasks.yaml").read_text())["tasks"] if t["name"].startswith("crawl_")}
    assert crawl_sources
    for source in crawl_sources:
        plan = json.loads((ROOT / "results" / "crawl_sources" / source / "plan.json").read_text())
        assert plan["obstacle"]["name"] in TRAINING_OBSTACLES
    labels = yaml.safe_load((ROOT / "configs" / "labels" / "step2_6cm.yaml").read_text())
    assert Path(labels["provenance"]["configs"]["obstacle"]["path"]).stem in TRAINING_OBSTACLES
    heldout = load_tasks(lowlevel / "heldout.yaml") + load_tasks(lowlevel / "heldout_crawl.yaml")
    assert {"step4cm", "step6cm", "irregular_6_3", "angled_step4cm_20deg", "four_heights"} <= {t.obstacle.stem for t in heldout}


def test_crawl_tasks_follow_the_plan_and_start_where_it_was(tmp_path: Path):
    # crawl_tasks re-runs every footstep and stops if one ends otherwise than the plan says.
    plan = json.loads((PLAN / "plan.json").read_text())
    if why := other_blas_kernels(plan["provenance"]):
        pytest.skip(why)
    tasks = load_script().crawl_tasks(PLAN, "step4cm")
    assert len(tasks) == len(plan["footsteps"])
    assert [t["foot"] for t in tasks] == [s["foot"] for s in plan["footsteps"]]
    path = tmp_path / "crawl.yaml"
    path.write_text(yaml.safe_dump({"schema_version": 1, "kind": "lowlevel_tasks", "tasks": tasks}))
    loaded = load_tasks(path)
    pool = WorldPool()
    try:
        noise_free = make_scenarios(0, 1)[0]
        for task, step in zip(loaded[::5], plan["footsteps"][::5]):
            world = pool.start(task, noise_free)
            feet = task_start_feet(task, world.terrain, world.robot)
            # The goal is the plan's placement, relative to where the foot starts.
            assert np.allclose(feet[task.foot, :2] + task.goal_offset, step["target"][:2], atol=2e-6)
            # After settling from the posture (zero velocities, the crawl's servo targets), the
            # robot is still where the crawl had it.
            omega = world.omega()
            assert np.linalg.norm(omega[:3] - task.posture[:3]) < 2e-3
            assert np.abs(get_kinematics(world.robot).foot_positions(omega) - feet).max() < 3e-3
    finally:
        pool.close()


def test_shipped_task_files_are_disjoint_and_include_crawl_starts():
    lowlevel = ROOT / "configs" / "lowlevel"
    train = load_tasks(lowlevel / "tasks.yaml")
    heldout = load_tasks(lowlevel / "heldout.yaml")
    crawl = load_tasks(lowlevel / "heldout_crawl.yaml")
    names = [{t.name for t in tasks} for tasks in (train, heldout, crawl)]
    assert not names[0] & names[1] and not names[0] & names[2] and not names[1] & names[2]
    assert len(heldout) >= 24
    assert sum(t.posture is not None for t in train) >= 12
    assert len(crawl) >= 80 and all(t.posture is not None for t in crawl)
