"""Terrain config loading, validation messages, obstacle lookup and writing (quadclimb.config)."""

from __future__ import annotations

import dataclasses
import hashlib
import math
from pathlib import Path

import numpy as np
import pytest

from quadclimb.config import (
    OBSTACLES_DIR,
    TerrainConfig,
    dump_terrain,
    load_terrain,
    nominal_feet_xy,
    resolve_obstacle,
    shipped_obstacles,
    terrain_config_from_dict,
)
from quadclimb.robot import NOMINAL_FOOT_X, NOMINAL_FOOT_Y, PACKAGE_ROOT
from quadclimb.schema import ConfigError
from quadclimb.terrain import Box, Terrain

SHIPPED = {
    "flat",
    "step2_6cm",
    "step4cm",
    "step6cm",
    "irregular_6_3",
    "angled_step4cm_20deg",
    "four_heights",
}

# A valid minimal file; the malformed cases below each break one thing in it.
BASE = """\
name: t
start: {x: 0.0}
goal: {x: 0.12}
boxes:
  - center: [0.25, 0.0, 0.02]
    size: [0.30, 0.80, 0.04]
"""


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


# ---------------------------------------------------------------------------------------------
# Shipped obstacles


def test_shipped_obstacle_set() -> None:
    assert OBSTACLES_DIR == PACKAGE_ROOT / "configs" / "obstacles"
    assert {p.stem for p in shipped_obstacles()} == SHIPPED
    assert shipped_obstacles() == sorted(shipped_obstacles())


@pytest.mark.parametrize("path", shipped_obstacles(), ids=lambda p: p.stem)
def test_every_shipped_config_loads(path: Path) -> None:
    cfg = load_terrain(path)
    assert cfg.name == path.stem
    assert cfg.description.strip()
    assert cfg.path == path.resolve()
    assert cfg.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
    assert cfg.goal_x > cfg.start_x
    assert cfg.friction == 1.0
    assert (cfg.name == "flat") == (len(cfg.boxes) == 0)
    for box in cfg.boxes:
        assert box.top <= 0.06 + 1e-12  # the paper's range is 0-6 cm
        assert abs(box.bottom) < 1e-12  # every shipped box stands on the ground

    terrain = Terrain.from_config(cfg)
    # The robot starts on the ground with every foot clear of the boxes by more than a foot radius.
    feet = np.hstack([cfg.start_feet_xy(), np.zeros((4, 1))])
    assert np.all(terrain.height(feet[:, :2]) == 0.0)
    assert np.all(terrain.distances(feet)[1:] > 0.02)
    # Past the goal line the surface is level wherever the robot can stand (|y| <= 0.2 m, up to
    # the length of the robot beyond the goal): "all four feet beyond goal.x" means on top.
    xs = np.linspace(cfg.goal_x, cfg.goal_x + 0.2, 41)
    for y in np.linspace(-0.2, 0.2, 17):
        if cfg.name == "irregular_6_3" and abs(y) < 1e-9:
            continue  # the seam between its two halves
        h = terrain.height(np.column_stack([xs, np.full_like(xs, y)]))
        assert np.ptp(h) == 0.0, (cfg.name, y)


def _height(cfg: TerrainConfig, x: float, y: float) -> float:
    return float(Terrain.from_config(cfg).height(np.array([[x, y]]))[0])


@pytest.mark.parametrize("name, h", [("step2_6cm", 0.026), ("step4cm", 0.04), ("step6cm", 0.06)])
def test_straight_steps_geometry(name: str, h: float) -> None:
    cfg = load_terrain(resolve_obstacle(name))
    assert (cfg.start_x, cfg.start_y, cfg.start_yaw_deg, cfg.goal_x) == (0.0, 0.0, 0.0, 0.12)
    (box,) = cfg.boxes
    assert box.yaw_deg == 0.0
    np.testing.assert_allclose(box.size, [0.30, 0.80, h])
    np.testing.assert_allclose(box.center, [0.25, 0.0, h / 2])
    assert _height(cfg, 0.0999, 0.0) == 0.0 and _height(cfg, 0.1001, 0.0) == pytest.approx(h)
    assert _height(cfg, 0.3999, 0.399) == pytest.approx(h) and _height(cfg, 0.2, 0.401) == 0.0


