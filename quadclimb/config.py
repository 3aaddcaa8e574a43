"""Typed terrain configs: loading, validation, lookup of shipped obstacles, writing.

A terrain file (`configs/obstacles/*.yaml`, format in DESIGN.md "Terrain files") is read with
`yaml.safe_load` only, validated once, and turned into a frozen `TerrainConfig`; nothing mutates
it afterwards (its numpy arrays are read-only). Every problem raises `ConfigError`, whose `str()`
is one line `"<file>: <key.path>: expected <what>"` that the CLI prints before exiting with code 2.

Key paths use dots for mapping keys and `[i]` for list items (`boxes[1].size[2]`). Problems with
the file as a whole use the pseudo keys `<file>` (cannot be read) and `<root>` (empty, or not a
mapping); YAML syntax errors use `line L, column C`.

All lengths are metres, angles in degrees only where the key says so (`yaw_deg`).
"""

from __future__ import annotations

import difflib
import hashlib
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from quadclimb.robot import NOMINAL_FOOT_X, NOMINAL_FOOT_Y, PACKAGE_ROOT
from quadclimb.terrain import Terrain  # terrain.py imports config for type hints only

OBSTACLES_DIR = PACKAGE_ROOT / "configs" / "obstacles"
GROUND_TOLERANCE = 1e-9  # m: a box bottom this far below z = 0 still counts as on the ground

_TOP_KEYS = ("name", "description", "start", "goal", "friction", "boxes")
_START_KEYS = ("x", "y", "yaw_deg")
_GOAL_KEYS = ("x",)
_BOX_KEYS = ("name", "center", "size", "yaw_deg")


class ConfigError(Exception):
    """A config file (or in-memory config) that cannot be used.

    Attributes:
        file: the file as the user named it (or a source label such as "<dict>").
        key: the key path of the offending value, e.g. "boxes[0].size[2]".
        expected: what was expected there, ending with what was found where that helps.
    """

    def __init__(self, file: str | os.PathLike, key: str, expected: str) -> None:
        # One line, always: the CLI prints str(err) as its whole error message.
        self.file = _one_line(str(file))
        self.key = _one_line(key)
        self.expected = _one_line(expected)
        super().__init__(f"{self.file}: {self.key}: expected {self.expected}")


