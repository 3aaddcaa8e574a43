"""Which factor of a noise level breaks the closed loop: `quadclimb execute` on the robustness
suite's robust plans with one factor of the level at a time (issue 12, "which noise the
controller withstands").

    .venv/bin/python scripts/noise_ablation.py --level hard --obstacles step4cm --seeds 5
    .venv/bin/python scripts/noise_ablation.py --level mild --components servo terrain --processes 2

A component is one of `configs/noise/ablation/<level>_<component>.yaml` (servo-target noise,
state-estimate noise, terrain error, dynamics: friction, masses and torque caps), or `all`, the
level itself. A seed draws the same values of a factor in every file (each factor has its own
stream), so a component's run of seed S meets exactly what the whole level's run of seed S meets
of that factor. Plans: `results/robustness/cells/<obstacle>__robust10/plan.json` (what `make
robustness` follows), obstacles from `results/robustness/terrains/`.

Every run is a directory under --out (`<obstacle>/<component>/seed<S>`, the execute record);
a finished run is kept, so the same command continues an interrupted ablation. The table
(climbs per component and obstacle, failure kinds, the share of moves that ended in a support
slip) is printed and written to `<out>/summary.md`. Runs are independent processes, each with
one worker: deterministic per seed whatever --processes.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from quadclimb.artifacts import atomic_write_text

REPO = Path(__file__).resolve().parent.parent
COMPONENTS = ("servo", "estimate", "terrain", "dynamics", "all")
ROBUSTNESS = REPO / "results" / "robustness"


def robust_plan(obstacle: str) -> Path:
    """The robustness suite's robust plan of `obstacle` (what `make robustness` follows)."""
    return ROBUSTNESS / "cells" / f"{obstacle}__robust10" / "plan.json"


def noise_file(level: str, component: str) -> Path:
    if component == "all":
        return REPO / "configs" / "noise" / f"{level}.yaml"
    return REPO / "configs" / "noise" / "ablation" / f"{level}_{component}.yaml"


def finished_record(run_dir: Path) -> dict | None:
    """The run's execution record if the run ended (climbed, fell or gave up), else None."""
    path = run_dir / "execution.json"
    if not path.exists():
        return None
    record = json.loads(path.read_text())
    return None if record["totals"].get("stop_reason") in (None, "running", "interrupted") else record


def run_one(obstacle: str, level: str, component: str, seed: int, out: Path) -> dict:
    run_dir = out / obstacle / component / f"seed{seed}"
    record = finished_record(run_dir)
    if record is None:
        run_dir.parent.mkdir(parents=True, exist_ok=True)
        command = [sys.executable, "-m", "quadclimb.cli", "execute",
                   "--obstacle", str(ROBUSTNESS / "terrains" / f"{obstacle}.yaml"), "--plan", str(robust_plan(obstacle)),
                   "--noise", str(noise_file(level, component)), "--seed", str(seed), "--workers", "1",
                   "--out", str(run_dir)]
        log = run_dir.parent / f"seed{seed}.log"
        with log.open("w") as handle:
            completed = subprocess.run(command, stdout=handle, stderr=subprocess.STDOUT, check=False)
        if completed.returncode not in (0, 1):  # 0 climbed, 1 did not; anything else is an error
            raise RuntimeError(f"{' '.join(command)} exited {completed.returncode}; see {log}")
        record = finished_record(run_dir)
        if record is None:
            raise RuntimeError(f"{run_dir} holds no finished record; see {log}")
    print(f"{obstacle} {component} seed {seed}: {'climbed' if record['success'] else record['failure_kind']}",
          flush=True)
    return record


def summary(records: dict[tuple[str, str], list[dict]], level: str, obstacles: list[str],
            components: list[str]) -> str:
    lines = [f"# Noise ablation at `{level}` (scripts/noise_ablation.py)", "",
             "| component | " + " | ".join(f"`{o}`" for o in obstacles) + " | total | failure kinds | moves ending in a support slip |",
             "|---|" + "---|" * (len(obstacles) + 3)]
    for component in components:
        cells, kinds, moves, slips = [], Counter(), 0, 0
        climbs = runs = 0
        for obstacle in obstacles:
            group = records[(obstacle, component)]
            won = sum(bool(r["success"]) for r in group)
            cells.append(f"{won}/{len(group)}")
            climbs, runs = climbs + won, runs + len(group)
            kinds.update(r["failure_kind"] for r in group if not r["success"])
            for r in group:
                moves += r["totals"]["footsteps"]
                slips += r["totals"]["move_outcomes"].get("support_slip", 0)
        kind_text = ", ".join(f"{k} {n}" for k, n in kinds.most_common()) or "-"
        share = f"{100.0 * slips / moves:.1f}%" if moves else "-"
        lines.append(f"| {component} | " + " | ".join(cells) + f" | **{climbs}/{runs}** | {kind_text} | {share} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--level", choices=("mild", "hard"), default="hard")
    parser.add_argument("--obstacles", nargs="+", default=["step4cm"],
                        help="robustness suite obstacles (results/robustness/terrains/NAME.yaml)")
    parser.add_argument("--components", nargs="+", choices=COMPONENTS, default=list(COMPONENTS))
    parser.add_argument("--seeds", type=int, default=5, help="seeds 1..N")
    parser.add_argument("--processes", type=int, default=2, help="runs at once (each one worker)")
    parser.add_argument("--out", type=Path, default=REPO / "runs" / "noise-ablation")
    args = parser.parse_args(argv)
    for obstacle in args.obstacles:
        if not robust_plan(obstacle).exists():
            parser.error(f"--obstacles: no robust plan at {robust_plan(obstacle).relative_to(REPO)}")
    out = args.out / args.level
    jobs = [(o, c, s) for o in args.obstacles for c in args.components for s in range(1, args.seeds + 1)]
    records: dict[tuple[str, str], list[dict]] = {(o, c): [] for o in args.obstacles for c in args.components}
    with ThreadPoolExecutor(max_workers=max(1, args.processes)) as pool:
        futures = {(o, c, s): pool.submit(run_one, o, args.level, c, s, out) for o, c, s in jobs}
        for (obstacle, component, _seed), future in futures.items():
            records[(obstacle, component)].append(future.result())
    text = summary(records, args.level, args.obstacles, args.components)
    atomic_write_text(out / "summary.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
