"""Open-loop replay of a saved footstep plan (paper footnote 11).

The paper executed its gaits on the real robot open-loop: the servo angles the closed-loop
controller produced in simulation, played back in order. `replay` does the same in a FRESH
simulator: it builds a `World` of the plan's terrain with the plan's recorded simulator settings,
puts the robot in the plan's saved root state (base pose and velocities, joints and joint
velocities, servo targets), then for every control row k sets the 12 servo targets to
`q_target[k]` and runs one control step. Nothing but PyBullet, the URDF, the terrain file and
`trajectory.npz` is used; the planner's measured `base_pos` / `q` are only compared against.

What "reproduces" means. The planner restarts every footstep from a saved `CompactState`, which
drops PyBullet's contact manifolds (warm-started impulses, friction anchors; see
`sim.World.set_compact_state`); a continuous replay keeps them across footstep boundaries. The
first footstep is therefore bit-identical to the planner's, and later ones drift slightly apart
(`ReplayResult.max_base_deviation_m`, a few mm over a few moves in `tests/test_replay.py`).
`restart_contacts_at_footsteps=True` drops the contacts at the same boundaries the planner did
(from the replay's own state, so it is still open-loop) and then reproduces the planner's
measurements bit for bit: a check that the trajectory file is complete.

Success is DESIGN.md's: all four feet (kinematic foot centres) and the CG beyond goal.x, all four
feet standing on the terrain after the last row (`World.standing_feet`), |roll| and |pitch| below 15 deg, and no link other
than a foot touching the terrain at any row. `ReplayResult.reasons` names every condition that
failed.

Noise (`noise_seed`): one `numpy.random.Generator` from the seed draws, in this order, a friction
multiplier uniform in `NoiseModel.friction_range` (0.8-1.2, applied to feet and terrain, as
policy search's scenarios do) and Gaussian servo-target noise of std `NoiseModel.servo_noise_std`
(0.002 rad) for every row and joint, added to the commanded target (never accumulated). The same
seed gives a bit-identical replay.

Units: SI (m, s, rad); quaternions xyzw.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb.artifacts import ArtifactError, load_npz, read_artifact, sha256_file
from quadclimb.config import ConfigError, TerrainConfig, load_terrain, resolve_obstacle
from quadclimb.policy_search import NoiseModel
from quadclimb.robot import LEG_NAMES, N_JOINTS, PACKAGE_ROOT, load_robot

PLAN_KIND = "footstep_plan"
UPRIGHT_LIMIT_DEG = 15.0  # DESIGN.md: a climb ends standing with |roll|, |pitch| below this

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
    def sim_settings(self):
        """The `sim.SimSettings` the planner simulated with (recorded fields; defaults for the rest)."""
        from quadclimb.sim import SimSettings

        values = {f: self.arrays[k].item() for k, f in SIM_SETTING_ARRAYS.items()}
        values["steps_per_control"] = int(values["steps_per_control"])
        return SimSettings(**values)

    @property
    def terrain_friction(self) -> float:
        return float(self.arrays["terrain_friction"])

    @property
    def initial_state(self):
        """The planner's root state as a `sim.CompactState` (time 0)."""
        from quadclimb.sim import CompactState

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
    for key, spec in TRAJECTORY_SHAPES.items():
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


def _wrong_terrain(plan: LoadedPlan, terrain: Path, got: str) -> ArtifactError:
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
        raise _wrong_terrain(plan, candidates[0], sha256_file(candidates[0]))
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
        raise _wrong_terrain(plan, path, digest)
    return load_terrain(path)


# --------------------------------------------------------------------------------------------
# Success (DESIGN.md), testable without physics


