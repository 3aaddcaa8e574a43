"""`make demo`: the main job on the shipped configs and artifacts.

For now (foundation stage) it renders every shipped obstacle with the robot standing at its start
pose into `out/<obstacle>.png`, so a person can see the terrains and the robot before anything moves.
"""

from __future__ import annotations

import sys
from pathlib import Path

from quadclimb.config import shipped_obstacles
from quadclimb.views import render_start_pose

OUT = Path("out")


def main() -> int:
    for path in shipped_obstacles():
        written = render_start_pose(str(path), OUT / f"{path.stem}.png")
        print(f"wrote {written}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
