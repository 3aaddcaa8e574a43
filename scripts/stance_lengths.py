"""How long the stance of the robustness suite's closed-loop runs grew against their plans'.

    .venv/bin/python scripts/stance_lengths.py [--results results/robustness] [--levels mild hard]

The stance of a state is the spread of its four footholds along the direction of travel, the
foremost less the rearmost (x: every suite obstacle is approached along +x). Over a run it is
followed from the start stance of the plan (its trajectory's first pose, through the forward
kinematics) and the target of every footstep reached; a failed move leaves its foot where it was.
Printed per level and outcome (climbed, out of moves, fell): how far the run's longest stance
went past its nominal plan's longest, median and how many runs went past it by more than 1 and
2 cm. A rear foot left behind while the front feet walk on (README "What the controller
withstands, plainly") shows here as a stance the plan never had. It reads the runs the suite's
results.json counts and their execution records, and simulates nothing.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from quadclimb.highlevel.lookahead import stance_length
from quadclimb.kinematics import Kinematics
from quadclimb.robot import LEG_NAMES, load_robot

ROOT = Path(__file__).resolve().parents[1]
OUTCOMES = ("climbed", "out of moves", "fell")


def longest_stance(start_feet_xy: np.ndarray, footsteps: Iterable[dict]) -> float:
    """m: the longest stance over a sequence of footsteps (plan or execution records) from the
    start footholds (4, 2), in `LEG_NAMES` order."""
    feet = {name: np.asarray(start_feet_xy[i], dtype=float) for i, name in enumerate(LEG_NAMES)}
    longest = 0.0
    for step in footsteps:
        if step["status"] == "reached":
            feet[step["foot"]] = np.asarray(step["target"][:2], dtype=float)
        longest = max(longest, stance_length(np.array(list(feet.values()))))  # along x: every suite obstacle's +x
    return longest


def start_feet(kin: Kinematics, cell: Path) -> np.ndarray:
    """(4, 2) the start footholds of a cell's plan, from its trajectory's first pose."""
    t = np.load(cell / "trajectory.npz", allow_pickle=False)
    rpy = Rotation.from_quat(t["base_quat0"]).as_euler("xyz")
    return kin.foot_positions(np.concatenate([t["base_pos0"], rpy, t["q0"]]))[:, :2]


def outcome(run: dict) -> str | None:
    if run["success"]:
        return "climbed"
    kind = run.get("failure_kind") or ""
    if kind in ("no_progress", "max_moves"):
        return "out of moves"
    return "fell" if kind.startswith("fall") else None


def stance_excess(results: Path, level: str) -> dict[str, list[float]]:
    """Per outcome, each closed-loop run's longest stance less its plan's (m)."""
    section = json.loads((results / "results.json").read_text())["robustness"]
    method = section["method"] if isinstance(section["method"], str) else section["method"][level]
    kin = Kinematics(load_robot())
    plans: dict[str, tuple[np.ndarray, float]] = {}
    excess: dict[str, list[float]] = {name: [] for name in OUTCOMES}
    for run in section["runs"]:
        if run["mode"] != "closed_loop" or run["noise"] != level or outcome(run) is None:
            continue
        cell = results / "cells" / f"{run['obstacle']}__{method}"
        if run["obstacle"] not in plans:
            feet = start_feet(kin, cell)
            plan = json.loads((cell / "plan.json").read_text())
            plans[run["obstacle"]] = (feet, longest_stance(feet, plan["footsteps"]))
        feet, planned = plans[run["obstacle"]]
        execution = json.loads((cell / run["execution"]).read_text())
        excess[outcome(run)].append(longest_stance(feet, execution["footsteps"]) - planned)
    return excess


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=ROOT / "results" / "robustness")
    parser.add_argument("--levels", nargs="+", default=["mild", "hard"])
    args = parser.parse_args(argv)
    for level in args.levels:
        for name, values in stance_excess(args.results, level).items():
            if not values:
                continue
            e = np.array(values)
            print(f"{level:5} {name:13} {len(e):3} runs: longest stance past the plan's by a median {1000 * np.median(e):.0f} mm;"
                  f" more than 1 cm in {int((e > 0.01).sum())}, 2 cm in {int((e > 0.02).sum())}")


if __name__ == "__main__":
    main()
