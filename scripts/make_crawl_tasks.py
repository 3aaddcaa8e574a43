"""Turn the footsteps of saved plans into single-foot tasks that start from the crawl's own posture.

Policy search on moves from nominal stances made single moves better but crawls worse (README,
"Low-level controller"): the postures a crawl passes through — body raised over a step, pitched,
feet at different heights — are not nominal stances. This re-runs each plan's footsteps in the
footstep MDP with the plan's own controller parameters (deterministic, so the states are the
planner's), and writes one task per footstep: the posture before the move, the foot the plan moved
and the placement it chose.

    python scripts/make_crawl_tasks.py results/crawl_sources/step4cm results/crawl_sources/step4cm_handset \
        --out crawl.yaml

The output is a task file (quadclimb/lowlevel/tasks.py); its tasks can be pasted into tasks.yaml
or heldout.yaml.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import yaml

from quadclimb.config import load_terrain
from quadclimb.highlevel.mdp import FootstepMDP, PlannerSettings
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.resources import data_root
from quadclimb.robot import LEG_NAMES


def crawl_tasks(plan_dir: Path, obstacle_ref: str) -> list[dict]:
    plan = json.loads((plan_dir / "plan.json").read_text())
    params = ControllerParams.from_record(plan["params"], plan_dir / "plan.json")
    # Plans record shipped obstacles relative to the data root (resources.repo_relative); joining
    # leaves an absolute path as it is.
    terrain = load_terrain(data_root() / plan["obstacle"]["path"])
    # The plan's own settings (older plans load as the exhaustive planner), so the states are the
    # planner's whatever the defaults are today.
    mdp = FootstepMDP(terrain, params, PlannerSettings.from_dict(plan["settings"]))
    tasks = []
    try:
        state = mdp.root()
        for k, step in enumerate(plan["footsteps"]):
            action = mdp.actions(state)[step["action_index"]]
            if not np.allclose(action.target, step["target"], atol=1e-9):
                raise SystemExit(f"{plan_dir}: footstep {k} target {action.target} differs from the plan's {step['target']}")
            start_foot = state.feet[action.foot]
            omega = state.omega
            tasks.append({
                "name": f"crawl_{plan_dir.name}_{k:02d}",
                "obstacle": obstacle_ref,
                "posture": {
                    "body": [round(float(v), 6) for v in omega[:3]],
                    "rpy_deg": [round(math.degrees(float(v)), 4) for v in omega[3:6]],
                    "joints": [round(float(v), 6) for v in omega[6:]],
                    "targets": [round(float(v), 6) for v in state.compact.targets],
                },
                "foot": LEG_NAMES[action.foot],
                "goal": [round(float(action.target[0] - start_foot[0]), 6),
                         round(float(action.target[1] - start_foot[1]), 6)],
            })
            transition = mdp.step(state, action)
            if transition.info["record"].status != step["status"]:
                raise SystemExit(f"{plan_dir}: footstep {k} ended {transition.info['record'].status}, "
                                 f"the plan says {step['status']}")
            state = transition.state
    finally:
        mdp.close()
    return tasks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plans", nargs="+", type=Path, help="plan directories (with plan.json)")
    parser.add_argument("--out", type=Path, required=True, help="task file to write")
    args = parser.parse_args()
    tasks = []
    for plan_dir in args.plans:
        name = json.loads((plan_dir / "plan.json").read_text())["obstacle"]["name"]
        tasks += crawl_tasks(plan_dir, name)
    document = {"schema_version": 1, "kind": "lowlevel_tasks",
                "description": "crawl starts from " + ", ".join(str(p) for p in args.plans), "tasks": tasks}
    args.out.write_text(yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=200))
    print(f"{len(tasks)} tasks -> {args.out}")


if __name__ == "__main__":
    main()
