"""The one noise model: how the world a rollout, replay or execution runs in differs from the nominal one.

It describes noise in two ways, each applying every factor once and in one way.

PEGASUS scenarios (policy search, evaluation, noisy open-loop replay). PEGASUS (Ng & Jordan, 2000)
turns a noisy simulator into a deterministic objective by fixing, in advance, the random numbers of
a set of scenarios. A `Scenario` is one such frozen draw; training, evaluation and noisy open-loop
replay all draw it with `draw_scenario` and put it into a World with `apply_scenario`:
- friction: the terrain's lateral friction times `friction_scale`. PyBullet multiplies the two
  surfaces' coefficients of a contact pair, so this scales every foot-terrain (and link-terrain)
  pair exactly once: the documented x U(0.8, 1.2) is the true range of the combined coefficient;
- body mass times `mass_scale` (inertia scaled with it);
- servo targets: Gaussian noise of std `servo_noise_std` on every target sent, drawn from
  `Scenario.rng()` by the caller of `set_targets` (the move loop, the replay);
- start posture: `joint_perturbation` added to the initial joint angles (rollouts only; a replay
  starts from the plan's recorded state).
The same seed gives the same scenario, whatever process draws it.

A scenario may instead carry a noise level (`make_scenarios(..., level=)`, `train-lowlevel
--scenario-noise`): then its dynamics are the level's draw for the scenario's seed
(`draw_world_noise`: per-foot friction, every link's mass, every servo's torque cap, put into a
world of its own by `rollout.WorldPool`), its servo noise is the level's, and its start posture
is perturbed as above. The level's terrain error and state-estimate noise are not in it: a
single-foot task's goal and the controller's map are the terrain file's, and the controller reads
the true state, as in the planner's world.

Noise levels (DESIGN.md "Noise, and the world the robot meets"; `configs/noise/{none,mild,hard}.yaml`,
format in docs/noise_levels.md): the world the robot meets, which the planner never sees.
`load_noise_level` reads a `NoiseLevel`; `draw_world_noise` freezes every random factor of one
seed into a `WorldNoise`:
- friction: each contact pair's coefficient scaled once. Bullet combines a pair as the product of
  its two surfaces' coefficients (`btManifoldResult::calculateCombinedFriction`), so a pair can
  only be scaled through one of its surfaces: each foot gets its own factor (the terrain stays
  the file's), which scales every pair that foot makes with the ground and the boxes exactly once,
  and the other links get one factor for their pairs. The feet differ from one another; the
  surfaces a foot touches do not (that would scale some pairs twice);
- masses: the body and every leg link (coxa, femur, tibia, foot) each with its own factor, inertia
  scaled with it (`World.set_link_mass_scales`);
- servos: each servo's torque cap with its own factor (`World.set_servo_forces`), and Gaussian
  noise of `servo_noise_rad` on every target sent, which the caller of `set_targets` draws from
  `WorldNoise.servo_rng()`;
- terrain error: each box of the robot's world moved in x and y and its top face moved in z,
  each by up to the level's bound (`perturbed_terrain`; a World built from it is the robot's
  world, while the planner keeps the file's terrain);
- state estimate (the camera array and IMU of paper footnote 11): `estimate_state` adds Gaussian
  noise to the measured body position, orientation and joint encoders, from
  `WorldNoise.estimate_rng()`.
`apply_world_noise` puts the dynamics factors into a World.

Seeds: each factor of a noise level has its own stream, `SeedSequence([seed, "nois", factor])`,
apart from the scenarios' `[seed, 0]` and `[seed, 1]`: adding noise levels left every scenario draw
bit-identical, and one factor's draw depends on no other (a terrain with one more box changes no
friction). A range is drawn as low + (high - low) u, so one seed perturbs `mild` and `hard` in the
same directions, `hard` further, and `none` (every range [1, 1], every sigma 0) draws exactly the
nominal world. The scenarios are not re-expressed through noise levels: they scale the terrain's
coefficient for all pairs alike, the body mass only, from one stream in a fixed order, and their
draws drive trained parameters and committed results.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb.config import GROUND_TOLERANCE, TerrainConfig, resolve_noise_level, terrain_config_from_dict
from quadclimb.robot import N_JOINTS, N_STATE, RobotModel, load_robot
from quadclimb.schema import Checker, check_number, describe, join_key, read_yaml_file
from quadclimb.sim import World


@dataclass(frozen=True)
class NoiseModel:
    """How much the simulator is perturbed in each scenario (standard deviations or ranges)."""

    servo_noise_std: float = 0.002  # rad, Gaussian noise on every commanded servo target
    friction_range: tuple[float, float] = (0.8, 1.2)  # multiplier on every contact pair's friction
    joint_perturbation_std: float = 0.01  # rad, added to the initial stance's joint angles
    mass_range: tuple[float, float] = (0.95, 1.05)  # multiplier on the body link's mass


@dataclass(frozen=True)
class Scenario:
    """One frozen draw of the simulator's randomness. `seed` also seeds the per-step servo noise
    of the move itself (`rng()`, passed to `move_foot` as its Generator). With `noise_level` set,
    the world's dynamics are that level's draw for `seed` (`draw_world_noise`) and
    `friction_scale` and `mass_scale` are 1 (module docstring)."""

    seed: int
    servo_noise_std: float
    friction_scale: float
    joint_perturbation: tuple[float, ...]  # 12 rad
    mass_scale: float
    noise_level: NoiseLevel | None = None

    def rng(self) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence([self.seed, 1]))


NOMINAL_JOINT_PERTURBATION = (0.0,) * 12


def nominal_scenario(seed: int = 0) -> Scenario:
    """No noise at all (the planner's world)."""
    return Scenario(seed, 0.0, 1.0, NOMINAL_JOINT_PERTURBATION, 1.0)


def draw_scenario(seed: int, noise: NoiseModel = NoiseModel()) -> Scenario:
    """The scenario of `seed`: friction, joint perturbation and mass drawn in that order from a
    Generator of `SeedSequence([seed, 0])`."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    return Scenario(
        seed=seed,
        servo_noise_std=noise.servo_noise_std,
        friction_scale=float(rng.uniform(*noise.friction_range)),
        joint_perturbation=tuple(float(v) for v in rng.normal(0.0, noise.joint_perturbation_std, 12)),
        mass_scale=float(rng.uniform(*noise.mass_range)),
    )


def draw_level_scenario(seed: int, level: NoiseLevel, noise: NoiseModel = NoiseModel()) -> Scenario:
    """The scenario of `seed` in the worlds of a noise level: the level's dynamics draw for
    `seed` (applied by `rollout.WorldPool`) and servo noise, and the start posture perturbed as
    `draw_scenario(seed, noise)` perturbs it."""
    return replace(draw_scenario(seed, noise), servo_noise_std=level.servo_noise_rad, friction_scale=1.0, mass_scale=1.0,
                   noise_level=level)


def make_scenarios(
    seed: int, count: int, noise: NoiseModel = NoiseModel(), level: NoiseLevel | None = None
) -> list[Scenario]:
    """`count` scenarios from one seed. Scenario 0 is always noise-free, so a search also keeps
    the nominal simulator in view; the others are `draw_scenario`'s, or with `level` the noise
    level's (`draw_level_scenario`) from the same seeds."""
    scenarios = []
    for k in range(count):
        scenario_seed = int(np.random.SeedSequence([seed, k]).generate_state(1)[0])
        if k == 0:
            scenarios.append(nominal_scenario(scenario_seed))
        elif level is None:
            scenarios.append(draw_scenario(scenario_seed, noise))
        else:
            scenarios.append(draw_level_scenario(scenario_seed, level, noise))
    return scenarios


def apply_scenario(world: World, scenario: Scenario) -> None:
    """Put the scenario's dynamics parameters into `world`: the terrain friction scaled once (the
    feet and other links keep their nominal coefficients) and the body mass. These are not part
    of a saved state, so call it before every rollout, after or before a restore alike. A
    scenario of a noise level goes into a world of its own instead (`apply_level_scenario`)."""
    if scenario.noise_level is not None:
        raise ValueError("a scenario of a noise level is put into its own world with apply_level_scenario")
    world.set_friction(
        foot=world.settings.foot_friction,
        terrain=world.cfg.friction * scenario.friction_scale,
        links=world.settings.link_friction,
    )
    world.set_body_mass(world.robot.body.mass * scenario.mass_scale)


# --------------------------------------------------------------------------------------------
# Noise levels: the world the robot meets (configs/noise/*.yaml)

NOISE_LEVEL_KIND = "noise_level"
NOISE_LEVEL_SCHEMA_VERSION = 1

_LEVEL_KEYS = ("schema_version", "kind", "name", "description", "friction_scale", "mass_scale",
               "torque_cap_scale", "servo_noise_rad", "state_estimate", "terrain_error")
_ESTIMATE_KEYS = ("position_sigma_m", "orientation_sigma_deg", "joint_sigma_rad")
_TERRAIN_ERROR_KEYS = ("max_height_offset_m", "max_position_offset_m")


@dataclass(frozen=True)
class NoiseLevel:
    """How far the robot's world may differ from the planner's: one validated noise level file.

    Attributes:
        name: the level's name (`none`, `mild`, `hard`).
        description: free text.
        friction_scale: (low, high): each contact pair's friction coefficient x U(low, high).
        mass_scale: (low, high): the body's and each leg link's mass (and inertia) x U(low, high).
        torque_cap_scale: (low, high): each servo's torque cap x U(low, high); below 1 the servo
            sags sooner in crouched postures and high steps.
        servo_noise_rad: rad, std of the Gaussian noise on every servo target sent.
        position_sigma_m: m, std of the body position estimate's error on each axis.
        orientation_sigma_deg: deg, std of the roll, pitch and yaw estimates' errors.
        joint_sigma_rad: rad, std of each joint encoder's error.
        max_height_offset_m: m, each box's top face moves by U(-this, +this).
        max_position_offset_m: m, each box moves along world x and along world y by U(-this, +this).
        path: the resolved file it came from (None for a level built in code).
    """

    name: str
    description: str
    friction_scale: tuple[float, float]
    mass_scale: tuple[float, float]
    torque_cap_scale: tuple[float, float]
    servo_noise_rad: float
    position_sigma_m: float
    orientation_sigma_deg: float
    joint_sigma_rad: float
    max_height_offset_m: float
    max_position_offset_m: float
    path: Path | None = None

    @cached_property
    def estimate_sigmas(self) -> np.ndarray:
        """(18,) std of each component of an estimated Ω (m, rad): position, roll/pitch/yaw, joints."""
        sigmas = np.repeat(
            [self.position_sigma_m, math.radians(self.orientation_sigma_deg), self.joint_sigma_rad], [3, 3, N_JOINTS]
        )
        sigmas.setflags(write=False)
        return sigmas


def _mapping_with(chk: Checker, value: Any, key: str, allowed: tuple[str, ...], required: tuple[str, ...]) -> Mapping:
    """`value` as a mapping whose keys are all in `allowed` and include every one of `required`."""
    mapping = chk.mapping(value, key, allowed, f"a mapping with the keys {', '.join(allowed)}")
    for k in required:
        if k not in mapping:
            raise chk.fail(join_key(key, k), "this key to be present (required in a noise level)")
    return mapping


def _scale_range(chk: Checker, value: Any, key: str) -> tuple[float, float]:
    what = "a range [low, high] of two positive numbers with low <= high"
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise chk.fail(key, f"{what}, got {describe(value)}")
    low, high = (chk.number(v, f"{key}[{i}]", positive=True) for i, v in enumerate(value))
    if low > high:
        raise chk.fail(key, f"{what}, got low {low:g} > high {high:g}")
    return low, high


def load_noise_level(path_or_name: str | os.PathLike) -> NoiseLevel:
    """Read and validate a noise level: a file path, or a shipped level's name (`mild` means
    `configs/noise/mild.yaml`, looked up as `config.resolve_noise_level` does). Every key is
    required and no other is allowed (`description` may be left out); ranges are [low, high] of
    positive numbers, sigmas and offsets are >= 0. Raises ConfigError (one line naming the file
    and the key) on any problem."""
    path = resolve_noise_level(path_or_name)
    # Errors name the file as given, or the shipped file a bare name stood for.
    source = str(path_or_name) if Path(path_or_name).expanduser().is_file() else str(path)
    chk = Checker(source)
    data = read_yaml_file(path, "noise level file")
    if data is None:
        raise chk.fail("<root>", f"a mapping with the keys {', '.join(_LEVEL_KEYS)} (the file is empty)")
    top = _mapping_with(chk, data, "", _LEVEL_KEYS, tuple(k for k in _LEVEL_KEYS if k != "description"))
    if top["kind"] != NOISE_LEVEL_KIND:
        raise chk.fail("kind", f"{NOISE_LEVEL_KIND!r}, got {top['kind']!r}")
    version = top["schema_version"]
    if isinstance(version, bool) or version != NOISE_LEVEL_SCHEMA_VERSION:
        raise chk.fail("schema_version", f"{NOISE_LEVEL_SCHEMA_VERSION}, got {version!r}")
    estimate = _mapping_with(chk, top["state_estimate"], "state_estimate", _ESTIMATE_KEYS, _ESTIMATE_KEYS)
    terrain = _mapping_with(chk, top["terrain_error"], "terrain_error", _TERRAIN_ERROR_KEYS, _TERRAIN_ERROR_KEYS)

    def non_negative(value: Any, key: str) -> float:
        return check_number(value, source, key, 0.0)

    return NoiseLevel(
        name=chk.string(top["name"], "name", nonempty=True),
        description=chk.string(top.get("description", ""), "description", nonempty=False),
        friction_scale=_scale_range(chk, top["friction_scale"], "friction_scale"),
        mass_scale=_scale_range(chk, top["mass_scale"], "mass_scale"),
        torque_cap_scale=_scale_range(chk, top["torque_cap_scale"], "torque_cap_scale"),
        servo_noise_rad=non_negative(top["servo_noise_rad"], "servo_noise_rad"),
        position_sigma_m=non_negative(estimate["position_sigma_m"], "state_estimate.position_sigma_m"),
        orientation_sigma_deg=non_negative(estimate["orientation_sigma_deg"], "state_estimate.orientation_sigma_deg"),
        joint_sigma_rad=non_negative(estimate["joint_sigma_rad"], "state_estimate.joint_sigma_rad"),
        max_height_offset_m=non_negative(terrain["max_height_offset_m"], "terrain_error.max_height_offset_m"),
        max_position_offset_m=non_negative(terrain["max_position_offset_m"], "terrain_error.max_position_offset_m"),
        path=path,
    )


# --------------------------------------------------------------------------------------------
# One seed's draw of a noise level, and putting it into the robot's world

# "nois" in ASCII: a word no other stream of quadclimb starts with, so these streams share no
# SeedSequence with the scenarios' [seed, 0] and [seed, 1] or the searches' [seed, 7919, i].
_NOISE_LEVEL_STREAM = 0x6E6F6973
# One stream per factor (numbered from 1: SeedSequence pads entropy with zeros, so a trailing 0
# would make [seed, tag, 0] the same sequence as [seed, tag]).
_FRICTION, _MASS, _TORQUE_CAP, _TERRAIN, _SERVO_TARGETS, _STATE_ESTIMATE = range(1, 7)


def _stream(seed: int, factor: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed), _NOISE_LEVEL_STREAM, factor]))


