"""Writing a footstep plan: `plan.json`, `trajectory.npz`, `summary.md` and an optional GIF.

The format (DESIGN.md "Artifacts") is documented field by field in `docs/plan_format.md`;
`trajectory.npz` alone, with PyBullet, the URDF and the terrain file, is enough to replay the
climb open-loop (paper footnote 11).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb.artifacts import atomic_save_npz, atomic_write_text, display_path, sha256_file, write_artifact
from quadclimb.config import TerrainConfig
from quadclimb.highlevel.mdp import plan_info
from quadclimb.highlevel.planner import PlanResult
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.robot import load_robot

PLAN_KIND = "footstep_plan"


def trajectory_arrays(result: PlanResult, world_settings, terrain_friction: float) -> dict[str, np.ndarray]:
    root = result.root.compact
    outcomes = [t.info["record"].outcome for t in result.best.transitions]
    empty12 = np.zeros((0, 12))
    q_target = np.concatenate([o.targets for o in outcomes]) if outcomes else empty12
    base_pos = np.concatenate([o.base_positions for o in outcomes]) if outcomes else np.zeros((0, 3))
    q = np.concatenate([o.joint_positions for o in outcomes]) if outcomes else empty12
    index = np.concatenate([np.full(o.control_steps, k) for k, o in enumerate(outcomes)]) if outcomes else np.zeros(0, int)
    s = world_settings
    return {
        "joint_names": np.array(load_robot().joint_names),
        "q0": root.q,
        "qdot0": root.qdot,
        "base_pos0": root.base_pos,
        "base_quat0": root.base_quat,
        "base_lin_vel0": root.base_lin_vel,
        "base_ang_vel0": root.base_ang_vel,
        "targets0": root.targets,
        "q_target": q_target,
        "base_pos": base_pos,
        "q": q,
        "footstep_index": index.astype(np.int64),
        "sim_timestep": np.float64(s.timestep),
        "steps_per_control": np.int64(s.steps_per_control),
        "servo_force": np.float64(s.servo_force),
        "servo_max_velocity": np.float64(s.servo_max_velocity),
        "position_gain": np.float64(s.position_gain),
        "velocity_gain": np.float64(s.velocity_gain),
        "foot_friction": np.float64(s.foot_friction),
        "link_friction": np.float64(s.link_friction),
        "terrain_friction": np.float64(terrain_friction),
    }


def discounted_return(result: PlanResult) -> float:
    return float(result.best.g)


def write_plan(
    result: PlanResult,
    out_dir: Path,
    terrain: TerrainConfig,
    params: ControllerParams,
    prov: dict[str, Any],
    world_settings,
) -> Path:
    """Write the plan directory; returns the path of plan.json. The trajectory is written
    first and plan.json last, so a plan.json on disk always has its trajectory beside it."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arrays = trajectory_arrays(result, world_settings, terrain.friction)
    trajectory = atomic_save_npz(out_dir / "trajectory.npz", **arrays)

    footsteps, row = [], 0
    for transition in result.best.transitions:
        info = plan_info(transition)
        steps = transition.info["record"].outcome.control_steps
        info["control_rows"] = [row, row + steps]
        row += steps
        footsteps.append(info)
    final = result.best.state
    payload = {
        "obstacle": {"name": terrain.name, "path": display_path(terrain.path), "sha256": terrain.sha256},
        "success": bool(result.success),
        "footsteps": footsteps,
        "totals": {
            "footsteps": len(footsteps),
            "sim_time_s": float(final.sim_time),
            "discounted_return": discounted_return(result),
            "planning_wall_s": round(result.wall_s, 2),
            "moves_simulated": result.moves_simulated,
            "beam_width": result.width,
            "stop_reason": result.search.stop_reason,
        },
        "final_state": {
            "base_pos": final.omega[:3],
            "rpy": final.omega[3:6],
            "feet": final.feet,
            "cg": final.cg,
        },
        "trajectory": trajectory.name,
        "trajectory_sha256": sha256_file(trajectory),
        "settings": dataclasses.asdict(result.settings),
        "params": {**params.to_dict(), "pitch_weight": params.pitch_weight},
    }
    atomic_write_text(out_dir / "summary.md", summary_markdown(payload))
    return write_artifact(out_dir / "plan.json", PLAN_KIND, payload, prov)


def summary_markdown(payload: dict[str, Any]) -> str:
    t = payload["totals"]
    lines = [
        f"# Footstep plan: {payload['obstacle']['name']}",
        "",
        f"- goal reached: **{'yes' if payload['success'] else 'no'}** ({t['stop_reason']})",
        f"- footsteps: {t['footsteps']}, simulated climb time {t['sim_time_s']:.1f} s",
        f"- discounted return {t['discounted_return']:.2f}; beam width {t['beam_width']}; "
        f"{t['moves_simulated']} moves simulated in {t['planning_wall_s']:.1f} s of planning",
        "",
        "| # | foot | offset dx, dy (m) | target x, y, z (m) | status | time (s) | reward | progress | time cost |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for k, f in enumerate(payload["footsteps"]):
        dx, dy = f["offset"]
        x, y, z = f["target"]
        parts = f["reward_parts"]
        lines.append(
            f"| {k} | {f['foot']} | {dx:+.3f}, {dy:+.3f} | {x:.3f}, {y:.3f}, {z:.3f} | {f['status']} | "
            f"{f['duration_s']:.2f} | {f['reward']:+.2f} | {parts['progress']:+.2f} | {parts['time']:+.2f} |"
        )
    return "\n".join(lines) + "\n"


def render_plan_gif(out_dir: Path, plan_json: Path) -> Path:
    """The plan replayed open-loop, to `climb.gif` (what a person would show)."""
    from quadclimb.highlevel.replay import load_plan, replay, save_replay_media

    plan = load_plan(plan_json)
    from quadclimb.config import load_terrain, resolve_obstacle

    cfg = load_terrain(resolve_obstacle(plan.obstacle_path))
    result = replay(plan, cfg, frame_every=8)
    save_replay_media(result, gif=out_dir / "climb.gif")
    return out_dir / "climb.gif"
