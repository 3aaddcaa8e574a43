"""Record every single-foot move an exhaustive beam search simulates, and say what feasibility
screens and early ends could save (issue 10: choose them from measurements).

    .venv/bin/python scripts/measure_moves.py --obstacle step2_6cm --out runs/moves-step2_6cm.npz
    .venv/bin/python scripts/measure_moves.py --obstacle step2_6cm --summarize runs/moves-step2_6cm.npz

Plans with the shipped artifacts exactly as `quadclimb plan` does (width 10, no screening) and
saves, per simulated move: the parent state (Ω, feet, CG), the action (foot, target), the
outcome (status, duration) and its per-control-step traces (foot distance to goal, support
margin ξ, roll, pitch), flattened with per-move offsets. Traces of one move are
`trace[offsets[i]:offsets[i+1]]`.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np

from quadclimb.artifacts import atomic_save_npz
from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.highlevel import planner
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.mdp import PlannerSettings
from quadclimb.highlevel.planner import plan_footsteps
from quadclimb.highlevel.value import load_value
from quadclimb.kinematics import body_frame_feet, get_kinematics
from quadclimb.lowlevel.params import load_params
from quadclimb.parallel import make_executor
from quadclimb.resources import configs_dir
from quadclimb.robot import load_robot
from quadclimb.terrain import Terrain


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--obstacle", required=True)
    parser.add_argument("--out", type=Path, help="record: the .npz to write")
    parser.add_argument("--summarize", type=Path, help="instead of planning, summarize this recording")
    parser.add_argument("--beam-width", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    terrain = load_terrain(resolve_obstacle(args.obstacle))
    if args.summarize is not None:
        summarize(np.load(args.summarize), Terrain.from_config(terrain))
        return
    if args.out is None:
        parser.error("--out is required to record")

    params = load_params(configs_dir() / "params" / "lowlevel.yaml")
    value = load_value(configs_dir() / "params" / "value.yaml", FEATURE_NAMES)
    kin = get_kinematics(load_robot())
    records: list[tuple] = []
    original = planner.run_expand_jobs

    def recording(executor, jobs, progress=None):
        results = original(executor, jobs, progress)
        for job, t in zip(jobs, results):
            records.append((job, t))
        return results

    planner.run_expand_jobs = recording
    with make_executor(args.workers) as executor:
        result = plan_footsteps(terrain, params, value.value, executor, width=args.beam_width, settings=PlannerSettings())
    print(f"{args.obstacle}: success {result.success}, {result.moves_simulated} moves, {result.wall_s:.1f} s")

    cols: dict[str, list] = {k: [] for k in ("omega", "feet", "cg", "foot", "target", "status", "duration", "steps")}
    traces: dict[str, list] = {k: [] for k in ("foot_error", "xi", "roll", "pitch")}
    offsets = [0]
    for job, t in records:
        state, action, outcome = job.state, job.action, t.info["record"].outcome
        cols["omega"].append(state.omega)
        cols["feet"].append(state.feet)
        cols["cg"].append(state.cg)
        cols["foot"].append(action.foot)
        cols["target"].append(action.target)
        cols["status"].append(outcome.status)
        cols["duration"].append(outcome.duration)
        cols["steps"].append(outcome.control_steps)
        omega = np.column_stack([outcome.base_positions, outcome.body_rpy, outcome.joint_positions])
        feet = np.array([kin.foot_positions(o)[action.foot] for o in omega]) if len(omega) else np.zeros((0, 3))
        traces["foot_error"].append(np.linalg.norm(feet - np.array(action.target), axis=1))
        traces["xi"].append(outcome.support_margin_trace)
        traces["roll"].append(outcome.body_rpy[:, 0])
        traces["pitch"].append(outcome.body_rpy[:, 1])
        offsets.append(offsets[-1] + outcome.control_steps)
    atomic_save_npz(
        args.out,
        **{k: np.array(v) for k, v in cols.items()},
        **{k: np.concatenate(v) for k, v in traces.items()},
        offsets=np.array(offsets),
        goal_x=np.array(terrain.goal_x),
    )
    print(f"wrote {args.out}: {len(records)} moves")


def _inradius(p: np.ndarray) -> float:
    """m: radius of the largest circle in the triangle p (3, 2): the best support margin any CG
    position could have on those three feet."""
    a, b, c = p
    sides = np.linalg.norm(b - c) + np.linalg.norm(a - c) + np.linalg.norm(a - b)
    area = abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) / 2
    return 2 * area / sides


def _height_step_near(terrain: Terrain, xy: np.ndarray, radius: float) -> float:
    """m: the largest terrain height difference between `xy` and 8 points `radius` around it."""
    angles = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    ring = np.column_stack([xy[0] + radius * np.cos(angles), xy[1] + radius * np.sin(angles)])
    return float(np.max(np.abs(terrain.height(ring) - terrain.height(xy[None, :2])[0])))


def summarize(d, terrain: Terrain) -> None:
    """What each candidate rule would remove: failed moves (good), reached moves (plan-changing)."""
    status, offsets, dt = d["status"], d["offsets"], 1.0 / 60.0
    reached = status == "reached"
    n = len(status)
    print(f"{n} moves: {dict(Counter(status.tolist()))}")
    print(f"simulated {d['duration'].sum():.1f} s, of which failed moves {d['duration'][~reached].sum():.1f} s")
    kin = get_kinematics(load_robot())
    screens: dict[str, np.ndarray] = {}
    no_ik = np.zeros(n, dtype=bool)
    for i in range(n):
        body = body_frame_feet(kin, d["omega"][i], np.array([d["target"][i]]))
        try:
            kin.leg_ik_batch([int(d["foot"][i])], body, True)
        except ValueError:
            no_ik[i] = True
    screens["no IK within limits from the start pose"] = no_ik
    inradius = np.array([_inradius(d["feet"][i][[j for j in range(4) if j != d["foot"][i]], :2]) for i in range(n)])
    for mm in (10, 20, 30):
        screens[f"support triangle inradius < {mm} mm"] = inradius < mm / 1000
    for mm in (4, 8):
        near = np.array([_height_step_near(terrain, d["target"][i][:2], mm / 1000) > 0.005 for i in range(n)])
        screens[f"a >5 mm height step within {mm} mm of the target"] = near
    print(f"support triangle inradius of reached moves: min {inradius[reached].min() * 1e3:.1f} mm")
    for name, hit in screens.items():
        print(f"screen {name}: removes {np.sum(hit & ~reached)} failed, {np.sum(hit & reached)} reached moves")
    fe = d["foot_error"]
    for window_s in (0.5, 1.0, 1.5, 2.0):
        w = int(round(window_s / dt))
        for progress_mm in (1, 2, 5):
            cut_ok = cut_failed = 0
            saved = 0.0
            for i in range(n):
                best = np.minimum.accumulate(fe[offsets[i]:offsets[i + 1]])
                if len(best) <= w:
                    continue
                stall = np.flatnonzero(best[w:] > best[:-w] - progress_mm / 1000)
                if len(stall):
                    if reached[i]:
                        cut_ok += 1
                    else:
                        cut_failed += 1
                        saved += (len(best) - stall[0] - w) * dt
            print(f"early end: foot not {progress_mm} mm closer in {window_s} s: ends {cut_failed} failed moves "
                  f"({saved:.1f} s saved) and {cut_ok} reached ones")


if __name__ == "__main__":
    main()
