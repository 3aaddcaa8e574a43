"""Which closed-loop runs of the robustness suite ran out of moves because a foot was stuck.

    .venv/bin/python scripts/stuck_runs.py [--cells results/robustness/cells] [--method robust10] [--levels mild hard]

A run that runs out of moves (`max_moves`) is counted as **stuck** when, over its last
`LAST_FOOTSTEPS` footsteps, the body advanced less than `MAX_ADVANCE_M` along x and at least
`MIN_SKIPPED_REPLANS` of their replans found no placement of the foot whose turn it was and let
the next foot of the crawl order go instead (`replan_feet_skipped`, `other_feet_when_stuck`). It
prints, per level, how many runs ran out of moves and how many of them were stuck, each stuck
run with the reason its climb failed, and how the stuck feet's placements failed at those
replans' roots (`replan_root_failures`). It reads the committed execution records only and
simulates nothing (README, "What running out of moves is").
"""

from __future__ import annotations

import argparse
import collections
import json
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAST_FOOTSTEPS = 20
MAX_ADVANCE_M = 0.03
MIN_SKIPPED_REPLANS = 2


@dataclass
class LevelCount:
    out_of_moves: int = 0
    stuck: list[tuple[str, int, str]] = field(default_factory=list)  # (obstacle, seed, first failure reason)
    root_failures: collections.Counter[str] = field(default_factory=collections.Counter)


def count_stuck(cells: Path, method: str, level: str) -> LevelCount:
    """The closed-loop runs of `level` in `method`'s cells under `cells`
    (`<obstacle>__<method>/robustness/<level>__closed_loop__seed<S>.json` and the execution record
    beside it) that ran out of moves, and those of them that were stuck."""
    count = LevelCount()
    for record_path in sorted(cells.glob(f"*__{method}/robustness/{level}__closed_loop__seed*.json")):
        record = json.loads(record_path.read_text())
        if record.get("failure_kind") != "max_moves":
            continue
        count.out_of_moves += 1
        execution = json.loads((record_path.with_suffix("") / "execution.json").read_text())
        last = execution["footsteps"][-LAST_FOOTSTEPS:]
        advance = last[-1]["base_pos"][0] - last[0]["base_pos"][0]
        skipped = [step for step in last if (step.get("replan_feet_skipped") or 0) >= 1]
        if advance < MAX_ADVANCE_M and len(skipped) >= MIN_SKIPPED_REPLANS:
            count.stuck.append((record["obstacle"], int(record["seed"]), (execution["reasons"] or ["-"])[0]))
            for step in skipped:
                count.root_failures.update(step.get("replan_root_failures") or {})
    return count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=Path, default=ROOT / "results" / "robustness" / "cells")
    parser.add_argument("--method", default="robust10", help="the method whose cells' runs are read (the suite's)")
    parser.add_argument("--levels", nargs="+", default=["mild", "hard"])
    args = parser.parse_args()
    for level in args.levels:
        count = count_stuck(args.cells, args.method, level)
        print(f"{level}: {len(count.stuck)} of {count.out_of_moves} runs out of moves were stuck")
        for obstacle, seed, reason in count.stuck:
            print(f"  {obstacle} seed {seed}: {reason}")
        kinds = ", ".join(f"{kind} {n}" for kind, n in count.root_failures.most_common())
        print(f"  the stuck feet's placements at those replans' roots: {kinds or 'none'}")


if __name__ == "__main__":
    main()
