"""The partner back-step (`ExecuteSettings.stuck_partner_back_dx`) measured on the runs it can change.

    .venv/bin/python scripts/partner_back_runs.py run [--out results/robustness_partner] [--workers 2]
    .venv/bin/python scripts/partner_back_runs.py report [--out results/robustness_partner]

The setting acts only in a replan whose foot cannot be placed anywhere, mostly `unsupported`;
until the first such replan a run with it is the run without it, bit for bit. So of the
committed closed-loop runs of `results/robustness/` and `results/robustness_seeds11_20/` only
those whose record has such a replan (`replan_feet_skipped` or a least-failed move, with
`replan_root_failures` led by `unsupported`) are run again, with the committed run's inputs and
the setting `BACK_DX`; every other run counts as it is (no committed run ended `stuck`, the one
end whose last replan has no footstep to record it). `run` writes each run as the suites do
(`<out>/<suite>/<cell>/robustness/<run>.json` and its execution.json) and keeps those already
written, so it resumes. It refuses to run where `artifacts.blas_kernels` is not the one the
committed runs record (README, "The CPU is part of a result": on an AMD Zen 5, with numpy's
AVX-512 code kept off it is). `report` prints, per level and ten seeds, the climbs with the
setting and without, the runs won and lost, and the runs made.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SUITES = ("robustness", "robustness_seeds11_20")
BACK_DX = [-0.07, -0.05, -0.03]  # m behind the partner's nominal place (the grid's shortest stride is -0.01)


def meets_a_stuck_unsupported_foot(execution: dict) -> bool:
    """Whether a replan of the run found no placement of the foot whose turn it was and most of
    that foot's placements failed `unsupported`: where the setting acts (`ClosedLoopRun.replan`)."""
    from quadclimb.highlevel.execute import failed_mostly_unsupported

    for step in execution["footsteps"]:
        stuck = step.get("replan_feet_skipped") or step["source"] == "replan_least_failed"
        if step["replanned"] and stuck and failed_mostly_unsupported(step.get("replan_root_failures") or {}):
            return True
    return False


def committed_runs() -> list[Path]:
    """The committed closed-loop run records of the robustness suites' robust plans."""
    return sorted(p for suite in SUITES for p in (ROOT / "results" / suite / "cells").glob("*__robust10/robustness/*__closed_loop__seed*.json"))


def changeable(runs: list[Path]) -> list[Path]:
    return [p for p in runs if meets_a_stuck_unsupported_foot(json.loads(p.with_suffix("").joinpath("execution.json").read_text()))]


def destination(out: Path, run: Path) -> Path:
    suite, cell = run.parts[-5], run.parts[-3]
    return out / suite / cell / "robustness" / run.name


def run_again(run: Path, out: Path) -> str:
    """The committed run's job again, with the setting; its one-line outcome."""
    from quadclimb.experiments.robustness import RunJob, run_one

    record = json.loads(run.read_text())
    inputs = dict(record["inputs"])
    inputs["execute_settings"] = {**inputs["execute_settings"], "stuck_partner_back_dx": BACK_DX}
    dest = destination(out, run)
    dest.parent.mkdir(parents=True, exist_ok=True)
    job = RunJob(record["obstacle"], record["family"], record["noise"], record["seed"], record["mode"],
                 str(run.parent.parent / "plan.json"), str(ROOT / "configs" / "params" / "lowlevel.yaml"),
                 str(ROOT / "configs" / "params" / "value.yaml"), str(dest), inputs)
    made = run_one(job)
    return f"{run.parts[-3]} {run.stem}: {record['success']} -> {made['success']} {made['failure_kind'] or ''}"


def run(out: Path, workers: int) -> int:
    from quadclimb.artifacts import blas_kernels

    todo = [p for p in changeable(committed_runs()) if not destination(out, p).is_file()]
    recorded = {json.loads(p.read_text())["inputs"]["blas_kernels"] for p in todo}
    if todo and recorded != {blas_kernels()}:
        print(f"error: the committed runs were computed with {sorted(recorded)}, this process computes with "
              f"{blas_kernels()} (quadclimb.artifacts.blas_kernels; README, 'The CPU is part of a result')", file=sys.stderr)
        return 2
    print(f"{len(todo)} runs to make", flush=True)
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        for line in pool.map(run_again, todo, [out] * len(todo)):
            print(line, flush=True)
    return 0


def tallies(out: Path) -> dict[tuple[str, str], tuple[int, int, int, int, int, int]]:
    """(level, seeds) -> (climbs with, climbs without, won, lost, runs, runs made again)."""
    counts: dict[tuple[str, str], list[int]] = collections.defaultdict(lambda: [0] * 6)
    for path in committed_runs():
        without = json.loads(path.read_text())
        made = destination(out, path)
        again = json.loads(made.read_text()) if made.is_file() else None
        with_it = again if again is not None else without
        c = counts[(without["noise"], "1-10" if without["seed"] <= 10 else "11-20")]
        c[0] += with_it["success"]
        c[1] += without["success"]
        c[2] += with_it["success"] and not without["success"]
        c[3] += without["success"] and not with_it["success"]
        c[4] += 1
        c[5] += again is not None
    return {key: tuple(value) for key, value in sorted(counts.items())}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("command", choices=("run", "report"))
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "robustness_partner")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    if args.command == "run":
        return run(args.out, args.workers)
    missing = [p for p in changeable(committed_runs()) if not destination(args.out, p).is_file()]
    for (level, seeds), (climbs, before, won, lost, runs, made) in tallies(args.out).items():
        print(f"{level} seeds {seeds}: {climbs}/{runs} climbs with it, {before}/{runs} without; won {won}, lost {lost}; "
              f"{made} runs made again")
    if missing:
        print(f"{len(missing)} runs it can change are not made yet: `{Path(__file__).name} run` makes them")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
