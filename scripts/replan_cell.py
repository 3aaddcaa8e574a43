"""Plan a committed suite cell again with today's planner and say whether it is the same plan, and
what the search cost against the committed one.

    .venv/bin/python scripts/replan_cell.py --cell results/robustness/cells/irregular_6_3__robust10 [--workers 2] [--out DIR]

The cell's own inputs are used: its terrain (`results/<suite>/terrains/`), the planner settings
and beam widths its method asked for (`cell.json` `inputs`), the controller parameters recorded
in its plan, and the shipped value (whose sha256 must be the cell's). The new plan goes to DIR
(default `runs/replan-<cell>/`). Printed: whether the footsteps and the trajectory are the
committed ones to the bit, and for both plans the planning wall time, moves simulated, seconds
simulated, runs in perturbed worlds and the moves a later search took over or never judged in
them (`docs/plan_format.md`). Wall times are this machine's; the rest is deterministic.
Exit 0 when the plan is the committed one, 1 when not.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from quadclimb.artifacts import provenance, sha256_file
from quadclimb.config import load_terrain
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.mdp import PlannerSettings
from quadclimb.highlevel.plan_io import write_plan
from quadclimb.highlevel.planner import plan_footsteps
from quadclimb.highlevel.value import load_value
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.parallel import make_executor
from quadclimb.resources import configs_dir
from quadclimb.sim import SimSettings

COUNTS = ("planning_wall_s", "moves_simulated", "moves_simulated_s", "perturbed_moves", "moves_carried", "perturbed_unjudged")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cell", type=Path, required=True, help="results/<suite>/cells/<obstacle>__<method>")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)

    cell = json.loads((args.cell / "cell.json").read_text())
    committed = json.loads((args.cell / "plan.json").read_text())
    inputs, method = cell["inputs"], cell["inputs"]["method"]
    if method["planner"] != "beam":
        parser.error(f"{args.cell}: only beam cells are replanned here, not {method['planner']!r}")
    terrain = load_terrain(args.cell.parent.parent / "terrains" / f"{cell['obstacle']}.yaml")
    value_path = configs_dir() / "params" / "value.yaml"
    fit = load_value(value_path, FEATURE_NAMES)
    if inputs.get("value_sha256") != sha256_file(value_path):
        parser.error(f"{args.cell}: the cell was planned with another value than {value_path}")
    params = ControllerParams.from_record(committed["params"], args.cell / "plan.json")
    settings = replace(PlannerSettings.from_dict(inputs["planner_settings"]), gamma=fit.gamma)
    with make_executor(args.workers) as executor:
        result = plan_footsteps(terrain, params, fit.value, executor, width=method["width"], settings=settings,
                                fallback_width=method.get("fallback_width"))
    out = args.out or Path("runs") / f"replan-{args.cell.name}"
    prov = provenance(command=f"scripts/replan_cell.py --cell {args.cell}", seed=None,
                      configs={"obstacle": terrain.path, "value": value_path})
    write_plan(result, out, terrain, params, prov, SimSettings())
    replanned = json.loads((out / "plan.json").read_text())

    same_steps = [(s["action_index"], s["status"]) for s in replanned["footsteps"]] == \
        [(s["action_index"], s["status"]) for s in committed["footsteps"]]
    same_bits = replanned["trajectory_sha256"] == committed["trajectory_sha256"]
    print(f"{args.cell.name}: {len(replanned['footsteps'])} footsteps; footsteps {'the same' if same_steps else 'DIFFER'}, "
          f"trajectory {'the same to the bit' if same_bits else 'DIFFERS'} (plan in {out})")
    print(f"{'':20} {'committed':>12} {'today':>12} {'ratio':>7}")
    for key in COUNTS:
        old, new = committed["totals"].get(key), replanned["totals"].get(key)
        ratio = f"{new / old:.2f}" if isinstance(old, (int, float)) and old and isinstance(new, (int, float)) else ""
        print(f"{key:20} {str(old):>12} {str(new):>12} {ratio:>7}")
    return 0 if same_steps and same_bits else 1


if __name__ == "__main__":
    sys.exit(main())
