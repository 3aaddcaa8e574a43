"""`make bench`: speed numbers for the hot paths, written to a JSON file and printed as a table.

Speed goals are checked here, never by timed assertions in tests. Every figure is a median over
repeats (these machines are noisy); the targets from the issues sit beside the measurements.

Adding a bench: write a function that returns `{metric: value}` with the unit at the end of each
metric name (`_us` microseconds per call, `_per_s` rates), register it in `BENCHES`, and put any
goal for one of its metrics in `TARGETS`. `--only NAME ...` runs a subset.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from quadclimb.artifacts import atomic_write_text

Bench = Callable[[], dict[str, float]]


def median_seconds(fn: Callable[[], object], calls: int, repeats: int = 5) -> float:
    """Median wall time in seconds of one call of `fn`, over `repeats` batches of `calls` calls."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - start) / calls)
    return statistics.median(times)


def bench_simulation() -> dict[str, float]:
    """PyBullet cost with the robot standing on step4cm.yaml (one DIRECT client, one core)."""
    import numpy as np

    from quadclimb.config import load_terrain, resolve_obstacle
    from quadclimb.sim import World

    with World(load_terrain(resolve_obstacle("step4cm"))) as world:
        step = median_seconds(lambda: world.step(1), calls=2000)
        q0 = world.targets
        rng = np.random.default_rng(0)
        wiggle = q0 + rng.normal(0.0, 0.002, size=(64, 12))  # small target changes, as a controller makes
        k = iter(range(10**9))

        def control() -> None:
            world.set_targets(wiggle[next(k) % 64])
            world.control_step()

        control_step = median_seconds(control, calls=250)
        world.reset_to_start()
        snap = world.snapshot()
        restore = median_seconds(lambda: world.restore(snap), calls=500)
        read = median_seconds(world.omega, calls=2000)
    return {
        "step_simulation_steps_per_s": 1.0 / step,
        "control_step_us": control_step * 1e6,  # set_targets + steps_per_control sim steps
        "restore_us": restore * 1e6,
        "omega_us": read * 1e6,
    }


def bench_kinematics() -> dict[str, float]:
    """Pure-numpy kinematics at a random in-limit state (kinematics.bench_kinematics: medians of
    timeit repeats)."""
    from quadclimb.kinematics import bench_kinematics as run

    return {f"{name}_us": value for name, value in run().items()}


def bench_lowlevel() -> dict[str, float]:
    """Single-foot moves: the controller's cost next to the raw simulation, and rollouts per
    second through the policy search's executors on 1 and 2 workers."""
    from quadclimb.lowlevel.bench import bench_lowlevel as run

    return run()


def bench_training_record() -> dict[str, float]:
    """The wall time of the `train-lowlevel` run that produced the shipped parameters, as its
    artifact recorded it (not re-run here: it takes tens of minutes)."""
    from quadclimb.lowlevel.params import read_params_artifact
    from quadclimb.robot import PACKAGE_ROOT

    shipped = PACKAGE_ROOT / "configs" / "params" / "lowlevel.yaml"
    if not shipped.exists():
        return {}
    _, prov = read_params_artifact(shipped)
    return {"train_lowlevel_shipped_wall_s": float(prov.get("wall_s_total", float("nan"))), "train_lowlevel_shipped_workers": float(prov.get("workers", 0))}


def bench_suite_record() -> dict[str, float]:
    """The wall time of the committed `paper` suite run (`make reproduce`), as its results.json
    recorded it: the sum over its cells, each timed when computed (not re-run here: ~half an hour)."""
    import json

    from quadclimb.robot import PACKAGE_ROOT

    results = PACKAGE_ROOT / "results" / "paper" / "results.json"
    if not results.exists():
        return {}
    document = json.loads(results.read_text())
    cells = document["cells"]
    return {"paper_suite_wall_s": float(document.get("wall_s", float("nan"))),
            "paper_suite_workers": float(max(document.get("workers") or [0])),
            "paper_suite_cells": float(len(cells)),
            "paper_suite_success_fraction": sum(c["success"] for c in cells) / len(cells)}


# The planners `bench_plan` runs side by side: the paper's, simulating every placement, each move
# on its own (`exhaustive_unshared`, the planner before issue 10); the same with the centering phase
# shared by a state's placements (`exhaustive`: the same plan, bit for bit); and the default
# planner with screens and early ends (`screened`). All three hand the workers one job at a time
# (the planner before issue 10 sent a depth's moves in chunks of about 17).
PLANNERS = ("exhaustive_unshared", "exhaustive", "screened")


def _planner_settings(name: str):
    from quadclimb.highlevel.mdp import PlannerSettings

    return {
        "exhaustive_unshared": PlannerSettings.exhaustive(siblings_per_job=1),
        "exhaustive": PlannerSettings.exhaustive(),
        "screened": PlannerSettings(),
    }[name]


