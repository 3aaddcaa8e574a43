"""Footstep plans on disk: writing `plan.json`, `trajectory.npz` and `summary.md`, and reading
them back with every check a replay relies on (`load_plan`), including finding the terrain a
plan was made on (`check_terrain`).

The format (DESIGN.md "Artifacts") is documented field by field in `docs/plan_format.md`;
`trajectory.npz` alone, with PyBullet, the URDF and the terrain file, is enough to replay the
climb open-loop (paper footnote 11).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb.artifacts import (
    ArtifactError,
    atomic_save_npz,
    atomic_write_text,
    display_path,
    load_npz,
    read_artifact,
    sha256_file,
    write_artifact,
)
from quadclimb.config import TerrainConfig, load_terrain, resolve_obstacle
from quadclimb.highlevel.mdp import plan_info
from quadclimb.highlevel.planner import PlanResult
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.robot import N_JOINTS, PACKAGE_ROOT, load_robot
from quadclimb.schema import ConfigError
from quadclimb.sim import CompactState, SimSettings, quaternions_from_rpy

PLAN_KIND = "footstep_plan"

REQUIRED_PAYLOAD = (
    "obstacle",
    "success",
    "footsteps",
    "totals",
    "final_state",
    "trajectory",
    "trajectory_sha256",
    "settings",
    "params",
)
_FINAL_STATE_SHAPES = {"base_pos": (3,), "rpy": (3,), "feet": (4, 3), "cg": (3,)}

# trajectory.npz: array name -> shape, "N" the number of control rows (docs/plan_format.md).
TRAJECTORY_SHAPES: dict[str, tuple[int | str, ...]] = {
    "joint_names": (N_JOINTS,),
    "q0": (N_JOINTS,),
    "qdot0": (N_JOINTS,),
    "base_pos0": (3,),
    "base_quat0": (4,),
    "base_lin_vel0": (3,),
    "base_ang_vel0": (3,),
    "targets0": (N_JOINTS,),
    "q_target": ("N", N_JOINTS),
    "base_pos": ("N", 3),
    "q": ("N", N_JOINTS),
    "footstep_index": ("N",),
    "sim_timestep": (),
    "steps_per_control": (),
    "servo_force": (),
    "servo_max_velocity": (),
    "position_gain": (),
    "velocity_gain": (),
    "foot_friction": (),
    "terrain_friction": (),
    "link_friction": (),
}
# Arrays of newer plans, checked when present: plans written before them still load.
OPTIONAL_TRAJECTORY_SHAPES: dict[str, tuple[int | str, ...]] = {
    "base_quat": ("N", 4),  # xyzw, measured after each control row (DESIGN.md "Artifacts")
}
# npz scalar -> sim.SimSettings field; the other SimSettings fields keep their defaults.
SIM_SETTING_ARRAYS = {
    "sim_timestep": "timestep",
    "steps_per_control": "steps_per_control",
    "servo_force": "servo_force",
    "servo_max_velocity": "servo_max_velocity",
    "position_gain": "position_gain",
    "velocity_gain": "velocity_gain",
    "foot_friction": "foot_friction",
    "link_friction": "link_friction",
}


# --------------------------------------------------------------------------------------------
# Loading


@dataclass(frozen=True, eq=False)
class LoadedPlan:
    """A validated plan: the plan.json document and the trajectory.npz arrays (read-only).

    Build with `load_plan`; every field and array has been checked there."""

    plan_json: Path
    document: dict[str, Any]
    arrays: Mapping[str, np.ndarray]
    trajectory_path: Path

    @property
    def obstacle_name(self) -> str:
        return self.document["obstacle"]["name"]

    @property
    def obstacle_sha256(self) -> str:
        return self.document["obstacle"]["sha256"]

    @property
    def obstacle_path(self) -> Path:
        """The terrain file the replay uses by default: the first existing candidate whose
        hash matches (see `default_terrain_path`), else the path recorded in the plan."""
        try:
            return default_terrain_path(self)
        except ArtifactError:
            return Path(self.document["obstacle"]["path"])

    @property
    def n_rows(self) -> int:
        """Control rows in the trajectory (N)."""
        return int(self.arrays["q_target"].shape[0])

    @property
    def footstep_rows(self) -> list[tuple[int, int]]:
        """[start, stop) control rows of each footstep, in order."""
        return [(int(f["control_rows"][0]), int(f["control_rows"][1])) for f in self.document["footsteps"]]

    @property
    def planned_success(self) -> bool:
        """Whether the planner's own simulation reached the goal."""
        return bool(self.document["success"])

    @property
    def final_state(self) -> dict[str, np.ndarray]:
        """The planner's measured end state: base_pos (3,) m, rpy (3,) rad, feet (4, 3) m, cg (3,) m."""
        return {k: np.asarray(self.document["final_state"][k], dtype=float) for k in _FINAL_STATE_SHAPES}

    @property
    def sim_settings(self) -> SimSettings:
        """The `sim.SimSettings` the planner simulated with (recorded fields; defaults for the rest)."""
        values = {f: self.arrays[k].item() for k, f in SIM_SETTING_ARRAYS.items()}
        values["steps_per_control"] = int(values["steps_per_control"])
        return SimSettings(**values)

    @property
    def terrain_friction(self) -> float:
        return float(self.arrays["terrain_friction"])

    @property
    def initial_state(self) -> CompactState:
        """The planner's root state as a `sim.CompactState` (time 0)."""
        a = self.arrays
        return CompactState(
            base_pos=a["base_pos0"],
            base_quat=a["base_quat0"],
            base_lin_vel=a["base_lin_vel0"],
            base_ang_vel=a["base_ang_vel0"],
            q=a["q0"],
            qdot=a["qdot0"],
            targets=a["targets0"],
            time=0.0,
        )


