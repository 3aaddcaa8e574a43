"""`make demo`: the main job on the shipped configs and artifacts.

1. Renders every shipped obstacle with the robot standing at its start pose into
   `out/<obstacle>.png` (what `quadclimb show --obstacle <name>` writes).
2. Plans a climb of the 4 cm step with the shipped low-level parameters and value weights
   (`quadclimb plan --obstacle step4cm --out out/plan-step4cm`), and
3. replays the plan's servo trajectory open-loop in a fresh simulator to `out/step4cm_replay.gif`
   (`quadclimb replay out/plan-step4cm/plan.json --gif ...`).
The exit code is the plan's and the replay's: 0 only when both climb the step.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

from quadclimb.config import shipped_obstacles
from quadclimb.media import render_start_pose


def run(args: list[str]) -> int:
    """Run a quadclimb command as a person would, its output streaming through."""
    print("$ quadclimb " + " ".join(args), flush=True)
    return subprocess.call([sys.executable, "-m", "quadclimb.cli", *args])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("out"), help="folder for pictures and the plan")
    parser.add_argument("--obstacle", default="step4cm", help="the obstacle to plan and replay")
    parser.add_argument("--workers", type=int, default=2, help="worker processes for planning")
    args = parser.parse_args()

    start = time.perf_counter()
    paths = shipped_obstacles()
    for path in paths:
        written = render_start_pose(path, args.out / f"{path.stem}.png")
        print(f"wrote {written}")
    print(f"{len(paths)} obstacles rendered in {time.perf_counter() - start:.1f} s", file=sys.stderr)

    plan_dir = args.out / f"plan-{args.obstacle}"
    planned = run(["plan", "--obstacle", args.obstacle, "--workers", str(args.workers), "--out", str(plan_dir)])
    replayed = run(["replay", str(plan_dir / "plan.json"), "--gif", str(args.out / f"{args.obstacle}_replay.gif")])
    return 0 if planned == 0 and replayed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