def climb_failures(
    feet: np.ndarray,
    cg: np.ndarray,
    rpy: np.ndarray,
    feet_in_contact: np.ndarray,
    non_foot_touches: Mapping[str, float],
    goal_x: float,
    upright_limit_deg: float = UPRIGHT_LIMIT_DEG,
) -> list[str]:
    """Why a climb did not succeed (empty: it did). DESIGN.md's test: all four feet (4, 3) m and
    the CG (3,) m beyond `goal_x`, all four feet touching the terrain, |roll| and |pitch| of
    `rpy` (3,) rad below `upright_limit_deg`, and no non-foot link touching the terrain on the
    way (`non_foot_touches`: link name -> s of its first touch)."""
    reasons = []
    behind = [f"{LEG_NAMES[i]} x = {feet[i, 0]:.3f} m" for i in range(4) if not feet[i, 0] > goal_x]
    if behind:
        reasons.append(f"feet not beyond goal x = {goal_x:.3f} m: " + ", ".join(behind))
    if not cg[0] > goal_x:
        reasons.append(f"CG x = {cg[0]:.3f} m not beyond goal x = {goal_x:.3f} m")
    lifted = [LEG_NAMES[i] for i in range(4) if not feet_in_contact[i]]
    if lifted:
        reasons.append("feet not touching the terrain at the end: " + ", ".join(lifted))
    for name, angle in (("roll", rpy[0]), ("pitch", rpy[1])):
        deg = math.degrees(abs(float(angle)))
        if not deg < upright_limit_deg:
            reasons.append(f"|{name}| = {deg:.1f} deg, not below {upright_limit_deg:g} deg")
    for link, t in sorted(non_foot_touches.items(), key=lambda kv: kv[1]):
        reasons.append(f"non-foot link {link} touched the terrain at t = {t:.2f} s")
    return reasons


# --------------------------------------------------------------------------------------------
# Replaying


@dataclass
class ReplayResult:
    """What an open-loop replay did.

    Per-row arrays have one row per control row that was run (N, or fewer when the simulation
    went non-finite). Deviations compare with the planner's own measurements in trajectory.npz.
    """

    success: bool
    reasons: list[str]  # why it failed (climb_failures), empty on success
    planned_success: bool  # the planner's own simulation reached the goal
    final_base_pos: np.ndarray  # (3,) m
    final_rpy: np.ndarray  # (3,) rad
    final_feet: np.ndarray  # (4, 3) m kinematic foot centres
    final_cg: np.ndarray  # (3,) m
    final_feet_contact: np.ndarray  # (4,) bool
    max_base_deviation_m: float  # max over rows of |base_pos - planner's base_pos|
    max_q_deviation_rad: float  # max over rows and joints of |q - planner's q|
    final_base_deviation_m: float  # |final base_pos - planner's final_state.base_pos|
    final_feet_deviation_m: float  # max over feet of |final foot - planner's final foot|
    base_pos: np.ndarray  # (N, 3) m measured after each row
    rpy: np.ndarray  # (N, 3) rad
    q: np.ndarray  # (N, 12) rad
    commands: np.ndarray  # (N, 12) rad servo targets sent (q_target plus any noise, clipped)
    torque_fraction: np.ndarray  # (N, 12) |servo torque| in the last sim step of each row / the cap
    non_foot_touches: dict[str, float]  # link -> s of its first touch of the terrain
    control_dt: float  # s per row
    noise_seed: int | None = None
    friction_scale: float = 1.0
    servo_noise_std: float = 0.0  # rad
    frames: list[np.ndarray] = field(default_factory=list, repr=False)  # (H, W, 3) uint8
    frame_rows: list[int] = field(default_factory=list)  # rows completed when each frame was taken

    @property
    def rows(self) -> int:
        return int(self.base_pos.shape[0])

    @property
    def sim_time_s(self) -> float:
        return self.rows * self.control_dt