def _uniform(seed: int, factor: int, bounds: tuple[float, float], n: int) -> tuple[float, ...]:
    return tuple(float(v) for v in _stream(seed, factor).uniform(bounds[0], bounds[1], n))


@dataclass(frozen=True)
class WorldNoise:
    """One seed's frozen draw of a noise level: every number by which the robot's world differs
    from the planner's. Same level and seed, same record, in any process.

    Attributes:
        seed: the seed it was drawn from (also seeds `servo_rng` and `estimate_rng`).
        level: the noise level drawn (its sigmas are used as they are, per target or estimate).
        foot_friction_scales: (4,) LF, RF, LR, RR: factor on every contact pair of that foot.
        link_friction_scale: factor on every contact pair of the robot's other links.
        link_mass_scales: (17,) body, then `robot.link_names` order (per leg coxa, femur, tibia,
            foot): factor on that link's mass and inertia.
        torque_cap_scales: (12,) `robot.joint_names` order: factor on that servo's torque cap.
        box_offsets_m: per box of the terrain file, (dx, dy, dz) m: the box moved along world x
            and y, and its top face moved by dz.
    """

    seed: int
    level: NoiseLevel
    foot_friction_scales: tuple[float, ...]
    link_friction_scale: float
    link_mass_scales: tuple[float, ...]
    torque_cap_scales: tuple[float, ...]
    box_offsets_m: tuple[tuple[float, float, float], ...]

    def servo_rng(self) -> np.random.Generator:
        """A fresh Generator for the Gaussian servo-target noise (std `level.servo_noise_rad`),
        the same stream for the same seed; pass it to the moves as `Scenario.rng()` is."""
        return _stream(self.seed, _SERVO_TARGETS)

    def estimate_rng(self) -> np.random.Generator:
        """A fresh Generator for `estimate_state`, the same stream for the same seed."""
        return _stream(self.seed, _STATE_ESTIMATE)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-ready, floats round-trip exactly) for a run's record."""
        return {
            "seed": self.seed,
            "level": self.level.name,
            "foot_friction_scales": list(self.foot_friction_scales),
            "link_friction_scale": self.link_friction_scale,
            "link_mass_scales": list(self.link_mass_scales),
            "torque_cap_scales": list(self.torque_cap_scales),
            "box_offsets_m": [list(offset) for offset in self.box_offsets_m],
            "servo_noise_rad": self.level.servo_noise_rad,
        }


