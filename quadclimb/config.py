"""Typed terrain configs: loading, validation, lookup of shipped obstacles (and noise levels), writing.

A terrain file (`configs/obstacles/*.yaml`, format in DESIGN.md "Terrain files") is read with
`schema.parse_yaml` (plain data only: no tags, no duplicate keys), validated once, and turned into
a frozen `TerrainConfig`; nothing mutates it afterwards (its numpy arrays are read-only). Every
problem raises `schema.ConfigError`, one line `"<file>: <key.path>: expected <what>"` that the CLI
prints before exiting with code 2.

All lengths are metres, angles in degrees only where the key says so (`yaw_deg`).
"""

from __future__ import annotations

import hashlib
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from quadclimb.artifacts import atomic_write_text
from quadclimb.resources import configs_dir, obstacles_dir
from quadclimb.robot import NOMINAL_FOOT_X, NOMINAL_FOOT_Y, body_to_world_xy
from quadclimb.schema import Checker, ConfigError, describe, join_key, parse_yaml
from quadclimb.terrain import Box, Terrain

OBSTACLES_DIR = obstacles_dir()
NOISE_DIR = configs_dir() / "noise"  # the shipped noise levels (`scenarios.load_noise_level`)
GROUND_TOLERANCE = 1e-9  # m: a box bottom this far below z = 0 still counts as on the ground

_TOP_KEYS = ("name", "description", "start", "goal", "friction", "boxes")
_START_KEYS = ("x", "y", "yaw_deg")
_GOAL_KEYS = ("x",)
_BOX_KEYS = ("name", "center", "size", "yaw_deg")


# --------------------------------------------------------------------------------------------
# Typed configs