def replay(
    plan: LoadedPlan,
    terrain_cfg: TerrainConfig,
    noise_seed: int | None = None,
    frame_every: int = 0,
    width: int = 400,
    height: int = 300,
    *,
    noise: NoiseModel = NoiseModel(),
    restart_contacts_at_footsteps: bool = False,
) -> ReplayResult:
    """Replay the plan's servo trajectory open-loop in a fresh simulator of `terrain_cfg`.

    Args:
        plan: from `load_plan`.
        terrain_cfg: from `check_terrain`; its sha256 must be the plan's (ArtifactError).
        noise_seed: None for the nominal replay; else a seed for friction and servo-target noise
            (module docstring; magnitudes from `noise`).
        frame_every: render a frame every this many control rows (0: none), plus the first and
            last state. At 60 Hz control, 4 gives a real-time 15 fps; each 400 x 300 frame
            costs 360 kB of memory and a TinyRenderer call.
        width, height: frame size in pixels.
        restart_contacts_at_footsteps: drop contact manifolds at each footstep start as the
            planner did (module docstring); reproduces the planner's measurements exactly.
    """
    from quadclimb.kinematics import get_kinematics
    from quadclimb.sim import World

    if terrain_cfg.sha256 != plan.obstacle_sha256:
        raise _wrong_terrain(plan, terrain_cfg.path or f"<terrain {terrain_cfg.name}>", terrain_cfg.sha256)
    if frame_every < 0:
        raise ValueError(f"frame_every must be >= 0, got {frame_every}")
    a = plan.arrays
    n = plan.n_rows
    settings = plan.sim_settings
    robot = load_robot()
    kin = get_kinematics(robot)

    commands = np.array(a["q_target"], dtype=float)
    friction_scale, servo_std = 1.0, 0.0
    if noise_seed is not None:
        rng = np.random.default_rng(noise_seed)
        friction_scale = float(rng.uniform(*noise.friction_range))
        servo_std = float(noise.servo_noise_std)
        commands = commands + rng.normal(0.0, servo_std, commands.shape)
    commands = np.clip(commands, robot.lower, robot.upper)  # what set_targets sends anyway
    restarts = {start for start, _ in plan.footstep_rows[1:]} if restart_contacts_at_footsteps else set()

    base = np.empty((n, 3))
    rpy = np.empty((n, 3))
    q = np.empty((n, N_JOINTS))
    torque = np.empty((n, N_JOINTS))
    touches: dict[str, float] = {}
    frames: list[np.ndarray] = []
    frame_rows: list[int] = []
    reasons_extra: list[str] = []
    done = 0
    with World(terrain_cfg, robot, settings) as world:
        world.set_friction(foot=settings.foot_friction * friction_scale,
                           terrain=plan.terrain_friction * friction_scale, links=settings.link_friction)
        world.set_compact_state(plan.initial_state)
        dt = settings.control_dt
        if frame_every:
            frames.append(world.render(width, height))
            frame_rows.append(0)
        contacts = world.contacts()
        for k in range(n):
            if k in restarts:
                world.set_compact_state(world.compact_state())
            world.set_targets(commands[k])
            world.control_step()
            omega = world.omega()
            if not np.all(np.isfinite(omega)):
                reasons_extra.append(f"the simulation went non-finite at row {k} (t = {(k + 1) * dt:.2f} s)")
                break
            base[k], rpy[k], q[k] = omega[:3], omega[3:6], omega[6:]
            torque[k] = np.abs(world.applied_torques())
            contacts = world.contacts()
            for link in contacts.non_foot_links:
                touches.setdefault(link, (k + 1) * dt)
            done = k + 1
            if frame_every and (done % frame_every == 0 or done == n):
                frames.append(world.render(width, height))
                frame_rows.append(done)
        omega = world.omega()
        standing = world.standing_feet()
    base, rpy, q, torque = base[:done], rpy[:done], q[:done], torque[:done]

    feet = kin.foot_positions(omega)
    cg = kin.center_of_gravity(omega)
    in_contact = standing if done else np.zeros(4, dtype=bool)
    reasons = climb_failures(feet, cg, omega[3:6], in_contact, touches, terrain_cfg.goal_x)
    if n == 0:
        reasons.insert(0, "the plan has no control rows")
    reasons += reasons_extra

    planned = plan.final_state
    finite = bool(np.all(np.isfinite(omega)))
    return ReplayResult(
        success=not reasons,
        reasons=reasons,
        planned_success=plan.planned_success,
        final_base_pos=omega[:3].copy(),
        final_rpy=omega[3:6].copy(),
        final_feet=feet,
        final_cg=cg,
        final_feet_contact=in_contact,
        max_base_deviation_m=float(np.linalg.norm(base - a["base_pos"][:done], axis=1).max(initial=0.0)),
        max_q_deviation_rad=float(np.abs(q - a["q"][:done]).max(initial=0.0)),
        final_base_deviation_m=float(np.linalg.norm(omega[:3] - planned["base_pos"])) if finite else math.inf,
        final_feet_deviation_m=float(np.linalg.norm(feet - planned["feet"], axis=1).max()) if finite else math.inf,
        base_pos=base,
        rpy=rpy,
        q=q,
        commands=commands[:done],
        torque_fraction=torque / settings.servo_force,
        non_foot_touches=touches,
        control_dt=settings.control_dt,
        noise_seed=noise_seed,
        friction_scale=friction_scale,
        servo_noise_std=servo_std,
        frames=frames,
        frame_rows=frame_rows,
    )