def bench_plan() -> dict[str, float]:
    """Planning the 4 cm step with the shipped parameters and value weights on 2 worker
    processes, with each planner of PLANNERS in one run (one plan each: tens of seconds), and the
    screened planner on 1 worker: wall time, moves simulated, seconds simulated, footsteps,
    whether it climbed, and the screened planner's wall time and moves as fractions of the
    exhaustive ones (issue 10: at most 0.5)."""
    from quadclimb.config import load_terrain, resolve_obstacle
    from quadclimb.highlevel.features import FEATURE_NAMES
    from quadclimb.highlevel.planner import plan_footsteps
    from quadclimb.highlevel.value import load_value
    from quadclimb.lowlevel.params import load_params
    from quadclimb.parallel import make_executor
    from quadclimb.robot import PACKAGE_ROOT

    params_path = PACKAGE_ROOT / "configs" / "params" / "lowlevel.yaml"
    value_path = PACKAGE_ROOT / "configs" / "params" / "value.yaml"
    if not (params_path.exists() and value_path.exists()):
        return {}
    terrain = load_terrain(resolve_obstacle("step4cm"))
    params, value = load_params(params_path), load_value(value_path, FEATURE_NAMES)
    out: dict[str, float] = {}
    runs = [(name, 2) for name in PLANNERS] + [("screened", 1)]
    for name, workers in runs:
        with make_executor(workers) as executor:
            result = plan_footsteps(terrain, params, value.value, executor, width=10, settings=_planner_settings(name))
        key = f"plan_step4cm_{name}_{workers}_workers"
        out[f"{key}_s"] = result.wall_s
        if workers == 2:
            out[f"plan_step4cm_{name}_success"] = float(result.success)
            out[f"plan_step4cm_{name}_footsteps"] = float(len(result.best.path))
            out[f"plan_step4cm_{name}_moves_simulated"] = float(result.moves_simulated)
            out[f"plan_step4cm_{name}_simulated_s"] = result.simulated_s
    base = "plan_step4cm_exhaustive_unshared"
    out["plan_step4cm_screened_wall_fraction"] = out["plan_step4cm_screened_2_workers_s"] / out[f"{base}_2_workers_s"]
    out["plan_step4cm_screened_moves_fraction"] = out["plan_step4cm_screened_moves_simulated"] / out[f"{base}_moves_simulated"]
    out["plan_step4cm_shared_wall_fraction"] = out["plan_step4cm_exhaustive_2_workers_s"] / out[f"{base}_2_workers_s"]
    return out


EXECUTE_SEEDS = (1, 2, 3)


def bench_execute() -> dict[str, float]:
    """Closed loop against planning on the 4 cm step, side by side in one run on 2 workers
    (issue 12: `quadclimb execute --noise mild` at most 3x the wall time of `quadclimb plan`):
    one plan, then `execute` at `mild` for each of EXECUTE_SEEDS making its own nominal plan as
    the command does without --plan; each run's wall over the plan's, and their median."""
    import statistics
    import tempfile
    from dataclasses import replace
    from pathlib import Path

    from quadclimb.artifacts import provenance
    from quadclimb.config import load_terrain, resolve_obstacle
    from quadclimb.highlevel.commands import planner_settings
    from quadclimb.highlevel.execute import execute
    from quadclimb.highlevel.features import FEATURE_NAMES
    from quadclimb.highlevel.planner import plan_footsteps
    from quadclimb.highlevel.value import load_value
    from quadclimb.lowlevel.params import load_params
    from quadclimb.parallel import make_executor
    from quadclimb.robot import PACKAGE_ROOT
    from quadclimb.scenarios import load_noise_level

    params_path = PACKAGE_ROOT / "configs" / "params" / "lowlevel.yaml"
    value_path = PACKAGE_ROOT / "configs" / "params" / "value.yaml"
    terrain = load_terrain(resolve_obstacle("step4cm"))
    params, fit = load_params(params_path), load_value(value_path, FEATURE_NAMES)
    settings = planner_settings(gamma=fit.gamma)
    out: dict[str, float] = {}
    with make_executor(2) as executor:
        # Warm the pool first (worker start-up, imports, each worker's simulator of the terrain),
        # which the plan timed next would pay alone and the runs after it not at all.
        plan_footsteps(terrain, params, fit.value, executor, width=10, settings=replace(settings, max_steps=1))
        start = time.perf_counter()
        plan_footsteps(terrain, params, fit.value, executor, width=10, settings=settings)
        plan_s = time.perf_counter() - start
        out["execute_step4cm_plan_2_workers_s"] = plan_s
        ratios = []
        with tempfile.TemporaryDirectory() as tmp:
            for seed in EXECUTE_SEEDS:
                result = execute(terrain, params, fit.value, load_noise_level("mild"), seed, Path(tmp) / str(seed),
                                 provenance(command="bench execute", seed=seed), settings, executor=executor)
                out[f"execute_step4cm_mild_seed{seed}_s"] = result.wall_s
                out[f"execute_step4cm_mild_seed{seed}_success"] = float(result.success)
                out[f"execute_step4cm_mild_seed{seed}_replans"] = float(result.record["totals"]["replans"])
                ratios.append(result.wall_s / plan_s)
    out["execute_over_plan_wall_ratio"] = statistics.median(ratios)
    return out