def test_irregular_step_halves() -> None:
    cfg = load_terrain(resolve_obstacle("irregular_6_3"))
    # Paper Fig. 4: right (y < 0) 6 cm, left (y > 0) 3 cm.
    assert _height(cfg, 0.2, -0.132) == pytest.approx(0.06)
    assert _height(cfg, 0.2, 0.132) == pytest.approx(0.03)
    assert _height(cfg, 0.09, -0.132) == 0.0 and _height(cfg, 0.09, 0.132) == 0.0


def test_angled_step_face_and_goal() -> None:
    cfg = load_terrain(resolve_obstacle("angled_step4cm_20deg"))
    (box,) = cfg.boxes
    assert box.yaw_deg == 20.0 and box.top == pytest.approx(0.04)
    # The face crosses y = 0 at x = 0.10, running back to the left at tan(20 deg).
    for y in (0.0, 0.132, -0.132):
        face_x = 0.10 - y * math.tan(math.radians(20.0))
        assert _height(cfg, face_x - 1e-4, y) == 0.0
        assert _height(cfg, face_x + 1e-4, y) == pytest.approx(0.04)
    # The far end of the face across the robot's feet lies before the goal line.
    assert cfg.goal_x > 0.10 + 0.132 * math.tan(math.radians(20.0)) + 0.02


def test_four_heights_has_four_levels() -> None:
    cfg = load_terrain(resolve_obstacle("four_heights"))
    xs, ys = np.meshgrid(np.linspace(-0.2, 0.6, 81), np.linspace(-0.3, 0.3, 61))
    h = Terrain.from_config(cfg).height(np.column_stack([xs.ravel(), ys.ravel()]))
    np.testing.assert_allclose(np.unique(np.round(h, 6)), [0.0, 0.015, 0.03, 0.045])
    assert _height(cfg, cfg.goal_x, 0.0) == pytest.approx(0.045)
    # The front-left and front-right blocks differ, so the front feet land at different levels.
    assert _height(cfg, 0.15, 0.132) == pytest.approx(0.015)
    assert _height(cfg, 0.15, -0.132) == pytest.approx(0.03)


# ---------------------------------------------------------------------------------------------
# resolve_obstacle


