"""`make bench`: speed numbers for the hot paths, written to a JSON file and printed as a table.

Speed goals are checked here, never by timed assertions in tests. Every figure is a median over
repeats (these machines are noisy); the targets from the issues sit beside the measurements.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from quadclimb.artifacts import atomic_write_text


def median_rate(fn: Callable[[], None], calls: int, repeats: int = 5) -> float:
    """Median calls per second of `fn` over `repeats` batches of `calls` calls."""
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        rates.append(calls / (time.perf_counter() - start))
    return statistics.median(rates)


def bench_simulation() -> dict[str, float]:
    from quadclimb.config import load_terrain, resolve_obstacle
    from quadclimb.sim import World

    with World(load_terrain(resolve_obstacle("step4cm"))) as world:
        world.reset_to_start()
        rate = median_rate(lambda: world.step(1), calls=2000)
    return {"step_simulation_steps_per_s": rate}


def bench_kinematics() -> dict[str, float]:
    from quadclimb.kinematics import bench_kinematics as run

    return run()


BENCHES: dict[str, Callable[[], dict[str, float]]] = {
    "simulation": bench_simulation,
    "kinematics": bench_kinematics,
}

TARGETS = {
    "fk_and_jacobians_us": ("<", 40.0),
    "project_nullspace_us": ("<", 10.0),
}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("bench/results.json"))
    parser.add_argument("--only", nargs="*", choices=sorted(BENCHES), help="run only these benches")
    args = parser.parse_args()

    results: dict[str, float] = {}
    for name, bench in BENCHES.items():
        if args.only and name not in args.only:
            continue
        print(f"running {name} ...", file=sys.stderr)
        results.update(bench())

    document = {
        "machine": {"python": platform.python_version(), "platform": platform.platform(), "cpus": __import__("os").cpu_count()},
        "created_unix": time.time(),
        "results": results,
        "targets": {k: f"{op} {v}" for k, (op, v) in TARGETS.items()},
    }
    atomic_write_text(args.out, json.dumps(document, indent=2) + "\n")
    width = max(len(k) for k in results)
    print(f"{'metric':<{width}}  {'median':>12}  target")
    for key, value in results.items():
        op, target = TARGETS.get(key, ("", None))
        verdict = ""
        if target is not None:
            ok = value < target if op == "<" else value > target
            verdict = f"{op} {target:g}  {'ok' if ok else 'MISSED'}"
        print(f"{key:<{width}}  {value:>12.2f}  {verdict}")
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