# --------------------------------------------------------------------------------------------
# Media


class MediaDependencyError(RuntimeError):
    """An optional package needed for a media format is not installed (one-line message)."""


def real_time_fps(result: ReplayResult) -> float:
    """Frames per second that play the replay at real speed (from the rows between frames)."""
    if len(result.frame_rows) < 2:
        return 10.0
    rows = np.diff(result.frame_rows)
    step = float(np.median(rows[rows > 0])) if np.any(rows > 0) else 1.0
    return 1.0 / (step * result.control_dt)


def _even_frames(frames: Sequence[np.ndarray]) -> np.ndarray:
    """(n, H, W, 3) uint8 with H and W padded to even sizes by repeating the last row/column
    (H.264 with yuv420p needs even dimensions)."""
    stack = np.stack([np.asarray(f, dtype=np.uint8) for f in frames])
    pad_h, pad_w = stack.shape[1] % 2, stack.shape[2] % 2
    if pad_h or pad_w:
        stack = np.pad(stack, ((0, 0), (0, pad_h), (0, pad_w), (0, 0)), mode="edge")
    return stack


def _mp4_writer():
    """`imageio.v3`, once `imageio-ffmpeg` (the encoder binary its FFMPEG plugin runs) is
    known to be importable too; MediaDependencyError otherwise."""
    try:
        import imageio.v3 as iio
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        raise MediaDependencyError(
            "writing MP4 needs the Python packages imageio and imageio-ffmpeg "
            "(pip install imageio imageio-ffmpeg); --gif works without them"
        ) from None
    return iio


def save_mp4(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float) -> Path:
    """Write (H, W, 3) uint8 frames as an H.264 MP4 at `fps`, atomically (temporary file in the
    same folder, then rename). Needs `imageio` and `imageio-ffmpeg` (which ships the ffmpeg
    binary); raises MediaDependencyError naming them when they are missing."""
    iio = _mp4_writer()
    if len(frames) == 0:
        raise ValueError("no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # ffmpeg picks the container from the extension, so the temporary keeps ".mp4".
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".mp4", dir=path.parent)
    os.close(fd)
    try:
        iio.imwrite(tmp, _even_frames(frames), plugin="FFMPEG", fps=float(fps), codec="libx264",
                    pixelformat="yuv420p", macro_block_size=1)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def save_replay_media(
    result: ReplayResult,
    gif: str | os.PathLike | None = None,
    mp4: str | os.PathLike | None = None,
    fps: float | None = None,
) -> list[Path]:
    """Write the replay's frames as a GIF (`views.save_gif`) and/or an MP4 (`save_mp4`); `fps`
    defaults to real time (`real_time_fps`). Returns the paths written. ValueError when the
    replay rendered no frames (replay with frame_every > 0)."""
    from quadclimb.views import save_gif

    if gif is None and mp4 is None:
        return []
    if not result.frames:
        raise ValueError("the replay rendered no frames: run it with frame_every > 0")
    rate = float(fps) if fps is not None else real_time_fps(result)
    written = []
    if mp4 is not None:  # first: a missing package should fail before any slow GIF encoding
        written.append(save_mp4(result.frames, mp4, rate))
    if gif is not None:
        written.insert(0, save_gif(result.frames, gif, fps=rate))
    return written


