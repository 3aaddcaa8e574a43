"""Tasks that start from a crawl's own posture (scripts/make_crawl_tasks.py)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import yaml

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


def test_committed_crawl_tasks_are_what_the_script_makes_from_their_sources():
    made = load_script().crawl_tasks(ROOT / "results" / "crawl_sources" / "irregular_6_3_handset", "irregular_6_3")
    committed = yaml.safe_load((ROOT / "configs" / "lowlevel" / "heldout_crawl.yaml").read_text())["tasks"]
    assert made == committed


def test_crawl_tasks_follow_the_plan_and_start_where_it_was(tmp_path: Path):
    # crawl_tasks re-runs every footstep and stops if one ends otherwise than the plan says.
    tasks = load_script().crawl_tasks(PLAN, "step4cm")
    plan = json.loads((PLAN / "plan.json").read_text())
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
    assert sum(t.posture is not None for t in train) >= 16
    assert len(crawl) >= 16 and all(t.posture is not None for t in crawl)
