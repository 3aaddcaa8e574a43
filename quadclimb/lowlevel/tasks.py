"""Single-foot training and held-out tasks (paper section III-A: "each of the training tasks involves
moving a single foot to a new location").

A task file (`configs/lowlevel/tasks.yaml`, `heldout.yaml`):

```yaml
schema_version: 1
kind: lowlevel_tasks
tasks:
  - name: lf_step4_up            # unique
    obstacle: step4cm            # a terrain: shipped name or path (relative to this file)
    body: {x: -0.005, y: 0.0, yaw_deg: 0.0}   # optional; default the terrain's start pose
    stance: {rr: [0.01, 0.0]}    # optional; xy offsets (m, body frame) of feet from the nominal stance
    foot: lf                     # the moving foot: lf, rf, lr, rr
    goal: [0.06, 0.0]            # goal = the foot's start xy + this offset (m, world frame);
                                 # z is the terrain height there plus the foot radius
  - name: crawl_step4cm_07       # a start taken from a real crawl (scripts/make_crawl_tasks.py)
    obstacle: step4cm
    posture:                     # instead of body/stance: the whole posture Ω
      body: [0.01, 0.0, 0.08]    # m, base position
      rpy_deg: [0.5, -3.0, 0.2]  # body roll, pitch, yaw
      joints: [...]              # 12 rad, robot.joint_names order
      targets: [...]             # optional, 12 rad servo targets (default: the joints)
    foot: rr
    goal: [0.05, 0.0]
```
With body/stance the robot is placed with its feet on the terrain (z from the height map), the
body at its nominal height above the mean foot height and level. A posture puts the body and
joints exactly where a crawl had them (the feet then sit where that crawl left them, on the step
or its edge), which a nominal stance with offsets cannot express: tilted bodies, raised bodies,
feet at different heights. Either way the robot settles before the move starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.kinematics import get_kinematics, stance_ik
from quadclimb.robot import (
    FOOT_INDEX,
    LEG_NAMES,
    RobotModel,
    body_to_world_xy,
    load_robot,
    nominal_stance,
    rpy_matrix,
)
from quadclimb.schema import ConfigError, check_mapping, check_number, read_yaml_file
from quadclimb.terrain import Terrain

TASKS_KIND = "lowlevel_tasks"
SCHEMA_VERSION = 1


@dataclass(frozen=True)
class FootTask:
    name: str
    obstacle: Path  # resolved terrain file
    foot: int  # 0..3 (LF, RF, LR, RR)
    body_xy: tuple[float, float]  # m, world
    body_yaw_deg: float
    stance_offsets: np.ndarray  # (4, 2) m, body frame, added to the nominal stance
    goal_offset: tuple[float, float]  # m, world frame, from the moving foot's start
    posture: np.ndarray | None = None  # (18,) Ω of the start, or None for body/stance
    posture_targets: np.ndarray | None = None  # (12,) servo targets of that posture


def _pair(value: Any, file: Path, key: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ConfigError(file, key, f"a list of 2 numbers [x, y] in m, got {value!r}")
    return (check_number(value[0], file, f"{key}[0]"), check_number(value[1], file, f"{key}[1]"))


def _task(entry: Any, index: int, file: Path) -> FootTask:
    key = f"tasks[{index}]"
    entry = check_mapping(entry, file, key, {"name", "obstacle", "body", "stance", "posture", "foot", "goal"})
    for required in ("name", "obstacle", "foot", "goal"):
        if required not in entry:
            raise ConfigError(file, f"{key}.{required}", "this key to be present")
    name = entry["name"]
    if not isinstance(name, str) or not name:
        raise ConfigError(file, f"{key}.name", f"a non-empty string, got {name!r}")
    if not isinstance(entry["obstacle"], str):
        raise ConfigError(file, f"{key}.obstacle", "a terrain name or path (string)")
    relative = (file.parent / entry["obstacle"])
    try:
        obstacle = relative.resolve() if relative.is_file() else resolve_obstacle(entry["obstacle"])
    except ConfigError as error:
        raise ConfigError(file, f"{key}.obstacle", error.expected) from None
    terrain = load_terrain(obstacle)
    foot = entry["foot"]
    if foot not in FOOT_INDEX:
        raise ConfigError(file, f"{key}.foot", f"one of {list(LEG_NAMES)}, got {foot!r}")
    body = check_mapping(entry.get("body", {}), file, f"{key}.body", {"x", "y", "yaw_deg"})
    body_x = check_number(body.get("x", terrain.start_x), file, f"{key}.body.x")
    body_y = check_number(body.get("y", terrain.start_y), file, f"{key}.body.y")
    yaw = check_number(body.get("yaw_deg", terrain.start_yaw_deg), file, f"{key}.body.yaw_deg")
    stance = check_mapping(entry.get("stance", {}), file, f"{key}.stance", set(LEG_NAMES))
    offsets = np.zeros((4, 2))
    for leg, value in stance.items():
        offsets[FOOT_INDEX[leg]] = _pair(value, file, f"{key}.stance.{leg}")
    offsets.setflags(write=False)
    goal = _pair(entry["goal"], file, f"{key}.goal")
    posture = posture_targets = None
    if "posture" in entry:
        for exclusive in ("body", "stance"):
            if exclusive in entry:
                raise ConfigError(file, f"{key}.{exclusive}", "no body or stance beside a posture (it fixes both)")
        posture, posture_targets = _posture(entry["posture"], file, f"{key}.posture")
        body_x, body_y, yaw = float(posture[0]), float(posture[1]), math.degrees(posture[5])
    task = FootTask(name, obstacle, FOOT_INDEX[foot], (body_x, body_y), yaw, offsets, goal, posture, posture_targets)
    _check_reachable(task, terrain, file, key)
    return task


def _numbers(value: Any, count: int, file: Path, key: str, unit: str) -> list[float]:
    if not isinstance(value, list) or len(value) != count:
        raise ConfigError(file, key, f"a list of {count} numbers ({unit}), got {value!r}")
    return [check_number(v, file, f"{key}[{i}]") for i, v in enumerate(value)]


def _posture(value: Any, file: Path, key: str) -> tuple[np.ndarray, np.ndarray | None]:
    """(Ω, servo targets or None) of a `posture:` block."""
    value = check_mapping(value, file, key, {"body", "rpy_deg", "joints", "targets"})
    for required in ("body", "rpy_deg", "joints"):
        if required not in value:
            raise ConfigError(file, f"{key}.{required}", "this key to be present")
    body = _numbers(value["body"], 3, file, f"{key}.body", "m")
    rpy = _numbers(value["rpy_deg"], 3, file, f"{key}.rpy_deg", "deg")
    robot = load_robot()

    def joint_angles(name: str) -> np.ndarray:
        angles = np.array(_numbers(value[name], 12, file, f"{key}.{name}", "rad"))
        # A joint pressed against its limit in the simulator reads a hair beyond it: allow that
        # much, and clip it back.
        slack = 0.01
        outside = np.flatnonzero((angles < robot.lower - slack) | (angles > robot.upper + slack))
        if outside.size:
            k = int(outside[0])
            raise ConfigError(file, f"{key}.{name}[{k}]",
                              f"within [{robot.lower[k]:.3f}, {robot.upper[k]:.3f}] rad, got {angles[k]:.3f}")
        angles = np.clip(angles, robot.lower, robot.upper)
        angles.setflags(write=False)
        return angles

    omega = np.concatenate([body, np.radians(rpy), joint_angles("joints")])
    omega.setflags(write=False)
    return omega, (joint_angles("targets") if "targets" in value else None)


def _check_reachable(task: FootTask, terrain_cfg, file: Path, key: str) -> None:
    """The start stance must be one the legs can take (inverse kinematics within the joint
    limits), or the simulator could not even place the robot."""
    if task.posture is not None:
        return  # joints given directly, checked against their limits
    robot = load_robot()
    body, rpy, feet = task_start_pose(task, Terrain.from_config(terrain_cfg), robot)
    try:
        stance_ik(robot, (feet - body) @ rpy_matrix(*rpy))
    except ValueError as error:
        raise ConfigError(file, f"{key}.stance", f"a start stance the legs can reach ({error})") from None


# --------------------------------------------------------------------------------------------
# Start geometry of a task (pure kinematics and terrain; the simulator places it in `rollout`)


def task_start_feet(task: FootTask, terrain: Terrain, robot: RobotModel) -> np.ndarray:
    """(4, 3) m: the task's initial foot centres in the world: nominal stance plus the task's
    offsets, placed on the terrain, or where the task's posture puts them."""
    if task.posture is not None:
        return get_kinematics(robot).foot_positions(task.posture)
    xy_body = nominal_stance(robot).feet_body[:, :2] + task.stance_offsets
    xy = body_to_world_xy(xy_body, task.body_xy, math.radians(task.body_yaw_deg))
    z = terrain.height(xy) + robot.foot_radius
    return np.column_stack([xy, z])