@dataclass(frozen=True)
class TerrainConfig:
    """A validated terrain: start pose, goal line, friction and boxes (ground z = 0 implicit).

    `path` is the resolved file it came from (None for a config built from a dict) and `sha256`
    the hex digest of the file bytes (for a dict: of its canonical YAML, which is exactly what
    `dump_terrain` writes, so a dumped file hashes the same as the config it came from).
    """

    name: str
    description: str
    start_x: float  # m, body centre
    start_y: float  # m
    start_yaw_deg: float  # deg about world z
    goal_x: float  # m: success needs all four feet and the CG beyond this x
    friction: float  # terrain lateral friction coefficient
    boxes: tuple[Box, ...]
    path: Path | None
    sha256: str

    def start_feet_xy(self) -> np.ndarray:
        """(4, 2) m: the nominal feet (LF, RF, LR, RR) on the ground at the start pose."""
        return nominal_feet_xy(self.start_x, self.start_y, self.start_yaw_deg)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form with every default filled in (the canonical content of the file)."""
        return {
            "name": self.name,
            "description": self.description,
            "start": {"x": self.start_x, "y": self.start_y, "yaw_deg": self.start_yaw_deg},
            "goal": {"x": self.goal_x},
            "friction": self.friction,
            "boxes": [b.to_dict() for b in self.boxes],
        }


def nominal_feet_xy(x: float, y: float, yaw_deg: float) -> np.ndarray:
    """(4, 2) m world xy of the nominal feet (LF, RF, LR, RR) for a body at (x, y, yaw_deg)."""
    body = np.array(
        [
            [NOMINAL_FOOT_X, NOMINAL_FOOT_Y],
            [NOMINAL_FOOT_X, -NOMINAL_FOOT_Y],
            [-NOMINAL_FOOT_X, NOMINAL_FOOT_Y],
            [-NOMINAL_FOOT_X, -NOMINAL_FOOT_Y],
        ]
    )
    return body_to_world_xy(body, (x, y), math.radians(yaw_deg))


# --------------------------------------------------------------------------------------------
# Validation of plain data (what safe_load returns, or a dict a generator built)


_WHAT_TOP = "a YAML mapping with the keys name, start, goal, boxes"
_WHAT_START = "a mapping {x, y, yaw_deg}"
_WHAT_GOAL = "a mapping {x}"
_WHAT_BOXES = "a list of boxes ([] for flat ground)"
_WHAT_BOX = "a mapping {name, center, size, yaw_deg}"
_WHAT_CENTER = "a list of 3 numbers [x, y, z] in m"
_WHAT_SIZE = "a list of 3 positive numbers [x, y, z] in m"


def _required(chk: Checker, data: Mapping, key: str, path: str, what: str) -> Any:
    if key not in data:
        raise chk.fail(join_key(path, key), f"{what} (required key missing)")
    return data[key]


def _validate(data: Any, source: str) -> dict[str, Any]:
    """Check plain data against the terrain schema; return it normalised (floats, defaults)."""
    chk = Checker(source)
    if data is None:
        raise chk.fail("<root>", f"{_WHAT_TOP} (the file is empty)")
    top = chk.mapping(data, "", _TOP_KEYS, _WHAT_TOP)

    name = chk.string(_required(chk, top, "name", "", "a non-empty string"), "name", nonempty=True)
    description = chk.string(top.get("description", ""), "description", nonempty=False)

    start = chk.mapping(_required(chk, top, "start", "", _WHAT_START), "start", _START_KEYS, _WHAT_START)
    start_x = chk.number(_required(chk, start, "x", "start", "a finite number (m)"), "start.x")
    start_y = chk.number(start.get("y", 0.0), "start.y")
    start_yaw = chk.number(start.get("yaw_deg", 0.0), "start.yaw_deg")

    goal = chk.mapping(_required(chk, top, "goal", "", _WHAT_GOAL), "goal", _GOAL_KEYS, _WHAT_GOAL)
    goal_x = chk.number(_required(chk, goal, "x", "goal", "a finite number (m)"), "goal.x")

    friction = chk.number(top.get("friction", 1.0), "friction", positive=True)

    raw_boxes = _required(chk, top, "boxes", "", _WHAT_BOXES)
    if not isinstance(raw_boxes, (list, tuple)):
        raise chk.fail("boxes", f"{_WHAT_BOXES}, got {describe(raw_boxes)}")
    boxes = []
    for i, raw in enumerate(raw_boxes):
        key = f"boxes[{i}]"
        b = chk.mapping(raw, key, _BOX_KEYS, _WHAT_BOX)
        center = _required(chk, b, "center", key, _WHAT_CENTER)
        size = _required(chk, b, "size", key, _WHAT_SIZE)
        boxes.append(
            {
                "name": chk.string(b.get("name", f"box{i}"), f"{key}.name", nonempty=True),
                "center": chk.vector(center, f"{key}.center"),
                "size": chk.vector(size, f"{key}.size", positive=True),
                "yaw_deg": chk.number(b.get("yaw_deg", 0.0), f"{key}.yaw_deg"),
            }
        )

    # Cross-field checks, after every value has its type.
    seen: dict[str, int] = {}
    for i, box in enumerate(boxes):
        if box["name"] in seen:
            raise chk.fail(
                f"boxes[{i}].name",
                f"a box name unique in the file, got {box['name']!r} again (also boxes[{seen[box['name']]}])",
            )
        seen[box["name"]] = i
        bottom = box["center"][2] - 0.5 * box["size"][2]
        if bottom < -GROUND_TOLERANCE:
            raise chk.fail(
                f"boxes[{i}]",
                f"a box bottom at or above the ground z = 0 (center z - size z / 2 = {bottom:.6g} m)",
            )
    if boxes:
        _check_start_clear(chk, start_x, start_y, start_yaw, boxes)
    if not goal_x > start_x:
        raise chk.fail("goal.x", f"a number greater than start.x = {start_x:g} m, got {goal_x:g}")

    return {
        "name": name,
        "description": description,
        "start": {"x": start_x, "y": start_y, "yaw_deg": start_yaw},
        "goal": {"x": goal_x},
        "friction": friction,
        "boxes": boxes,
    }


_FOOT_NAMES = ("LF", "RF", "LR", "RR")


def _check_start_clear(
    chk: Checker, x: float, y: float, yaw_deg: float, boxes: list[dict[str, Any]]
) -> None:
    # The robot is placed at its nominal stance on the ground at the start: its body centre and its
    # four feet must all be outside every box footprint, or the sim would build it inside a box.
    terrain = Terrain([Box(b["name"], b["center"], b["size"], b["yaw_deg"]) for b in boxes])
    points = np.vstack([[x, y], nominal_feet_xy(x, y, yaw_deg)])
    labels = ("body centre",) + tuple(f"{n} foot" for n in _FOOT_NAMES)
    inside = terrain.covering_mask(points)  # (K, 5)
    if inside.any():
        k, j = np.argwhere(inside)[0]
        px, py = points[j]
        raise chk.fail(
            "start",
            f"a start pose whose body centre and nominal feet lie outside every box footprint; "
            f"the {labels[j]} at ({px:.4g}, {py:.4g}) is inside boxes[{k}] {boxes[k]['name']!r}",
        )


def _boxes_from(normalised: dict[str, Any]) -> tuple[Box, ...]:
    return tuple(Box(b["name"], b["center"], b["size"], b["yaw_deg"]) for b in normalised["boxes"])


def _config_from_normalised(n: dict[str, Any], path: Path | None, sha256: str) -> TerrainConfig:
    return TerrainConfig(
        name=n["name"],
        description=n["description"],
        start_x=n["start"]["x"],
        start_y=n["start"]["y"],
        start_yaw_deg=n["start"]["yaw_deg"],
        goal_x=n["goal"]["x"],
        friction=n["friction"],
        boxes=_boxes_from(n),
        path=path,
        sha256=sha256,
    )


# --------------------------------------------------------------------------------------------
# Public entry points


def load_terrain(path: str | os.PathLike) -> TerrainConfig:
    """Read and validate a terrain YAML file. Raises ConfigError (one line) on any problem."""
    source = str(path)
    p = Path(path).expanduser()
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ConfigError(source, "<file>", "an existing terrain file (no such file)") from None
    except IsADirectoryError:
        raise ConfigError(source, "<file>", "a terrain file, got a directory") from None
    except OSError as e:
        raise ConfigError(source, "<file>", f"a readable terrain file ({e.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        expected = f"UTF-8 text (undecodable byte at offset {e.start})"
        raise ConfigError(source, "<file>", expected) from None
    normalised = _validate(parse_yaml(text, source), source)
    return _config_from_normalised(normalised, p.resolve(), hashlib.sha256(raw).hexdigest())


def terrain_config_from_dict(data: Mapping[str, Any], source: str = "<dict>") -> TerrainConfig:
    """Validate an in-memory terrain (same schema and messages as a file; `source` names it in
    errors). Numpy scalars and arrays are accepted as numbers and vectors. `path` is None and
    `sha256` hashes the canonical YAML that `dump_terrain` would write."""
    normalised = _validate(data, source)
    text = _canonical_yaml(normalised)
    sha256 = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return _config_from_normalised(normalised, None, sha256)


def dump_terrain(
    cfg_or_dict: TerrainConfig | Mapping[str, Any], path: str | os.PathLike
) -> TerrainConfig:
    """Write a terrain as a valid, canonical YAML file (all defaults explicit), atomically
    (temporary file + rename). A dict is validated first. Returns the config loaded back from the
    written file, so its `path` and `sha256` describe the file."""
    if isinstance(cfg_or_dict, TerrainConfig):
        cfg = cfg_or_dict
    else:
        cfg = terrain_config_from_dict(cfg_or_dict)
    text = _canonical_yaml(cfg.to_dict())
    target = Path(path).expanduser()
    atomic_write_text(target, text)
    return load_terrain(target)


class _FlowList(list):
    """A list written inline ([x, y, z]) by the terrain dumper."""


class _FlowDict(dict):
    """A mapping written inline ({x: ..., y: ...}) by the terrain dumper."""


class _TerrainDumper(yaml.SafeDumper):
    pass


_TerrainDumper.add_representer(
    _FlowList,
    lambda dumper, data: dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True),
)
_TerrainDumper.add_representer(
    _FlowDict,
    lambda dumper, data: dumper.represent_mapping("tag:yaml.org,2002:map", data, flow_style=True),
)


def _canonical_yaml(n: Mapping[str, Any]) -> str:
    """Deterministic YAML text of a normalised terrain dict, in the DESIGN.md layout."""
    doc = {
        "name": n["name"],
        "description": n["description"],
        "start": _FlowDict((k, float(n["start"][k])) for k in _START_KEYS),
        "goal": _FlowDict(x=float(n["goal"]["x"])),
        "friction": float(n["friction"]),
        "boxes": [
            {
                "name": b["name"],
                "center": _FlowList(float(v) for v in b["center"]),
                "size": _FlowList(float(v) for v in b["size"]),
                "yaw_deg": float(b["yaw_deg"]),
            }
            for b in n["boxes"]
        ],
    }
    # SafeDumper writes floats with repr plus a dot before any exponent ("1.0e-05"), so every
    # value reads back bit-identical; default_flow_style=False keeps the block layout.
    body = yaml.dump(
        doc,
        Dumper=_TerrainDumper,
        sort_keys=False,
        default_flow_style=False,
        allow_unicode=True,
        width=4096,
    )
    return "# quadclimb terrain (written by quadclimb.config.dump_terrain)\n" + body


def shipped_obstacles() -> list[Path]:
    """The terrain files shipped in `<repo>/configs/obstacles/`, sorted by name."""
    return sorted(OBSTACLES_DIR.glob("*.yaml"))


def resolve_obstacle(arg: str | os.PathLike) -> Path:
    """Turn a CLI obstacle argument into a terrain file path.

    An existing file path (relative to the working directory, or absolute) is used as given;
    otherwise `arg` is looked up as a shipped obstacle name, with or without `.yaml`, in
    `<repo>/configs/obstacles/` (independent of the working directory). Returns an absolute path.
    Raises ConfigError naming `arg` and listing the shipped names if neither matches.
    """
    return resolve_shipped_file(arg, OBSTACLES_DIR, "obstacle", "terrain file", "shipped obstacle name")


def shipped_noise_levels() -> list[Path]:
    """The noise level files shipped in `<repo>/configs/noise/`, sorted by name."""
    return sorted(NOISE_DIR.glob("*.yaml"))


def resolve_noise_level(arg: str | os.PathLike) -> Path:
    """Turn a noise level argument (`mild`, `mild.yaml` or a file path) into a noise level file
    path, the way `resolve_obstacle` does for terrains, looking names up in `<repo>/configs/noise/`.
    Raises ConfigError naming `arg` (key `noise`) and listing the shipped levels if neither matches."""
    return resolve_shipped_file(arg, NOISE_DIR, "noise", "noise level file", "shipped noise level name")


def resolve_shipped_file(
    arg: str | os.PathLike, directory: Path, key: str, file_what: str, name_what: str
) -> Path:
    """`arg` as an absolute file path: an existing file as given, else a bare name (with or
    without `.yaml`) of a file in `directory`. Raises ConfigError(arg, key, ...) naming what was
    expected (`file_what` or `name_what`) and listing the names in `directory` when neither fits."""
    text = str(arg)
    given = Path(text).expanduser()
    if given.is_file():
        return given.resolve()
    if given.is_dir():
        raise ConfigError(text, key, f"a {file_what} or a {name_what}, got a directory")
    name = text[: -len(".yaml")] if text.endswith(".yaml") else text
    # Only bare names are looked up, so "../x" never escapes the directory.
    if name and "/" not in name and os.sep not in name and name not in (".", ".."):
        candidate = directory / f"{name}.yaml"
        if candidate.is_file():
            return candidate.resolve()
    names = ", ".join(p.stem for p in sorted(directory.glob("*.yaml"))) or "none found"
    raise ConfigError(text, key, f"an existing {file_what} or a {name_what} (one of: {names})")