# --------------------------------------------------------------------------------------------
# What the CLI runs


def replay_plan_file(
    plan_json: str | os.PathLike,
    obstacle: str | os.PathLike | None = None,
    noise_seed: int | None = None,
    gif: str | os.PathLike | None = None,
    mp4: str | os.PathLike | None = None,
    fps: float | None = None,
    frame_every: int | None = None,
    width: int = 400,
    height: int = 300,
) -> ReplayResult:
    """`quadclimb replay`: load and check the plan and its terrain (`obstacle` overrides the
    recorded one), replay it, write the requested media. `frame_every` defaults to 4 rows when a
    GIF or MP4 is asked for, else no frames. Raises ArtifactError / ConfigError (bad plan, wrong
    terrain) and MediaDependencyError (MP4 without imageio) before simulating anything."""
    plan = load_plan(plan_json)
    cfg = check_terrain(plan, obstacle)
    if mp4 is not None:
        _mp4_writer()  # a missing package fails now, not after the simulation
    if frame_every is None:
        frame_every = 4 if (gif is not None or mp4 is not None) else 0
    result = replay(plan, cfg, noise_seed=noise_seed, frame_every=frame_every, width=width, height=height)
    save_replay_media(result, gif=gif, mp4=mp4, fps=fps)
    return result


def format_report(result: ReplayResult) -> str:
    """A few lines for a person: verdict, reasons, end pose, deviation from the plan."""
    planned = "success" if result.planned_success else "failure"
    lines = [
        f"replay: {'SUCCESS' if result.success else 'FAILED'} after {result.rows} control rows "
        f"({result.sim_time_s:.2f} s simulated); planner's own run: {planned}",
    ]
    if result.noise_seed is not None:
        lines.append(f"noise seed {result.noise_seed}: friction x{result.friction_scale:.3f}, "
                     f"servo target noise {result.servo_noise_std * 1e3:.1f} mrad per row")
    lines += [f"  - {r}" for r in result.reasons]
    x, y, z = result.final_base_pos
    roll, pitch, _ = np.degrees(result.final_rpy)
    lines.append(f"final body ({x:.3f}, {y:.3f}, {z:.3f}) m, roll {roll:+.1f} deg, pitch {pitch:+.1f} deg; "
                 f"CG x = {result.final_cg[0]:.3f} m")
    lines.append(f"deviation from the planner: base max {result.max_base_deviation_m * 1e3:.2f} mm "
                 f"(final {result.final_base_deviation_m * 1e3:.2f} mm), joints max "
                 f"{math.degrees(result.max_q_deviation_rad):.2f} deg, feet at the end "
                 f"{result.final_feet_deviation_m * 1e3:.2f} mm")
    return "\n".join(lines)


def check_plan_file(path: Path) -> str:
    """One-line summary for `quadclimb check` (register as checks.CHECKERS["footstep_plan"])."""
    plan = load_plan(path)
    verdict = "reaches" if plan.planned_success else "does not reach"
    return (f"footstep plan on {plan.obstacle_name!r}: {len(plan.document['footsteps'])} footsteps, "
            f"{plan.n_rows} control rows, {verdict} the goal")