def draw_world_noise(
    level: NoiseLevel, seed: int, terrain: TerrainConfig, robot: RobotModel | None = None
) -> WorldNoise:
    """Draw every factor of `level` for `seed` (a non-negative int), each from its own stream
    (module docstring): ranges uniform, box offsets uniform within the level's bounds, one
    offset per box of `terrain` (the planner's file). `robot` (default: the shipped URDF) sets
    how many links get a mass factor."""
    robot = robot if robot is not None else load_robot()
    friction = _uniform(seed, _FRICTION, level.friction_scale, 5)
    offsets = _stream(seed, _TERRAIN).uniform(-1.0, 1.0, (len(terrain.boxes), 3)) * np.array(
        [level.max_position_offset_m, level.max_position_offset_m, level.max_height_offset_m]
    )
    return WorldNoise(
        seed=int(seed),
        level=level,
        foot_friction_scales=friction[:4],
        link_friction_scale=friction[4],
        link_mass_scales=_uniform(seed, _MASS, level.mass_scale, 1 + len(robot.link_names)),
        torque_cap_scales=_uniform(seed, _TORQUE_CAP, level.torque_cap_scale, N_JOINTS),
        box_offsets_m=tuple((float(dx), float(dy), float(dz)) for dx, dy, dz in offsets),
    )


