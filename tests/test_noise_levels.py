"""Tests of the noise levels (configs/noise/*.yaml) and their draws in quadclimb.scenarios: loading
and validation, seeded draws, and what a draw does to a World, to the terrain and to a state
estimate."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pybullet
import pytest

from quadclimb.config import (
    NOISE_DIR,
    load_terrain,
    resolve_obstacle,
    shipped_noise_levels,
    terrain_config_from_dict,
)
from quadclimb.scenarios import (
    NoiseLevel,
    WorldNoise,
    apply_world_noise,
    draw_world_noise,
    estimate_state,
    load_noise_level,
    make_scenarios,
    perturbed_terrain,
)
from quadclimb.schema import ConfigError
from quadclimb.sim import World

MILD_TEXT = (NOISE_DIR / "mild.yaml").read_text()


@pytest.fixture(scope="module")
def levels() -> dict[str, NoiseLevel]:
    return {name: load_noise_level(name) for name in ("none", "mild", "hard")}


@pytest.fixture(scope="module")
def step4():
    return load_terrain(resolve_obstacle("step4cm"))


@pytest.fixture(scope="module")
def four_heights():
    return load_terrain(resolve_obstacle("four_heights"))


def wiggle(world: World, control_steps: int = 120) -> np.ndarray:
    """Reset to the start, shift the weight about with a smooth target wiggle; (steps, 18) Ω."""
    world.reset_to_start()
    q0 = world.targets
    path = np.empty((control_steps, 18))
    for k in range(control_steps):
        world.set_targets(q0 + 0.05 * np.sin(0.1 * k + np.arange(12)))
        world.control_step()
        path[k] = world.omega()
    return path


# ---------------------------------------------------------------------------------------------
# Loading and validation


def test_shipped_levels_load_with_the_documented_numbers(levels):
    assert [p.stem for p in shipped_noise_levels()] == ["hard", "mild", "none"]
    none, mild, hard = levels["none"], levels["mild"], levels["hard"]
    assert load_noise_level(NOISE_DIR / "mild.yaml") == mild  # a path works as the name does
    assert load_noise_level("mild.yaml") == mild
    assert mild.path == (NOISE_DIR / "mild.yaml").resolve()

    # DESIGN.md "Noise, and the world the robot meets".
    assert (mild.friction_scale, mild.mass_scale, mild.torque_cap_scale) == ((0.8, 1.2), (0.95, 1.05), (0.9, 1.0))
    assert (mild.servo_noise_rad, mild.position_sigma_m, mild.orientation_sigma_deg, mild.joint_sigma_rad) == (
        0.002, 0.002, 0.5, 0.001)
    assert (mild.max_height_offset_m, mild.max_position_offset_m) == (0.003, 0.003)

    # `hard` doubles every deviation from nominal; `none` has none.
    def deviations(level: NoiseLevel) -> np.ndarray:
        ranges = [level.friction_scale, level.mass_scale, level.torque_cap_scale]
        return np.array([v - 1.0 for r in ranges for v in r] + [
            level.servo_noise_rad, level.position_sigma_m, level.orientation_sigma_deg, level.joint_sigma_rad,
            level.max_height_offset_m, level.max_position_offset_m])

    assert deviations(hard) == pytest.approx(2.0 * deviations(mild))
    assert np.all(deviations(none) == 0.0)
    assert none.name == "none" and hard.name == "hard"


def _mild_with(tmp_path: Path, old: str, new: str) -> Path:
    assert old in MILD_TEXT
    path = tmp_path / "bad.yaml"
    path.write_text(MILD_TEXT.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "key", "says"),
    [
        ("servo_noise_rad: 0.002", "", "servo_noise_rad", "present"),
        ("name: mild", "name: mild\ngust_m_s: 3.0", "gust_m_s", "unknown key"),
        ("  joint_sigma_rad: 0.001", "", "state_estimate.joint_sigma_rad", "present"),
        ("  joint_sigma_rad: 0.001", "  joint_sigma_rad: 0.001\n  velocity_sigma: 0.1",
         "state_estimate.velocity_sigma", "unknown key"),
        ("position_sigma_m: 0.002", "position_sigma_m: -0.002", "state_estimate.position_sigma_m", ">= 0"),
        ("servo_noise_rad: 0.002", "servo_noise_rad: .nan", "servo_noise_rad", "finite"),
        ("max_height_offset_m: 0.003", "max_height_offset_m: -0.003", "terrain_error.max_height_offset_m", ">= 0"),
        ("friction_scale: [0.8, 1.2]", "friction_scale: [1.2, 0.8]", "friction_scale", "low 1.2 > high 0.8"),
        ("mass_scale: [0.95, 1.05]", "mass_scale: [0.95, 1.0, 1.05]", "mass_scale", "[low, high]"),
        ("torque_cap_scale: [0.9, 1.0]", "torque_cap_scale: [0.0, 1.0]", "torque_cap_scale[0]", "positive"),
        ("torque_cap_scale: [0.9, 1.0]", "torque_cap_scale: 0.9", "torque_cap_scale", "[low, high]"),
        ("kind: noise_level", "kind: bench_suite", "kind", "'noise_level'"),
        ("schema_version: 1", "schema_version: 2", "schema_version", "1"),
        ("schema_version: 1", "schema_version: true", "schema_version", "1"),
    ],
)
def test_bad_file_is_one_config_error_naming_file_and_key(tmp_path, old, new, key, says):
    path = _mild_with(tmp_path, old, new)
    with pytest.raises(ConfigError) as info:
        load_noise_level(path)
    err = info.value
    assert (err.file, err.key) == (str(path), key)
    assert says in err.expected
    assert "\n" not in str(err)


def test_unknown_name_and_empty_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # names resolve in configs/noise/ whatever the working directory
    with pytest.raises(ConfigError) as info:
        load_noise_level("medium")
    assert info.value.key == "noise" and all(name in info.value.expected for name in ("none", "mild", "hard"))
    assert load_noise_level("hard").name == "hard"
    (tmp_path / "empty.yaml").write_text("")
    with pytest.raises(ConfigError, match="empty.yaml: <root>: expected a mapping"):
        load_noise_level("empty.yaml")
    # A section written as a number: the last section, so nothing else is left out with it.
    (tmp_path / "flat_section.yaml").write_text(MILD_TEXT[: MILD_TEXT.index("terrain_error:")] + "terrain_error: 0.003\n")
    with pytest.raises(ConfigError, match="flat_section.yaml: terrain_error: expected a mapping"):
        load_noise_level("flat_section.yaml")


# ---------------------------------------------------------------------------------------------
# Seeded draws


def test_same_seed_same_draw_and_different_seeds_differ(levels, four_heights):
    mild = levels["mild"]
    a, b = draw_world_noise(mild, 11, four_heights), draw_world_noise(mild, 11, four_heights)
    assert a == b
    other = draw_world_noise(mild, 12, four_heights)
    for name in ("foot_friction_scales", "link_mass_scales", "torque_cap_scales", "box_offsets_m"):
        assert getattr(other, name) != getattr(a, name), name
    for rng_of in (WorldNoise.servo_rng, WorldNoise.estimate_rng):
        assert np.array_equal(rng_of(a).normal(size=8), rng_of(b).normal(size=8))
        assert not np.array_equal(rng_of(a).normal(size=8), rng_of(other).normal(size=8))
    # Separate streams: the servo noise is not the scenario's of the same seed, nor the estimate's.
    assert not np.array_equal(a.servo_rng().normal(size=8), a.estimate_rng().normal(size=8))
    scenario = make_scenarios(0, 1)[0]
    same_seed = draw_world_noise(mild, scenario.seed, four_heights)
    assert not np.array_equal(scenario.rng().normal(size=8), same_seed.servo_rng().normal(size=8))

    # Draws are in range, and one factor's draw does not depend on another (the box count).
    assert all(0.8 <= k <= 1.2 for k in (*a.foot_friction_scales, a.link_friction_scale))
    assert len(a.link_mass_scales) == 17 and all(0.95 <= k <= 1.05 for k in a.link_mass_scales)
    assert len(a.torque_cap_scales) == 12 and all(0.9 <= k <= 1.0 for k in a.torque_cap_scales)
    flat = draw_world_noise(mild, 11, load_terrain(resolve_obstacle("flat")))
    assert flat.box_offsets_m == () and flat.foot_friction_scales == a.foot_friction_scales
    assert flat.torque_cap_scales == a.torque_cap_scales and flat.link_mass_scales == a.link_mass_scales

    # One seed perturbs `hard` the same way as `mild`, twice as far; `none` draws the nominal world.
    hard = draw_world_noise(levels["hard"], 11, four_heights)
    assert np.array(hard.foot_friction_scales) - 1.0 == pytest.approx(2.0 * (np.array(a.foot_friction_scales) - 1.0))
    assert np.array(hard.box_offsets_m) == pytest.approx(2.0 * np.array(a.box_offsets_m))
    none = draw_world_noise(levels["none"], 11, four_heights)
    assert set(none.foot_friction_scales + none.link_mass_scales + none.torque_cap_scales) == {1.0}
    assert np.all(np.array(none.box_offsets_m) == 0.0)


def test_same_draw_in_another_process(levels, four_heights):
    code = (
        "import json; from quadclimb.config import load_terrain, resolve_obstacle; "
        "from quadclimb.scenarios import draw_world_noise, load_noise_level; "
        "noise = draw_world_noise(load_noise_level('mild'), 11, load_terrain(resolve_obstacle('four_heights'))); "
        "print(json.dumps({**noise.to_dict(), 'servo': noise.servo_rng().normal(size=4).tolist(), "
        "'estimate': noise.estimate_rng().normal(size=4).tolist()}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    here = draw_world_noise(levels["mild"], 11, four_heights)
    expected = {**here.to_dict(), "servo": here.servo_rng().normal(size=4).tolist(),
                "estimate": here.estimate_rng().normal(size=4).tolist()}
    assert json.loads(out.stdout) == json.loads(json.dumps(expected))


# ---------------------------------------------------------------------------------------------
# Applying a draw to a World


def test_none_leaves_the_world_exactly_nominal(levels, step4):
    noise = draw_world_noise(levels["none"], 5, step4)
    robot_terrain = perturbed_terrain(step4, noise)
    assert robot_terrain.boxes == step4.boxes
    with World(step4) as nominal, World(robot_terrain) as robot:
        apply_world_noise(robot, noise)
        assert np.array_equal(wiggle(robot), wiggle(nominal))
        assert robot.compact_state() == nominal.compact_state()


def _lateral_friction(body: int, link: int, client: int) -> float:
    return pybullet.getDynamicsInfo(body, link, physicsClientId=client)[1]


def test_mild_changes_friction_per_pair_masses_and_torque_caps(levels, step4):
    noise = draw_world_noise(levels["mild"], 5, step4)
    with World(step4) as nominal, World(perturbed_terrain(step4, noise)) as w:
        apply_world_noise(w, noise)
        apply_world_noise(w, noise)  # relative to nominal: applying twice does not compound
        s, c, rid = w.settings, w.client, w.robot_id

        # Friction: Bullet multiplies the two surfaces' coefficients, the terrain keeps the
        # file's, so each foot's pairs are scaled once by that foot's factor, and they differ.
        foot_ids = w._foot_ids
        feet = np.array([_lateral_friction(rid, f, c) for f in foot_ids])
        assert feet == pytest.approx(s.foot_friction * np.array(noise.foot_friction_scales), rel=1e-6)
        assert np.array_equal(w.foot_frictions, feet) and len(set(feet.tolist())) == 4
        assert all(_lateral_friction(b, -1, c) == pytest.approx(step4.friction) for b in w.terrain_bodies)
        for pair, foot in enumerate(feet):
            assert foot * step4.friction == pytest.approx(s.foot_friction * step4.friction * noise.foot_friction_scales[pair])
        others = [link for link in range(-1, pybullet.getNumJoints(rid, physicsClientId=c)) if link not in foot_ids]
        link_value = s.link_friction * noise.link_friction_scale
        assert all(_lateral_friction(rid, link, c) == pytest.approx(link_value, rel=1e-6) for link in others)
        assert w.friction == {"foot": None, "links": link_value, "terrain": step4.friction}

        # Masses: body and every leg link, each with its own factor, inertia scaled alike.
        links = (-1, *w._link_ids)
        for link, scale in zip(links, noise.link_mass_scales):
            mass0, _, inertia0 = pybullet.getDynamicsInfo(nominal.robot_id, link, physicsClientId=nominal.client)[:3]
            mass, _, inertia = pybullet.getDynamicsInfo(rid, link, physicsClientId=c)[:3]
            assert mass == pytest.approx(mass0 * scale, rel=1e-9)
            assert np.array(inertia) == pytest.approx(np.array(inertia0) * scale, rel=1e-6)
        assert w.link_masses == pytest.approx(nominal.link_masses * np.array(noise.link_mass_scales))
        assert not np.allclose(w.link_masses, nominal.link_masses)

        # Torque caps: a hip-pitch target 0.6 rad down saturates those servos in the first sim
        # step, where PyBullet reports exactly the cap; nothing ever exceeds its own cap.
        caps = s.servo_force * np.array(noise.torque_cap_scales)
        assert w.servo_forces == pytest.approx(caps) and np.all(caps < s.servo_force)
        snap = w.snapshot()
        w.set_friction(terrain=0.5)
        w.set_friction(terrain=step4.friction)
        w.restore(snap)  # dynamics parameters, not state: a restore keeps them
        w.remove_snapshot(snap)
        for world, expected in ((w, caps), (nominal, np.full(12, s.servo_force))):
            world.reset_to_start()
            drop = np.zeros(12)
            drop[1::3] = -0.6
            world.set_targets(world.targets + drop)
            world.step(1)
            torques = np.abs(world.applied_torques())
            assert torques[1::3] == pytest.approx(expected[1::3], rel=1e-9)
            for _ in range(20):
                world.step(1)
                assert np.all(np.abs(world.applied_torques()) <= expected + 1e-9)

        # And the world moves differently from the nominal one.
        assert np.abs(wiggle(w)[-1, :3] - wiggle(nominal)[-1, :3]).max() > 1e-5


def test_world_setters_refuse_bad_values(step4):
    with World(step4) as w:
        with pytest.raises(ValueError, match="foot frictions"):
            w.set_foot_frictions([1.0, 1.0, 1.0])
        with pytest.raises(ValueError, match="link mass scales"):
            w.set_link_mass_scales([1.0] * 17 + [1.0])
        with pytest.raises(ValueError, match="servo forces"):
            w.set_servo_forces([0.294] * 11 + [-0.1])


# ---------------------------------------------------------------------------------------------
# Terrain error


def test_terrain_error_moves_every_box_within_bounds_and_leaves_the_plan_terrain(levels, four_heights):
    file_terrain = load_terrain(resolve_obstacle("four_heights"))
    bound = levels["mild"].max_position_offset_m
    assert levels["mild"].max_height_offset_m == bound
    moved_any = np.zeros((len(four_heights.boxes), 3), dtype=bool)
    for seed in range(20):
        noise = draw_world_noise(levels["mild"], seed, four_heights)
        robot_terrain = perturbed_terrain(four_heights, noise)
        for k, (box, moved) in enumerate(zip(four_heights.boxes, robot_terrain.boxes)):
            offset = np.array([*(moved.center[:2] - box.center[:2]), moved.top - box.top])
            assert np.all(np.abs(offset) <= bound + 1e-15)
            assert abs(moved.bottom) < 1e-12  # a box on the ground stays on it
            assert np.array_equal(moved.size[:2], box.size[:2]) and moved.yaw_deg == box.yaw_deg
            moved_any[k] |= np.abs(offset) > 0.5 * bound
    assert moved_any.all()  # over 20 seeds every box moved noticeably along x, y and z
    # The planner's terrain is the file's, untouched.
    assert four_heights.boxes == file_terrain.boxes and four_heights.sha256 == file_terrain.sha256
    assert robot_terrain.start_x == four_heights.start_x and robot_terrain.goal_x == four_heights.goal_x

    # The World built from it is the robot's world: its boxes stand where the draw put them.
    with World(robot_terrain) as w:
        for body, box in zip(w.terrain_bodies[1:], robot_terrain.boxes):
            pos = pybullet.getBasePositionAndOrientation(body, physicsClientId=w.client)[0]
            half = pybullet.getCollisionShapeData(body, -1, physicsClientId=w.client)[0][3]
            assert np.array(pos) == pytest.approx(box.center, abs=1e-12)
            assert pos[2] + 0.5 * half[2] == pytest.approx(box.top, abs=1e-12)

    with pytest.raises(ValueError, match="boxes"):
        perturbed_terrain(load_terrain(resolve_obstacle("step4cm")), noise)


def test_terrain_error_moves_a_floating_box_whole(levels):
    ledge = terrain_config_from_dict({
        "name": "ledge", "start": {"x": 0.0}, "goal": {"x": 0.3},
        "boxes": [{"name": "ledge", "center": [0.3, 0.0, 0.1], "size": [0.1, 0.4, 0.02]}],
    })
    noise = draw_world_noise(levels["hard"], 3, ledge)
    (box,), (moved,) = ledge.boxes, perturbed_terrain(ledge, noise).boxes
    assert np.array_equal(moved.size, box.size)
    assert moved.center - box.center == pytest.approx(np.array(noise.box_offsets_m[0]))


# ---------------------------------------------------------------------------------------------
# State estimate


def test_state_estimate_has_the_level_sigmas(levels, step4):
    with World(step4) as w:
        omega = w.omega()
    rng = np.random.default_rng(0)
    many = np.tile(omega, (20000, 1))
    for name, factor in (("mild", 1.0), ("hard", 2.0)):
        errors = estimate_state(levels[name], many, rng) - many
        expected = factor * np.repeat([0.002, math.radians(0.5), 0.001], [3, 3, 12])
        assert errors.std(axis=0) == pytest.approx(expected, rel=0.05)
        assert np.all(np.abs(errors.mean(axis=0)) < 0.05 * expected)
        assert np.abs(np.corrcoef(errors.T) - np.eye(18)).max() < 0.05  # independent components

    assert np.array_equal(estimate_state(levels["none"], omega, rng), omega)
    noise = draw_world_noise(levels["mild"], 2, step4)
    one = estimate_state(levels["mild"], omega, noise.estimate_rng())
    assert one.shape == (18,) and np.array_equal(one, estimate_state(levels["mild"], omega, noise.estimate_rng()))
    with pytest.raises(ValueError, match="18"):
        estimate_state(levels["mild"], omega[:12], rng)


# ---------------------------------------------------------------------------------------------
# The ablation levels (configs/noise/ablation/, scripts/noise_ablation.py)

# Which NoiseLevel fields each ablation component keeps from its level.
ABLATION_FIELDS = {
    "servo": ("servo_noise_rad",),
    "estimate": ("position_sigma_m", "orientation_sigma_deg", "joint_sigma_rad"),
    "terrain": ("max_height_offset_m", "max_position_offset_m"),
    "dynamics": ("friction_scale", "mass_scale", "torque_cap_scale"),
}
ALL_FIELDS = sum(ABLATION_FIELDS.values(), ())


@pytest.mark.parametrize("level_name", ["mild", "hard"])
@pytest.mark.parametrize("component", sorted(ABLATION_FIELDS))
def test_an_ablation_level_is_its_level_with_one_factor_and_the_same_draws(levels, four_heights, level_name,
                                                                            component):
    level = levels[level_name]
    ablation = load_noise_level(NOISE_DIR / "ablation" / f"{level_name}_{component}.yaml")
    assert ablation.name == f"{level_name}_{component}"
    for name in ALL_FIELDS:
        value, full = getattr(ablation, name), getattr(level, name)
        if name in ABLATION_FIELDS[component]:
            assert value == full, name
        elif name in ABLATION_FIELDS["estimate"]:
            # Not 0: a sigma above 0 keeps the leg odometry of every noisy level running.
            assert 0.0 < value <= 1e-9, name
        else:
            assert value in (0.0, (1.0, 1.0)), name
    # The factor kept is drawn as the level draws it for the same seed; the others are nominal.
    whole, alone = draw_world_noise(level, 7, four_heights), draw_world_noise(ablation, 7, four_heights)
    draws = {"dynamics": ("foot_friction_scales", "link_mass_scales", "torque_cap_scales"),
             "terrain": ("box_offsets_m",)}
    for factor, names in draws.items():
        for name in names:
            if factor == component:
                assert getattr(alone, name) == getattr(whole, name), name
            else:
                assert set(np.ravel(getattr(alone, name))) <= {0.0, 1.0}, name
    for rng_of in (WorldNoise.servo_rng, WorldNoise.estimate_rng):  # the same streams, other scales
        assert np.array_equal(rng_of(alone).normal(size=8), rng_of(whole).normal(size=8))
