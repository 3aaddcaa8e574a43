"""`make demo`: the main job on the shipped configs and artifacts.

For now (foundation stage) it renders every shipped obstacle with the robot standing at its start
pose into `out/<obstacle>.png`, so a person can see the terrains and the robot before anything
moves. Each picture is what `quadclimb show --obstacle <name>` writes.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from quadclimb.config import shipped_obstacles
from quadclimb.views import render_start_pose


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("out"), help="folder for the PNG files")
    parser.add_argument("--width", type=int, default=640, help="image width, pixels")
    parser.add_argument("--height", type=int, default=480, help="image height, pixels")
    args = parser.parse_args()

    start = time.perf_counter()
    paths = shipped_obstacles()
    for path in paths:
        written = render_start_pose(path, args.out / f"{path.stem}.png", width=args.width, height=args.height)
        print(f"wrote {written}")
    print(f"{len(paths)} obstacles rendered in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