def apply_world_noise(world: World, noise: WorldNoise) -> None:
    """Put the drawn dynamics into `world` (a World built from `perturbed_terrain`), each factor
    once and relative to the nominal settings, so calling it again changes nothing: each foot's
    friction `settings.foot_friction` x its factor, the other links' `settings.link_friction` x
    theirs, the terrain's the file's own; link masses and inertias x their factors; each servo's
    torque cap `settings.servo_force` x its factor. These are dynamics parameters, not state:
    restores and resets keep them. The servo-target and state-estimate noise are drawn per call
    by their users (`WorldNoise.servo_rng`, `estimate_state`)."""
    settings = world.settings
    world.set_foot_frictions([settings.foot_friction * k for k in noise.foot_friction_scales])
    world.set_friction(terrain=world.cfg.friction, links=settings.link_friction * noise.link_friction_scale)
    world.set_link_mass_scales(noise.link_mass_scales)
    world.set_servo_forces([settings.servo_force * k for k in noise.torque_cap_scales])


def apply_level_scenario(world: World, scenario: Scenario) -> None:
    """Put a noise level scenario's dynamics into a freshly built `world` that serves this
    scenario only: the level's draw for the scenario's seed (`apply_world_noise`; the terrain
    stays the file's, so the box offsets drawn are not used)."""
    if scenario.noise_level is None:
        raise ValueError("apply_level_scenario needs a scenario of a noise level (make_scenarios(..., level=))")
    apply_world_noise(world, draw_world_noise(scenario.noise_level, scenario.seed, world.cfg, world.robot))


