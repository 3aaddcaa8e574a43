"""Which closed-loop runs of the robustness suite ran out of moves because a foot was stuck.

    .venv/bin/python scripts/stuck_runs.py [--results results/robustness] [--levels mild hard]

A run that runs out of moves (`max_moves`, or from session 23 `no_progress`: the loop ends a run
whose body gets no farther in 12 footsteps) is counted as **stuck** when, over its last
`LAST_FOOTSTEPS` footsteps (for `no_progress`, the `progress_window` its record ran with, since
such a run ends within that many footsteps of its stall), the body advanced less than
`MAX_ADVANCE_M` along x and at least `MIN_SKIPPED_REPLANS` of their replans found no placement
of the foot whose turn it was and let the next foot of the crawl order go instead
(`replan_feet_skipped`, `other_feet_when_stuck`). It
prints, per level, how many runs ran out of moves and how many of them were stuck, each stuck
run with the reason its climb failed, and how the stuck feet's placements failed at those
replans' roots (`replan_root_failures`). It reads the runs the suite's results.json counts (so a
run file left from an older plan, stale for the suite, is not read) and their execution records,
and simulates nothing (README, "What the controller withstands, plainly";
docs/robustness_history.md, "What running out of moves is").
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
OUT_OF_MOVES = ("max_moves", "no_progress")  # the failure kinds of a run that ended without a fall or a stuck replan


@dataclass
class LevelCount:
    out_of_moves: int = 0
    stuck: list[tuple[str, int, str]] = field(default_factory=list)  # (obstacle, seed, first failure reason)
    root_failures: collections.Counter[str] = field(default_factory=collections.Counter)


def count_stuck(results: Path, level: str) -> LevelCount:
    """The closed-loop runs of `level` that the suite's `results/results.json` counts and that
    ran out of moves (`OUT_OF_MOVES`), and those of them that were stuck (their execution
    records are in the cells of the level's method, `cells/<obstacle>__<method>/robustness/...`)."""
    section = json.loads((results / "results.json").read_text())["robustness"]
    method = section["method"] if isinstance(section["method"], str) else section["method"][level]
    count = LevelCount()
    for run in section["runs"]:
        if run["mode"] != "closed_loop" or run["noise"] != level or run.get("failure_kind") not in OUT_OF_MOVES:
            continue
        count.out_of_moves += 1
        execution = json.loads((results / "cells" / f"{run['obstacle']}__{method}" / run["execution"]).read_text())
        window = execution["settings"]["progress_window"] if run["failure_kind"] == "no_progress" else LAST_FOOTSTEPS
        last = execution["footsteps"][-window:]
        advance = last[-1]["base_pos"][0] - last[0]["base_pos"][0]
        skipped = [step for step in last if (step.get("replan_feet_skipped") or 0) >= 1]
        if advance < MAX_ADVANCE_M and len(skipped) >= MIN_SKIPPED_REPLANS:
            count.stuck.append((run["obstacle"], int(run["seed"]), (execution["reasons"] or ["-"])[0]))
            for step in skipped:
                count.root_failures.update(step.get("replan_root_failures") or {})
    return count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=ROOT / "results" / "robustness", help="the suite's results directory")
    parser.add_argument("--levels", nargs="+", default=["mild", "hard"])
    args = parser.parse_args()
    for level in args.levels:
        count = count_stuck(args.results, level)
        print(f"{level}: {len(count.stuck)} of {count.out_of_moves} runs out of moves were stuck")
        for obstacle, seed, reason in count.stuck:
            print(f"  {obstacle} seed {seed}: {reason}")
        kinds = ", ".join(f"{kind} {n}" for kind, n in count.root_failures.most_common())
        print(f"  the stuck feet's placements at those replans' roots: {kinds or 'none'}")


if __name__ == "__main__":
    main()
