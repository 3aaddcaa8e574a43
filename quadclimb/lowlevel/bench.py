"""Speed of the single-foot move, for `make bench` (never asserted in tests).

- `controller_overhead`: over a set of real moves, the wall time spent outside `stepSimulation`
  (controller, kinematics, contact checks, bookkeeping) as a fraction of the raw simulation time.
  The issue's target is at most 50%.
- `rollouts_per_s`: single-foot-move rollouts per second through the policy search's executors on
  1 and 2 worker processes (worlds built and start states cached before timing, as in a search).
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from quadclimb.lowlevel.params import DEFAULT_INITIAL, ControllerParams
from quadclimb.lowlevel.rollout import WorldPool, evaluate, run_task_move
from quadclimb.lowlevel.tasks import load_tasks
from quadclimb.parallel import make_executor
from quadclimb.robot import PACKAGE_ROOT
from quadclimb.scenarios import make_scenarios

TASKS = PACKAGE_ROOT / "configs" / "lowlevel" / "tasks.yaml"


def controller_overhead(params: ControllerParams = DEFAULT_INITIAL, tasks_path: Path = TASKS, repeats: int = 3) -> dict[str, float]:
    """Median over repeats of (wall in moves - wall in stepSimulation) / wall in stepSimulation,
    and the per-control-step costs behind it."""
    tasks = load_tasks(tasks_path)
    scenario = make_scenarios(0, 1)[0]
    pool = WorldPool()
    ratios, controller_us, sim_us = [], [], []
    try:
        for t in tasks:  # build worlds and cache start states outside the timing
            pool.start(t, scenario)
        for _ in range(repeats):
            total = sim = 0.0
            control_steps = 0
            for t in tasks:
                world = pool.start(t, scenario)
                original = world.control_step
                spent = [0.0]

                def timed_control_step(original=original, spent=spent) -> None:
                    start = time.perf_counter()
                    original()
                    spent[0] += time.perf_counter() - start

                world.control_step = timed_control_step  # instance attribute shadows the method
                try:
                    start = time.perf_counter()
                    outcome = run_task_move(pool, t, params, scenario)
                    total += time.perf_counter() - start
                finally:
                    del world.control_step
                sim += spent[0]
                control_steps += outcome.control_steps
            ratios.append((total - sim) / sim)
            controller_us.append(1e6 * (total - sim) / control_steps)
            sim_us.append(1e6 * sim / control_steps)
    finally:
        pool.close()
    return {
        "move_overhead_fraction_of_sim": statistics.median(ratios),
        "move_controller_us_per_control_step": statistics.median(controller_us),
        "move_sim_us_per_control_step": statistics.median(sim_us),
    }


def rollouts_per_second(workers: int, params: ControllerParams = DEFAULT_INITIAL, tasks_path: Path = TASKS, repeats: int = 3) -> float:
    tasks = load_tasks(tasks_path)
    scenarios = make_scenarios(0, 2)
    rates = []
    with make_executor(workers) as executor:
        evaluate(params, tasks, scenarios, executor)  # warm-up: worlds and start states
        for _ in range(repeats):
            start = time.perf_counter()
            results = evaluate(params, tasks, scenarios, executor)
            rates.append(len(results) / (time.perf_counter() - start))
    return statistics.median(rates)


def bench_lowlevel() -> dict[str, float]:
    results = controller_overhead()
    for workers in (1, 2):
        results[f"rollouts_per_s_{workers}_workers"] = rollouts_per_second(workers)
    return results