def perturbed_terrain(terrain: TerrainConfig, noise: WorldNoise) -> TerrainConfig:
    """The robot's terrain: `terrain` (the planner's, left untouched) with each box moved by its
    drawn offset. A box is shifted by (dx, dy) in the world frame; its top face moves by dz. A box
    standing on the ground stays on it (its height changes by dz, never below half its own, so a
    thin plate cannot vanish); a box above the ground is moved up or down whole. Start, goal and
    friction are the file's. Raises ValueError when `noise` was drawn for another number of
    boxes, and ConfigError when the moved boxes make an invalid terrain (a box over the start)."""
    if len(noise.box_offsets_m) != len(terrain.boxes):
        raise ValueError(
            f"noise drawn for {len(noise.box_offsets_m)} boxes, terrain {terrain.name!r} has {len(terrain.boxes)}"
        )
    return terrain_with_boxes_moved(terrain, noise.box_offsets_m,
                                    f"{terrain.name} with the terrain error of {noise.level.name} seed {noise.seed}")


def terrain_with_boxes_moved(terrain: TerrainConfig, offsets_m, source: str) -> TerrainConfig:
    """`terrain` with box k moved by `offsets_m[k]` = (dx, dy, dz) m, as `perturbed_terrain`
    describes (a box on the ground keeps its bottom there). `source` names the result in errors."""
    boxes = []
    for box, (dx, dy, dz) in zip(terrain.boxes, offsets_m, strict=True):
        center, size = box.center + np.array([dx, dy, 0.0]), box.size.copy()
        if abs(box.bottom) <= GROUND_TOLERANCE:
            dz = max(dz, -0.5 * float(size[2]))
            size[2] += dz
            center[2] += 0.5 * dz
        else:
            center[2] += dz
        boxes.append({**box.to_dict(), "center": center, "size": size})
    return terrain_config_from_dict({**terrain.to_dict(), "boxes": boxes}, source)


def estimate_state(level: NoiseLevel, omega: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """What the robot's sensors report for the true Ω: `omega` (..., 18) (base position m, roll,
    pitch, yaw rad, 12 joints rad, as `World.omega`) plus independent Gaussian errors of std
    `level.position_sigma_m` per position axis, `orientation_sigma_deg` per Euler angle and
    `joint_sigma_rad` per encoder. Near upright (|roll|, |pitch| < 15 deg) an error of sigma on
    each Euler angle is within 4 % of a body-frame rotation error of sigma about each axis.
    Always draws 18 standard normals per state from `rng` (`WorldNoise.estimate_rng`), so every
    level uses the same stream alike; at `none` the estimate equals `omega`."""
    omega = np.asarray(omega, dtype=float)
    if omega.shape[-1:] != (N_STATE,):
        raise ValueError(f"expected states of {N_STATE} numbers (Ω), got shape {omega.shape}")
    return omega + level.estimate_sigmas * rng.standard_normal(omega.shape)