def task_start_pose(task: FootTask, terrain: Terrain, robot: RobotModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(body position, body roll/pitch/yaw, feet) of the task's start: the body level, at its
    nominal height above the mean foot height."""
    feet = task_start_feet(task, terrain, robot)
    body_z = float(np.mean(feet[:, 2]) - robot.foot_radius) + nominal_stance(robot).body_height
    body = np.array([task.body_xy[0], task.body_xy[1], body_z])
    return body, np.array([0.0, 0.0, math.radians(task.body_yaw_deg)]), feet


def task_goal(task: FootTask, terrain: Terrain, robot: RobotModel, feet: np.ndarray) -> np.ndarray:
    """(3,) m: the moving foot's goal, its start `feet` xy plus the task's offset, on the terrain."""
    xy = feet[task.foot, :2] + np.asarray(task.goal_offset)
    z = terrain.height(xy[None, :])[0] + robot.foot_radius
    return np.array([xy[0], xy[1], z])


def load_tasks(path: str | Path) -> list[FootTask]:
    """Read and validate a task file; every error is one `ConfigError` line."""
    file = Path(path)
    document = check_mapping(read_yaml_file(file), file, "<top level>", {"schema_version", "kind", "tasks", "description"})
    if document.get("kind") != TASKS_KIND:
        raise ConfigError(file, "kind", f"{TASKS_KIND!r}")
    if document.get("schema_version") != SCHEMA_VERSION:
        raise ConfigError(file, "schema_version", f"{SCHEMA_VERSION}")
    entries = document.get("tasks")
    if not isinstance(entries, list) or not entries:
        raise ConfigError(file, "tasks", "a non-empty list of tasks")
    tasks = [_task(entry, i, file) for i, entry in enumerate(entries)]
    names = [t.name for t in tasks]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ConfigError(file, "tasks", f"unique task names, {duplicates[0]!r} appears twice")
    return tasks
