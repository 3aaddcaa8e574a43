"""Print the README's planner table from saved plans (so the table is backed by the files).

    python scripts/plan_table.py results/plans/step4cm results/plans/irregular_6_3 ...

Each row reads DIR/plan.json and, if present, DIR/replay.txt (the output of `quadclimb replay`,
which `make plans` saves beside the plan).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def replay_cell(plan_dir: Path) -> str:
    path = plan_dir / "replay.txt"
    if not path.is_file():
        return "-"
    text = path.read_text()
    if text.startswith("replay: SUCCESS"):
        return "succeeds"
    if text.startswith("replay: FAILED"):
        return "fails"
    return "?"


def row(plan_dir: Path) -> str:
    plan = json.loads((plan_dir / "plan.json").read_text())
    totals = plan["totals"]
    name = plan["obstacle"]["name"]
    width = totals["beam_width"]
    widths = totals.get("beam_widths_searched", [width])
    if len(widths) > 1:
        notes = [f"width {width}, after {', '.join(map(str, widths[:-1]))} dead-ended"]
    else:
        notes = [f"width {width}"] if width != 10 else []
    value = Path(plan["provenance"]["configs"]["value"]["path"])
    if value.name != "value.yaml":  # not the shipped value weights
        notes.append(f"value `{value.name}`")
    obstacle = f"`{name}`" + (f" ({', '.join(notes)})" if notes else "")
    moves = f"{totals['moves_simulated']:,}"
    wall = f"{totals['planning_wall_s']:.0f} s"
    if plan["success"]:
        return (f"| {obstacle} | reached the goal | {totals['footsteps']} | {totals['sim_time_s']:.1f} s | "
                f"{wall} | {moves} | {replay_cell(plan_dir)} |")
    reason = totals.get("stop_reason", "")
    return f"| {obstacle} | no climb ({reason}; best partial plan {totals['footsteps']} footsteps) | - | - | {wall} | {moves} | - |"


def main(dirs: list[str]) -> None:
    print("| obstacle | plan | footsteps | simulated climb | planning wall | moves simulated | open-loop replay |")
    print("|---|---|---|---|---|---|---|")
    for d in dirs:
        print(row(Path(d)))


if __name__ == "__main__":
    main(sys.argv[1:])