def read_yaml_file(file: Path) -> Any:
    """The parsed content of a small YAML file (task list, suite), `yaml.safe_load` only; a
    missing file or a syntax error is one ConfigError line."""
    try:
        return yaml.safe_load(Path(file).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(file, "<file>", "an existing file") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" (line {mark.line + 1})" if mark is not None else ""
        raise ConfigError(file, "<file>", f"valid YAML{line}") from None


def check_number(value: Any, file: str | os.PathLike, key: str, low: float | None = None, high: float | None = None) -> float:
    """`value` as a finite float (bools refused), optionally within [low, high], else one
    ConfigError line."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(file, key, f"a finite number, got {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ConfigError(file, key, f"a number in [{low}, {high}], got {value!r}")
    return float(value)


def check_mapping(value: Any, file: str | os.PathLike, key: str, allowed: set[str]) -> dict[str, Any]:
    """`value` as a mapping whose keys are all in `allowed`, else one ConfigError line (for the
    small YAML files other than terrains: task lists, suites)."""
    if not isinstance(value, dict):
        raise ConfigError(file, key, f"a mapping, got {type(value).__name__}")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise ConfigError(file, f"{key}.{unknown[0]}", f"one of {sorted(allowed)} (unknown key)")
    return value


def _one_line(text: str) -> str:
    return " ".join(text.split())


# --------------------------------------------------------------------------------------------
# Typed configs


def _frozen_vector(value: Any, n: int = 3) -> np.ndarray:
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (n,):
        raise ValueError(f"expected {n} numbers, got shape {np.shape(value)}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Box:
    """One rectangular terrain box.

    `center` (3,) m in the world frame; `size` (3,) m full extents along the box's own x, y, z;
    `yaw_deg` its rotation about world z (its top stays horizontal). Arrays are read-only copies.
    """

    name: str
    center: np.ndarray  # (3,) m
    size: np.ndarray  # (3,) m
    yaw_deg: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _frozen_vector(self.center))
        object.__setattr__(self, "size", _frozen_vector(self.size))
        object.__setattr__(self, "yaw_deg", float(self.yaw_deg))

    @property
    def yaw_rad(self) -> float:
        return math.radians(self.yaw_deg)

    @property
    def top(self) -> float:
        """Height of the top face, m."""
        return float(self.center[2] + 0.5 * self.size[2])

    @property
    def bottom(self) -> float:
        """Height of the bottom face, m."""
        return float(self.center[2] - 0.5 * self.size[2])

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "center": [float(v) for v in self.center],
            "size": [float(v) for v in self.size],
            "yaw_deg": self.yaw_deg,
        }

    def _key(self) -> tuple:
        return (self.name, tuple(self.center.tolist()), tuple(self.size.tolist()), self.yaw_deg)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Box):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())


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

    @property
    def start_yaw_rad(self) -> float:
        return math.radians(self.start_yaw_deg)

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
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return body @ np.array([[c, s], [-s, c]]) + np.array([x, y])


# --------------------------------------------------------------------------------------------
# Validation of plain data (what safe_load returns, or a dict a generator built)


def _describe(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return f"bool {bool(value)}"
    if value is None:
        return "nothing (null)"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, (list, tuple, np.ndarray)):
        return f"a list of {len(value)}"
    return f"{type(value).__name__} {value!r}"


class _Checker:
    """Validation helpers that know the source name for their error messages."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, expected: str) -> ConfigError:
        return ConfigError(self.source, key or "<root>", expected)

    def mapping(self, value: Any, key: str, allowed: Sequence[str], what: str) -> Mapping:
        if not isinstance(value, Mapping):
            raise self.fail(key, f"{what}, got {_describe(value)}")
        for k in value:
            if not isinstance(k, str):
                raise self.fail(_join(key, repr(k)), f"a string key (one of {', '.join(allowed)})")
            if k not in allowed:
                hint = difflib.get_close_matches(k, allowed, n=1)
                near = f"; did you mean {hint[0]!r}?" if hint else ""
                raise self.fail(
                    _join(key, k),
                    f"one of the keys {', '.join(allowed)}, got unknown key {k!r}{near}",
                )
        return value

    def number(self, value: Any, key: str, *, positive: bool = False) -> float:
        what = "a positive finite number" if positive else "a finite number"
        # bool is an int subclass in Python and YAML 1.1 reads yes/no/on/off as bools: refuse.
        is_number = isinstance(value, (int, float, np.integer, np.floating))
        if isinstance(value, (bool, np.bool_)) or not is_number:
            hint = ""
            if isinstance(value, str):
                try:
                    float(value)
                    # YAML 1.1 needs a dot in a float: 1e-3 is a string, 1.0e-3 a number.
                    hint = " (write it with a dot, e.g. 1.0e-3: YAML reads 1e-3 as a string)"
                except ValueError:
                    pass
            raise self.fail(key, f"{what}, got {_describe(value)}{hint}")
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(key, f"{what}, got {x}")
        if positive and x <= 0.0:
            raise self.fail(key, f"{what}, got {x:g}")
        return x

    def vector(self, value: Any, key: str, *, positive: bool = False, n: int = 3) -> np.ndarray:
        what = f"a list of {n} {'positive ' if positive else ''}numbers [x, y, z] in m"
        if isinstance(value, np.ndarray):
            value = value.tolist()
        if not isinstance(value, (list, tuple)):
            raise self.fail(key, f"{what}, got {_describe(value)}")
        if len(value) != n:
            raise self.fail(key, f"{what}, got a list of {len(value)}")
        items = [self.number(v, f"{key}[{i}]", positive=positive) for i, v in enumerate(value)]
        return np.array(items)

    def string(self, value: Any, key: str, *, nonempty: bool) -> str:
        what = "a non-empty string" if nonempty else "a string"
        if not isinstance(value, str):
            quote = " (quote it)" if isinstance(value, (bool, int, float)) else ""
            raise self.fail(key, f"{what}, got {_describe(value)}{quote}")
        if nonempty and not value.strip():
            raise self.fail(key, f"{what}, got {value!r}")
        return value


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


_WHAT_TOP = "a YAML mapping with the keys name, start, goal, boxes"
_WHAT_START = "a mapping {x, y, yaw_deg}"
_WHAT_GOAL = "a mapping {x}"
_WHAT_BOXES = "a list of boxes ([] for flat ground)"
_WHAT_BOX = "a mapping {name, center, size, yaw_deg}"
_WHAT_CENTER = "a list of 3 numbers [x, y, z] in m"
_WHAT_SIZE = "a list of 3 positive numbers [x, y, z] in m"


def _required(chk: _Checker, data: Mapping, key: str, path: str, what: str) -> Any:
    if key not in data:
        raise chk.fail(_join(path, key), f"{what} (required key missing)")
    return data[key]


def _validate(data: Any, source: str) -> dict[str, Any]:
    """Check plain data against the terrain schema; return it normalised (floats, defaults)."""
    chk = _Checker(source)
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
        raise chk.fail("boxes", f"{_WHAT_BOXES}, got {_describe(raw_boxes)}")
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
    chk: _Checker, x: float, y: float, yaw_deg: float, boxes: list[dict[str, Any]]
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


def _check_duplicate_keys(text: str, source: str) -> None:
    # safe_load silently keeps the last of two equal keys; a copy-pasted "boxes:" would drop boxes.
    # Composing builds nodes only (no objects), so this stays as safe as safe_load.
    root = yaml.compose(text, Loader=yaml.SafeLoader)

    def walk(node: yaml.Node, path: str) -> None:
        if isinstance(node, yaml.MappingNode):
            seen: set[str] = set()
            for knode, vnode in node.value:
                k = str(knode.value)
                if knode.tag == "tag:yaml.org,2002:merge":
                    continue
                if k in seen:
                    raise ConfigError(
                        source,
                        _join(path, k),
                        f"each key once per mapping, got {k!r} again on line "
                        f"{knode.start_mark.line + 1}",
                    )
                seen.add(k)
                walk(vnode, _join(path, k))
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                walk(item, f"{path}[{i}]")

    if root is not None:
        walk(root, "")


def _parse_yaml(text: str, source: str) -> Any:
    try:
        data = yaml.safe_load(text)
    except yaml.constructor.ConstructorError as e:
        # e.g. !!python/object/apply:os.system: safe_load refuses to build Python objects.
        mark = e.problem_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "<root>"
        found = e.problem or "an unknown tag"
        if "tag" in found:
            found = "the " + found[found.find("tag") :]
        raise ConfigError(
            source,
            where,
            "plain YAML data (numbers, strings, lists, mappings; read with yaml.safe_load), "
            f"got {found}",
        ) from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "<root>"
        detail = e.problem or "a well-formed document"
        if e.context:
            started = f" on line {e.context_mark.line + 1}" if e.context_mark else ""
            detail += f" ({e.context}{started})"
        raise ConfigError(source, where, f"valid YAML syntax: {detail}") from None
    except yaml.YAMLError as e:
        raise ConfigError(source, "<root>", f"valid YAML ({e})") from None
    _check_duplicate_keys(text, source)
    return data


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
    normalised = _validate(_parse_yaml(text, source), source)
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
    from quadclimb.artifacts import atomic_write_text  # artifacts imports nothing from here at load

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
    text = str(arg)
    given = Path(text).expanduser()
    if given.is_file():
        return given.resolve()
    if given.is_dir():
        expected = "a terrain file or a shipped obstacle name, got a directory"
        raise ConfigError(text, "obstacle", expected)
    name = text[: -len(".yaml")] if text.endswith(".yaml") else text
    # Only bare names are looked up, so "../x" never escapes the obstacles directory.
    if name and "/" not in name and os.sep not in name and name not in (".", ".."):
        candidate = OBSTACLES_DIR / f"{name}.yaml"
        if candidate.is_file():
            return candidate.resolve()
    names = ", ".join(p.stem for p in shipped_obstacles()) or "none found"
    raise ConfigError(
        text, "obstacle", f"an existing terrain file or a shipped obstacle name (one of: {names})"
    )