def bench_suite_moves() -> dict[str, float]:
    """Moves simulated over the whole paper suite, from committed results, for each planner:
    a results folder of the paper suite counts for the planner its cells say they were made with
    (`screening`; cells from before the screened planner say nothing and were made by the
    exhaustive one). Looks in results/paper (`make reproduce`, the default screened planner) and
    results/paper_exhaustive (`make reproduce-exhaustive`). Also the
    cells that climb, and the screened planner's moves as a fraction of the exhaustive one's
    (issue 10: at most 0.5)."""
    import json

    from quadclimb.robot import PACKAGE_ROOT

    out: dict[str, float] = {}
    for folder in ("paper", "paper_exhaustive"):
        results = PACKAGE_ROOT / "results" / folder / "results.json"
        if not results.exists():
            continue
        cells = json.loads(results.read_text())["cells"]
        kinds = {c.get("screening", "exhaustive") for c in cells}
        if len(kinds) != 1 or f"paper_suite_{next(iter(kinds))}_moves" in out:
            continue  # a folder of mixed cells, or a planner already counted
        label = kinds.pop()
        out[f"paper_suite_{label}_moves"] = float(sum(c["rollouts"] for c in cells))
        out[f"paper_suite_{label}_cells_climbed"] = float(sum(c["success"] for c in cells))
        out[f"paper_suite_{label}_cells"] = float(len(cells))
    if "paper_suite_screened_moves" in out and "paper_suite_exhaustive_moves" in out:
        out["paper_suite_screened_moves_fraction"] = out["paper_suite_screened_moves"] / out["paper_suite_exhaustive_moves"]
    return out


BENCHES: dict[str, Bench] = {
    "simulation": bench_simulation,
    "kinematics": bench_kinematics,
    "lowlevel": bench_lowlevel,
    "training": bench_training_record,
    "suite": bench_suite_record,
    "plan": bench_plan,
    "suite_moves": bench_suite_moves,
    "execute": bench_execute,
}

# metric -> (comparison, goal). Foundation issue: FK + all four foot Jacobians under 40 us per
# call, the projection of eq. 5 under 10 us, on this 2-core machine.
TARGETS: dict[str, tuple[str, float]] = {
    "fk_and_jacobians_us": ("<", 40.0),
    "project_nullspace_us": ("<", 10.0),
    # Issue 10: the controller and bookkeeping add at most 35% to the raw simulation time of a
    # move (the low-level issue asked 50%); the shipped train-lowlevel run took under 60 minutes.
    "move_overhead_fraction_of_sim": ("<", 0.35),
    "train_lowlevel_shipped_wall_s": ("<", 3600.0),
    # Planner issue: plan step4cm.yaml in under 60 s on 2 workers (machines differ: see README).
    "plan_step4cm_screened_2_workers_s": ("<", 60.0),
    # Issue 10: the screened planner at most half the exhaustive one's wall time on step4cm and
    # half its moves over the paper suite, side by side in one run.
    "plan_step4cm_screened_wall_fraction": ("<", 0.5),
    "paper_suite_screened_moves_fraction": ("<", 0.5),
    # Issue 12: a closed-loop climb at `mild` within 3x the wall time of planning it.
    "execute_over_plan_wall_ratio": ("<", 3.0),
    # Experiments issue: at least 90% of the paper suite's cells climb.
    "paper_suite_success_fraction": (">", 0.899),
}


def meets(value: float, op: str, goal: float) -> bool:
    return value < goal if op == "<" else value > goal


def run(names: list[str] | None = None) -> dict[str, float]:
    """Run the chosen benches (all if None) and return their merged metrics."""
    results: dict[str, float] = {}
    for name, bench in BENCHES.items():
        if names and name not in names:
            continue
        print(f"running {name} ...", file=sys.stderr, flush=True)
        results.update(bench())
    return results


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("bench/results.json"), help="JSON file to write")
    parser.add_argument("--only", nargs="*", choices=sorted(BENCHES), help="run only these benches")
    parser.add_argument("--strict", action="store_true", help="exit 1 if a target is missed")
    args = parser.parse_args()

    results = run(args.only)
    import numpy
    import pybullet

    verdicts = {
        key: {"target": f"{op} {goal:g}", "met": meets(results[key], op, goal)}
        for key, (op, goal) in TARGETS.items()
        if key in results
    }
    document = {
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            "numpy": numpy.__version__,
            "pybullet_api": pybullet.getAPIVersion(),
        },
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "results": results,
        "targets": verdicts,
    }
    atomic_write_text(args.out, json.dumps(document, indent=2) + "\n")

    width = max(len(k) for k in results)
    print(f"{'metric':<{width}}  {'median':>12}  target")
    for key, value in results.items():
        verdict = ""
        if key in verdicts:
            verdict = f"{verdicts[key]['target']}  {'ok' if verdicts[key]['met'] else 'MISSED'}"
        print(f"{key:<{width}}  {value:>12.2f}  {verdict}")
    print(f"wrote {args.out}", file=sys.stderr)
    missed = [k for k, v in verdicts.items() if not v["met"]]
    return 1 if (args.strict and missed) else 0


if __name__ == "__main__":
    sys.exit(main())