def _require_mapping(file: Path, value: Any, key: str, what: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ArtifactError(file, key, what)
    return value


def _check_payload(path: Path, doc: dict[str, Any]) -> None:
    """The plan.json fields the replay relies on, with their types and shapes."""
    for key in REQUIRED_PAYLOAD:
        if key not in doc:
            raise ArtifactError(path, key, "this key to be present (a footstep_plan payload key)")
    obstacle = _require_mapping(path, doc["obstacle"], "obstacle", "a mapping {name, path, sha256}")
    for key in ("name", "path", "sha256"):
        if not isinstance(obstacle.get(key), str) or not obstacle[key]:
            raise ArtifactError(path, f"obstacle.{key}", "a non-empty string")
    if not isinstance(doc["success"], bool):
        raise ArtifactError(path, "success", f"true or false, got {doc['success']!r}")
    if not isinstance(doc["footsteps"], list):
        raise ArtifactError(path, "footsteps", "a list of footstep records")
    for k, step in enumerate(doc["footsteps"]):
        step = _require_mapping(path, step, f"footsteps[{k}]", "a mapping (one footstep record)")
        rows = step.get("control_rows")
        two_ints = isinstance(rows, list) and len(rows) == 2 and all(
            isinstance(r, int) and not isinstance(r, bool) for r in rows
        )
        if not two_ints:
            raise ArtifactError(path, f"footsteps[{k}].control_rows", "[start, stop) as two integers")
    _require_mapping(path, doc["totals"], "totals", "a mapping")
    _require_mapping(path, doc["settings"], "settings", "a mapping (the PlannerSettings)")
    _require_mapping(path, doc["params"], "params", "a mapping (the controller parameters)")
    final = _require_mapping(path, doc["final_state"], "final_state", "a mapping {base_pos, rpy, feet, cg}")
    for key, shape in _FINAL_STATE_SHAPES.items():
        try:
            value = np.asarray(final.get(key), dtype=float)
        except (TypeError, ValueError):
            value = np.zeros(0)
        if value.shape != shape or not np.all(np.isfinite(value)):
            raise ArtifactError(path, f"final_state.{key}", f"{shape} finite numbers")
    name = doc["trajectory"]
    # Only a bare file name: the trajectory lives beside plan.json, never elsewhere.
    if not isinstance(name, str) or not name or Path(name).name != name or name in (".", ".."):
        raise ArtifactError(path, "trajectory", f"a file name in the plan's directory, got {name!r}")
    sha = doc["trajectory_sha256"]
    if not (isinstance(sha, str) and len(sha) == 64):
        raise ArtifactError(path, "trajectory_sha256", "a 64-digit hex sha256")


def _check_arrays(npz: Path, arrays: dict[str, np.ndarray]) -> None:
    n = arrays["q_target"].shape[0] if arrays["q_target"].ndim == 2 else None
    optional = {k: spec for k, spec in OPTIONAL_TRAJECTORY_SHAPES.items() if k in arrays}
    for key, spec in {**TRAJECTORY_SHAPES, **optional}.items():
        a = arrays[key]
        shape = tuple(n if d == "N" else d for d in spec)
        if a.shape != shape:
            where = f" (N = {n} rows from q_target)" if "N" in spec and key != "q_target" else ""
            raise ArtifactError(npz, key, f"shape {tuple(spec)}{where}, got {a.shape}")
        if key == "joint_names":
            if a.dtype.kind != "U":
                raise ArtifactError(npz, key, f"an array of strings, got dtype {a.dtype}")
            continue
        if key in ("footstep_index", "steps_per_control"):
            if a.dtype.kind not in "iu":
                raise ArtifactError(npz, key, f"integers, got dtype {a.dtype}")
            continue
        if a.dtype.kind not in "fiu" or not np.all(np.isfinite(a)):
            raise ArtifactError(npz, key, "finite numbers")
    names = [str(v) for v in arrays["joint_names"]]
    urdf = list(load_robot().joint_names)
    if names != urdf:
        raise ArtifactError(npz, "joint_names", f"the URDF's joint order {urdf}, got {names}")
    quat_norm = float(np.linalg.norm(arrays["base_quat0"]))
    if abs(quat_norm - 1.0) > 1e-6:
        raise ArtifactError(npz, "base_quat0", f"a unit quaternion (xyzw), got norm {quat_norm:.6g}")


def _check_rows(path: Path, doc: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
    """Footstep records and `footstep_index` must split the N rows the same way."""
    n = arrays["q_target"].shape[0]
    index = arrays["footstep_index"]
    row = 0
    for k, step in enumerate(doc["footsteps"]):
        start, stop = step["control_rows"]
        if start != row or stop < start or stop > n:
            raise ArtifactError(path, f"footsteps[{k}].control_rows",
                                f"[{row}, stop <= {n}) continuing the previous footstep, got [{start}, {stop}]")
        if not np.all(index[start:stop] == k):
            raise ArtifactError(path, f"footsteps[{k}].control_rows",
                                f"rows whose footstep_index is {k} in trajectory.npz")
        row = stop
    if row != n:
        raise ArtifactError(path, "footsteps", f"control rows covering all {n} trajectory rows, got {row}")


def load_plan(plan_json: str | os.PathLike) -> LoadedPlan:
    """Read and validate a plan directory's `plan.json` and its `trajectory.npz`.

    Checks, each failure an `ArtifactError` (one line naming file, key and what was expected):
    syntax, schema version, kind `footstep_plan` and provenance (`artifacts.read_artifact`); the
    payload keys the replay uses; the trajectory file's sha256 against `trajectory_sha256`; that
    the npz is readable without pickle and holds every array of `TRAJECTORY_SHAPES` with those
    shapes (N rows consistent), finite values, the URDF's joint names in order, a unit quaternion,
    simulator settings `sim.SimSettings` accepts; and that the footsteps' `control_rows` tile the
    N rows as `footstep_index` does.
    """
    path = Path(plan_json)
    doc = read_artifact(path, PLAN_KIND)
    _check_payload(path, doc)
    npz = path.parent / doc["trajectory"]
    if not npz.is_file():
        raise ArtifactError(npz, "<file>", f"the trajectory file that {path.name} names (no such file)")
    # The hash first: a plan must replay exactly the trajectory it was written with.
    digest = sha256_file(npz)
    if digest != doc["trajectory_sha256"]:
        raise ArtifactError(npz, "sha256",
                            f"{doc['trajectory_sha256'][:16]}... recorded in {path.name}, got {digest[:16]}... "
                            "(the trajectory was changed or replaced)")
    arrays = load_npz(npz, required=tuple(TRAJECTORY_SHAPES))
    _check_arrays(npz, arrays)
    _check_rows(path, doc, arrays)
    for a in arrays.values():
        a.setflags(write=False)
    plan = LoadedPlan(plan_json=path, document=doc, arrays=arrays, trajectory_path=npz)
    try:
        plan.sim_settings
    except ValueError as exc:  # SimSettings validation: non-positive timestep, force, ...
        raise ArtifactError(npz, "<sim settings>", f"valid simulator settings ({exc})") from None
    return plan


# --------------------------------------------------------------------------------------------
# The terrain a plan was made on


def _terrain_candidates(plan: LoadedPlan) -> list[Path]:
    """Where the plan's terrain may be, in order: the recorded path (as given, else a shipped
    name), relative to the repository or to the plan's directory, the provenance's
    (repository-relative) path, and the shipped obstacle of the recorded name."""
    doc = plan.document
    recorded = [doc["obstacle"]["path"]]
    prov_path = doc.get("provenance", {}).get("configs", {}).get("obstacle", {})
    if isinstance(prov_path, Mapping) and isinstance(prov_path.get("path"), str):
        recorded.append(prov_path["path"])
    out: list[Path] = []
    for text in recorded:
        try:
            out.append(resolve_obstacle(text))
        except ConfigError:
            pass
        if not Path(text).is_absolute():
            out += [PACKAGE_ROOT / text, plan.plan_json.parent / text]
    try:
        out.append(resolve_obstacle(plan.obstacle_name))
    except ConfigError:
        pass
    seen, unique = set(), []
    for p in out:
        key = p.resolve() if p.exists() else p
        if key not in seen and p.is_file():
            seen.add(key)
            unique.append(p.resolve())
    return unique


def wrong_terrain(plan: LoadedPlan, terrain: Path, got: str) -> ArtifactError:
    return ArtifactError(
        terrain,
        "sha256",
        f"{plan.obstacle_sha256[:16]}..., the terrain {plan.obstacle_name!r} that {plan.plan_json} "
        f"was planned on, got {got[:16]}... (a replay refuses a different terrain)",
    )


def default_terrain_path(plan: LoadedPlan) -> Path:
    """The plan's own terrain file: the first candidate (`_terrain_candidates`) whose sha256 is
    the recorded one. ArtifactError when none exists or none matches."""
    candidates = _terrain_candidates(plan)
    for p in candidates:
        if sha256_file(p) == plan.obstacle_sha256:
            return p
    if candidates:
        raise wrong_terrain(plan, candidates[0], sha256_file(candidates[0]))
    raise ArtifactError(plan.plan_json, "obstacle.path",
                        f"an existing terrain file (recorded {plan.document['obstacle']['path']!r}); "
                        "give the terrain file explicitly")


def check_terrain(plan: LoadedPlan, terrain_path: str | os.PathLike | None = None) -> TerrainConfig:
    """Load the terrain to replay on: `terrain_path` (a file or a shipped obstacle name, resolved
    with `config.resolve_obstacle`), or by default the plan's recorded obstacle
    (`default_terrain_path`). Its file sha256 must equal the plan's `obstacle.sha256`, else
    ArtifactError naming the obstacle; a bad terrain file raises `config.ConfigError`."""
    path = default_terrain_path(plan) if terrain_path is None else resolve_obstacle(terrain_path)
    digest = sha256_file(path)
    if digest != plan.obstacle_sha256:
        raise wrong_terrain(plan, path, digest)
    return load_terrain(path)


# --------------------------------------------------------------------------------------------
# Writing



def trajectory_arrays(result: PlanResult, world_settings, terrain_friction: float) -> dict[str, np.ndarray]:
    root = result.root.compact
    outcomes = [t.info["record"].outcome for t in result.best.transitions]
    empty12 = np.zeros((0, 12))
    q_target = np.concatenate([o.targets for o in outcomes]) if outcomes else empty12
    base_pos = np.concatenate([o.base_positions for o in outcomes]) if outcomes else np.zeros((0, 3))
    q = np.concatenate([o.joint_positions for o in outcomes]) if outcomes else empty12
    rpy = np.concatenate([o.body_rpy for o in outcomes]) if outcomes else np.zeros((0, 3))
    index = np.concatenate([np.full(o.control_steps, k) for k, o in enumerate(outcomes)]) if outcomes else np.zeros(0, int)
    return {
        **start_arrays(root),
        "q_target": q_target,
        "base_pos": base_pos,
        "base_quat": quaternions_from_rpy(rpy),
        "q": q,
        "footstep_index": index.astype(np.int64),
        **world_setting_arrays(world_settings, world_settings.link_friction, terrain_friction),
    }


def start_arrays(root: CompactState) -> dict[str, np.ndarray]:
    """The trajectory.npz arrays of the state a replay starts from (DESIGN.md), and the joint
    order of every joint array."""
    return {
        "joint_names": np.array(load_robot().joint_names),
        "q0": root.q,
        "qdot0": root.qdot,
        "base_pos0": root.base_pos,
        "base_quat0": root.base_quat,
        "base_lin_vel0": root.base_lin_vel,
        "base_ang_vel0": root.base_ang_vel,
        "targets0": root.targets,
    }


def world_setting_arrays(s: SimSettings, link_friction: float, terrain_friction: float) -> dict[str, np.ndarray]:
    """The trajectory.npz arrays of the simulator settings a replay needs (DESIGN.md)."""
    return {
        "sim_timestep": np.float64(s.timestep),
        "steps_per_control": np.int64(s.steps_per_control),
        "servo_force": np.float64(s.servo_force),
        "servo_max_velocity": np.float64(s.servo_max_velocity),
        "position_gain": np.float64(s.position_gain),
        "velocity_gain": np.float64(s.velocity_gain),
        "foot_friction": np.float64(s.foot_friction),
        "link_friction": np.float64(link_friction),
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
            # (10,) or (10, 30): a second, wider search ran because the first dead-ended
            "beam_widths_searched": list(result.widths_searched or (result.width,)),
            "stop_reason": result.search.stop_reason,
            # What the planner simulated and what it spared (issue 10): seconds of simulated
            # motion over all moves, their statuses (early ends among the failures), placements
            # screened out by kind and left unsimulated by the lazy expansion.
            "planner": "exhaustive" if result.settings.lookahead is None else "screened",
            "moves_simulated_s": round(result.simulated_s, 3),
            "move_outcomes": dict(sorted(result.move_outcomes.items())),
            "placements_screened": dict(sorted(result.screened.items())),
            "placements_skipped": result.skipped,
            # runs of reached moves in perturbed copies of the world (`perturbed_worlds`),
            # beside `moves_simulated`; their seconds are in `moves_simulated_s`
            "perturbed_moves": result.perturbed_moves,
            # the perturbed worlds asked for, when no plan had every move succeed in them and
            # this plan was searched again without (`settings` are that search's); else null
            "perturbed_fallback_from": result.perturbed_fallback_from,
            # the slip tolerance asked for (m), when no plan kept every support foot within it
            # and this plan was searched again at the default (`settings` are that search's)
            "slip_fallback_from": result.slip_fallback_from,
            # moves a search with a margin given up took over from the searches before it,
            # simulated to the same end there (`planner.carries_over`); not in `moves_simulated`
            "moves_carried": result.moves_carried,
            # reached moves never run in the perturbed worlds, since they could not enter the
            # beam (counted `reached` in `move_outcomes`)
            "perturbed_unjudged": result.perturbed_unjudged,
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
        "params": params.to_record(),
    }
    atomic_write_text(out_dir / "summary.md", summary_markdown(payload))
    return write_artifact(out_dir / "plan.json", PLAN_KIND, payload, prov)


def _spared(totals: dict[str, Any]) -> str:
    """The screened planner's savings for the summary (older plans do not record them)."""
    if totals.get("planner") != "screened":
        return ""
    screened = sum(totals["placements_screened"].values())
    perturbed = totals.get("perturbed_moves", 0)
    also = f"; {perturbed} runs of reached moves in perturbed worlds" if perturbed else ""
    if totals.get("slip_fallback_from"):
        also += f"; no plan whose support feet all drift under {1000 * totals['slip_fallback_from']:g} mm, so searched at the default"
    if totals.get("perturbed_fallback_from"):
        also += f"; no plan whose moves all succeed in {totals['perturbed_fallback_from']} perturbed worlds, so searched without"
    return f" ({screened} placements screened out, {totals['placements_skipped']} left unsimulated{also})"


def _widened(totals: dict[str, Any]) -> str:
    widths = totals.get("beam_widths_searched", [totals["beam_width"]])
    if len(widths) < 2:
        return ""
    return " (" + ", then ".join(f"width {w}" for w in widths[:-1]) + " dead-ended: its beam emptied)"


def summary_markdown(payload: dict[str, Any]) -> str:
    t = payload["totals"]
    lines = [
        f"# Footstep plan: {payload['obstacle']['name']}",
        "",
        f"- goal reached: **{'yes' if payload['success'] else 'no'}** ({t['stop_reason']})",
        f"- footsteps: {t['footsteps']}, simulated climb time {t['sim_time_s']:.1f} s",
        f"- discounted return {t['discounted_return']:.2f}; beam width {t['beam_width']}{_widened(t)}; "
        f"{t['moves_simulated']} moves simulated in {t['planning_wall_s']:.1f} s of planning"
        + _spared(t),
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


def check_plan_file(path: Path) -> str:
    """One-line summary of a plan for `quadclimb check`."""
    plan = load_plan(path)
    verdict = "reaches" if plan.planned_success else "does not reach"
    return (f"footstep plan on {plan.obstacle_name!r}: {len(plan.document['footsteps'])} footsteps, "
            f"{plan.n_rows} control rows, {verdict} the goal")