def test_resolve_obstacle_names_and_paths(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    shipped = (OBSTACLES_DIR / "step4cm.yaml").resolve()
    monkeypatch.chdir(tmp_path)  # far from the repository: names must not depend on the cwd
    assert resolve_obstacle("step4cm") == shipped
    assert resolve_obstacle("step4cm.yaml") == shipped
    assert resolve_obstacle(str(shipped)) == shipped  # absolute path
    assert resolve_obstacle(shipped) == shipped  # a Path works too

    (tmp_path / "sub").mkdir()
    mine = _write(tmp_path / "sub", "mine.yaml", BASE)
    assert resolve_obstacle("sub/mine.yaml") == mine.resolve()  # relative path
    assert load_terrain(resolve_obstacle("sub/mine.yaml")).name == "t"

    # An existing file wins over the shipped name it shadows: a path is used as given.
    local = _write(tmp_path, "step4cm.yaml", BASE)
    assert resolve_obstacle("step4cm.yaml") == local.resolve()
    assert resolve_obstacle("step4cm") == shipped


def test_resolve_obstacle_unknown_lists_shipped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as info:
        resolve_obstacle("step5cm")
    err = info.value
    assert err.file == "step5cm" and err.key == "obstacle"
    for name in SHIPPED:
        assert name in err.expected
    assert str(err).startswith("step5cm: obstacle: expected ")
    with pytest.raises(ConfigError, match="got a directory"):
        resolve_obstacle(str(tmp_path))
    # Names are bare: a path-like argument is never looked up inside the obstacles directory.
    with pytest.raises(ConfigError):
        resolve_obstacle("../obstacles/step4cm")


# ---------------------------------------------------------------------------------------------
# Malformed files: one line naming the file, the key path and what was expected

BAD = [
    # (id, file text, key path, expected text contained)
    ("unknown_key", BASE + "colour: red\n", "colour", "got unknown key 'colour'"),
    (
        "unknown_box_key",
        BASE.replace("    size", "    sise: [1.0, 1.0, 1.0]\n    size"),
        "boxes[0].sise",
        "did you mean 'size'?",
    ),
    ("unknown_start_key", BASE.replace("{x: 0.0}", "{x: 0.0, z: 0.1}"), "start.z", "unknown key 'z'"),
    ("missing_name", BASE.replace("name: t\n", ""), "name", "non-empty string (required key missing)"),
    ("missing_boxes", BASE.split("boxes:")[0], "boxes", "list of boxes ([] for flat ground) (required key missing)"),
    ("missing_goal_x", BASE.replace("{x: 0.12}", "{}"), "goal.x", "required key missing"),
    ("missing_box_size", BASE.replace("    size: [0.30, 0.80, 0.04]\n", ""), "boxes[0].size", "required key missing"),
    ("wrong_type_number", BASE.replace("{x: 0.0}", "{x: zero}"), "start.x", "finite number, got string 'zero'"),
    ("wrong_type_boxes", BASE.split("boxes:")[0] + "boxes: {a: 1}\n", "boxes", "list of boxes"),
    ("wrong_type_name", BASE.replace("name: t", "name: 123"), "name", "string, got int 123"),
    ("wrong_type_box", BASE.split("boxes:")[0] + "boxes: [3]\n", "boxes[0]", "mapping {name, center, size"),
    ("exponent_without_dot", BASE.replace("0.12}", "12e-2}"), "goal.x", "write it with a dot"),
    ("nan", BASE.replace("0.02]", ".nan]"), "boxes[0].center[2]", "finite number, got nan"),
    ("inf", BASE.replace("{x: 0.12}", "{x: .inf}"), "goal.x", "finite number, got inf"),
    ("negative_size", BASE.replace("0.80, 0.04", "0.80, -0.04"), "boxes[0].size[2]", "positive finite number"),
    ("zero_size", BASE.replace("0.80, 0.04", "0.0, 0.04"), "boxes[0].size[1]", "positive finite number, got 0"),
    ("zero_friction", BASE + "friction: 0.0\n", "friction", "positive finite number"),
    ("start_body_in_box", BASE.replace("{x: 0.0}", "{x: 0.2}").replace("0.12}", "0.5}"), "start", "body centre"),
    ("start_foot_in_box", BASE.replace("{x: 0.0}", "{x: 0.03}"), "start", f"LF foot at (0.105, {NOMINAL_FOOT_Y:.3f}) is inside boxes[0]"),
    ("box_below_ground", BASE.replace("0.02]", "0.01]"), "boxes[0]", "at or above the ground z = 0"),
    ("goal_behind_start", BASE.replace("0.12}", "-0.1}"), "goal.x", "greater than start.x"),
    ("empty_file", "", "<root>", "the file is empty"),
    ("only_comments", "# nothing here\n", "<root>", "the file is empty"),
    ("top_level_list", "- 1\n- 2\n", "<root>", "YAML mapping"),
    ("yaml_syntax", BASE.replace("{x: 0.12}", "{x: 0.12"), "line 4, column 6", "valid YAML syntax"),
    ("yaml_tab", BASE.replace("  - center", "\t- center"), "line 5, column 1", "valid YAML syntax"),
    (
        "python_object_tag",
        BASE.replace("name: t", "name: !!python/object/apply:os.system ['touch PWNED']"),
        "line 1, column 7",
        "python/object/apply:os.system",
    ),
    ("vector_too_short", BASE.replace("[0.25, 0.0, 0.02]", "[0.25, 0.0]"), "boxes[0].center", "list of 3 numbers"),
    ("vector_not_list", BASE.replace("[0.25, 0.0, 0.02]", "0.25"), "boxes[0].center", "list of 3 numbers"),
    ("bool_as_number", BASE + "friction: yes\n", "friction", "got bool True"),
    ("bool_in_vector", BASE.replace("0.80, 0.04", "0.80, true"), "boxes[0].size[2]", "got bool True"),
    ("duplicate_key", BASE + "boxes: []\n", "boxes", "each key once per mapping"),
    (
        "duplicate_box_name",
        BASE + "  - {name: box0, center: [0.7, 0, 0.02], size: [0.1, 0.1, 0.04]}\n",
        "boxes[1].name",
        "unique",
    ),
    ("null_description", BASE + "description:\n", "description", "a string, got nothing (null)"),
]


@pytest.mark.parametrize("case, text, key, expected", BAD, ids=[c[0] for c in BAD])
def test_malformed_terrain_rejected(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, case: str, text: str, key: str, expected: str
) -> None:
    monkeypatch.chdir(tmp_path)  # the os.system tag would touch ./PWNED if it ever ran
    path = _write(tmp_path, f"{case}.yaml", text)
    with pytest.raises(ConfigError) as info:
        load_terrain(path)
    err = info.value
    assert err.file == str(path)
    assert err.key == key
    assert expected in err.expected
    message = str(err)
    assert message == f"{path}: {key}: expected {err.expected}"
    assert "\n" not in message
    assert not (tmp_path / "PWNED").exists()


def test_missing_unreadable_and_binary_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as info:
        load_terrain(tmp_path / "nope.yaml")
    assert (info.value.key, info.value.file) == ("<file>", str(tmp_path / "nope.yaml"))
    assert "no such file" in info.value.expected
    with pytest.raises(ConfigError, match="got a directory"):
        load_terrain(tmp_path)
    bad = _write(tmp_path, "latin1.yaml", BASE.replace("name: t", "name: caf\xe9").encode("latin-1"))
    with pytest.raises(ConfigError, match="UTF-8"):
        load_terrain(bad)


def test_ground_tolerance(tmp_path: Path) -> None:
    ok = _write(tmp_path, "ok.yaml", BASE.replace("[0.25, 0.0, 0.02]", "[0.25, 0.0, 0.0199999999995]"))
    assert load_terrain(ok).boxes[0].bottom == pytest.approx(-5e-13)
    bad = _write(tmp_path, "bad.yaml", BASE.replace("[0.25, 0.0, 0.02]", "[0.25, 0.0, 0.019999]"))
    with pytest.raises(ConfigError, match="box bottom"):
        load_terrain(bad)


# ---------------------------------------------------------------------------------------------
# Defaults, types, start-pose geometry


def test_defaults_and_types(tmp_path: Path) -> None:
    cfg = load_terrain(_write(tmp_path, "min.yaml", BASE))
    assert cfg.description == "" and cfg.friction == 1.0
    assert (cfg.start_y, cfg.start_yaw_deg) == (0.0, 0.0)
    (box,) = cfg.boxes
    assert box.name == "box0" and box.yaw_deg == 0.0
    assert box.center.dtype == np.float64 and box.center.shape == (3,)
    # Ints are numbers too, and come back as floats.
    cfg2 = load_terrain(_write(tmp_path, "int.yaml", BASE.replace("{x: 0.12}", "{x: 1}")))
    assert isinstance(cfg2.goal_x, float) and cfg2.goal_x == 1.0


def test_configs_are_immutable(tmp_path: Path) -> None:
    cfg = load_terrain(_write(tmp_path, "min.yaml", BASE))
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.goal_x = 1.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.boxes[0].name = "x"  # type: ignore[misc]
    with pytest.raises(ValueError):
        cfg.boxes[0].center[0] = 1.0
    # Box copies its inputs: changing the caller's array later cannot move the box.
    src = np.array([0.5, 0.0, 0.02])
    box = Box("b", src, [0.1, 0.1, 0.04])
    src[0] = 9.0
    assert box.center[0] == 0.5
    same = Box("b", [0.5, 0.0, 0.02], (0.1, 0.1, 0.04))
    assert box == same and hash(box) == hash(same)
    assert box != Box("b", [0.5, 0.0, 0.02], (0.1, 0.1, 0.04), yaw_deg=1.0)


def test_nominal_feet_rotate_with_start_yaw(tmp_path: Path) -> None:
    feet = nominal_feet_xy(0.1, -0.2, 90.0)
    # Body-frame (x, y) -> world (-y, x) under a 90 deg yaw, feet LF, RF, LR, RR.
    expected = np.array([[-NOMINAL_FOOT_Y, NOMINAL_FOOT_X], [NOMINAL_FOOT_Y, NOMINAL_FOOT_X],
                         [-NOMINAL_FOOT_Y, -NOMINAL_FOOT_X], [NOMINAL_FOOT_Y, -NOMINAL_FOOT_X]])
    np.testing.assert_allclose(feet, expected + [0.1, -0.2], atol=1e-15)
    # A small post where the LF foot is at 90 deg yaw but not at 0 deg.
    post = (
        f"  - {{name: post, center: [{-NOMINAL_FOOT_Y}, {NOMINAL_FOOT_X}, 0.01], "
        "size: [0.02, 0.02, 0.02]}\n"
    )
    text = "name: t\nstart: {x: 0.0, yaw_deg: YAW}\ngoal: {x: 0.12}\nboxes:\n" + post
    assert len(load_terrain(_write(tmp_path, "a.yaml", text.replace("YAW", "0.0"))).boxes) == 1
    with pytest.raises(ConfigError) as info:
        load_terrain(_write(tmp_path, "b.yaml", text.replace("YAW", "90.0")))
    assert info.value.key == "start"
    assert "LF foot" in info.value.expected and "'post'" in info.value.expected


def test_start_check_uses_yawed_box_footprint(tmp_path: Path) -> None:
    # A box whose axis-aligned bounding box would cover the RF foot, but whose yawed footprint
    # does not: a 45 deg square with its corner pointing at the foot, 1 cm short of it.
    rf = np.array([NOMINAL_FOOT_X, -NOMINAL_FOOT_Y])
    half_diag = 0.05 * math.sqrt(2.0)
    cx = rf[0] + 0.01 + half_diag
    box = {"center": [cx, rf[1], 0.02], "size": [0.1, 0.1, 0.04], "yaw_deg": 45.0}
    data = {"name": "t", "start": {"x": 0.0}, "goal": {"x": 0.5}, "boxes": [box]}
    assert len(terrain_config_from_dict(data).boxes) == 1
    box["center"] = [cx - 0.02, rf[1], 0.02]  # now the corner reaches 1 cm past the foot
    with pytest.raises(ConfigError, match="RF foot"):
        terrain_config_from_dict(data)


# ---------------------------------------------------------------------------------------------
# In-memory configs and writing


def test_from_dict_validates_like_a_file() -> None:
    data = {
        "name": "gen",
        "start": {"x": np.float64(0.0)},
        "goal": {"x": 0.3},
        "boxes": [{"center": np.array([0.3, 0.0, 1e-5]), "size": [0.1, 0.1, 2e-5], "yaw_deg": np.int64(3)}],
    }
    cfg = terrain_config_from_dict(data)
    assert cfg.path is None and len(cfg.sha256) == 64
    assert cfg.boxes[0].yaw_deg == 3.0 and cfg.boxes[0].center[2] == 1e-5
    bad = dict(data, friction=np.bool_(True))
    with pytest.raises(ConfigError) as info:
        terrain_config_from_dict(bad, source="family/step_0007")
    assert str(info.value) == f"family/step_0007: friction: expected {info.value.expected}"
    assert "bool" in info.value.expected
    with pytest.raises(ConfigError, match=r"^<dict>: boxes\[0\]\.size\[1\]: expected a positive"):
        terrain_config_from_dict(dict(data, boxes=[{"center": [0.3, 0, 0.01], "size": [0.1, -1, 0.02]}]))


@pytest.mark.parametrize("path", shipped_obstacles(), ids=lambda p: p.stem)
def test_dump_round_trip_shipped(tmp_path: Path, path: Path) -> None:
    cfg = load_terrain(path)
    out = dump_terrain(cfg, tmp_path / "deep" / f"{cfg.name}.yaml")
    assert out.path == (tmp_path / "deep" / f"{cfg.name}.yaml").resolve()
    assert out.to_dict() == cfg.to_dict()
    assert out.boxes == cfg.boxes
    assert [p.name for p in (tmp_path / "deep").iterdir()] == [f"{cfg.name}.yaml"]  # no temp left
    # The written file is canonical: dumping it again gives the same bytes.
    again = dump_terrain(out, tmp_path / "again.yaml")
    assert again.sha256 == out.sha256


def test_dump_dict_hash_matches_file_and_floats_survive(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    boxes = [
        {
            "name": f"b{i}",
            "center": [float(0.5 + i), float(rng.uniform(-1, 1)), 1e-7],
            "size": [float(rng.uniform(1e-6, 1)), 1.0e20 * 1e-21, 2e-7],
            "yaw_deg": float(rng.uniform(-180, 180)),
        }
        for i in range(5)
    ]
    data = {"name": "gen", "description": "generated: 'quotes', # hash, ünicode", "start": {"x": 0.0},
            "goal": {"x": 3.0}, "friction": 0.7, "boxes": boxes}
    cfg = terrain_config_from_dict(data)
    out = dump_terrain(data, tmp_path / "gen.yaml")
    assert out.sha256 == cfg.sha256  # same canonical bytes
    assert out.description == data["description"]
    for got, want in zip(out.boxes, boxes):  # bit-identical floats after the YAML round trip
        assert got.center.tolist() == want["center"] and got.size.tolist() == want["size"]
        assert got.yaw_deg == want["yaw_deg"]
    with pytest.raises(ConfigError):
        dump_terrain(dict(data, goal={"x": -1.0}), tmp_path / "never.yaml")
    assert not (tmp_path / "never.yaml").exists()
