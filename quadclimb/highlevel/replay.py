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
feet standing on the terrain after the last row (`World.standing_feet`), |roll| and |pitch| below
15 deg, and no link other than a foot touching the terrain at any row (`success.climb_failures`).
`ReplayResult.reasons` names every condition that failed.

Noise (`noise_seed`): the seed's `scenarios.draw_scenario`, the one noise model that policy
search's scenarios use too: every contact pair's friction x U(0.8, 1.2) (scaled once), the body
mass x U(0.95, 1.05), and Gaussian servo-target noise of std `NoiseModel.servo_noise_std` (0.002
rad) for every row and joint, added to the commanded target (never accumulated), drawn from the
scenario's `rng()`. The same seed gives a bit-identical replay.

Noise level (`world_noise`, issue 12): instead, the world a closed-loop run of the same level and
seed meets (`scenarios.draw_world_noise`): the boxes moved by the terrain error
(`perturbed_terrain`), per-foot friction, link masses and torque caps (`apply_world_noise`), and
the level's servo-target noise on every row from `WorldNoise.servo_rng()`. The robot starts in
the plan's root state and is judged by the same rule in that world (there is no state estimate:
nothing is observed). So `quadclimb execute` and this replay of its nominal plan face one world
for one seed, and their success rates compare seed by seed.

Units: SI (m, s, rad); quaternions xyzw.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from quadclimb.config import TerrainConfig, load_terrain, resolve_obstacle
from quadclimb.highlevel.plan_io import (
    LoadedPlan,
    check_terrain,
    load_plan,
    wrong_terrain,
)
from quadclimb.kinematics import get_kinematics
from quadclimb.media import mp4_writer, save_gif, save_mp4
from quadclimb.robot import N_JOINTS, load_robot
from quadclimb.scenarios import (
    NoiseModel,
    WorldNoise,
    apply_scenario,
    apply_world_noise,
    draw_scenario,
    nominal_scenario,
    perturbed_terrain,
)
from quadclimb.sim import World
from quadclimb.success import climb_failures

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
    friction_scale: float = 1.0  # every contact pair's friction, x
    mass_scale: float = 1.0  # body mass, x
    servo_noise_std: float = 0.0  # rad
    noise_level: str | None = None  # the level of `world_noise`, when replayed in one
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
    world_noise: WorldNoise | None = None,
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
        world_noise: replay in the world of a noise level's draw instead (module docstring;
            from `scenarios.draw_world_noise` for `terrain_cfg`); not with `noise_seed`.
    """

    if terrain_cfg.sha256 != plan.obstacle_sha256:
        raise wrong_terrain(plan, terrain_cfg.path or f"<terrain {terrain_cfg.name}>", terrain_cfg.sha256)
    if frame_every < 0:
        raise ValueError(f"frame_every must be >= 0, got {frame_every}")
    a = plan.arrays
    n = plan.n_rows
    settings = plan.sim_settings
    robot = load_robot()
    kin = get_kinematics(robot)

    commands = np.array(a["q_target"], dtype=float)
    if world_noise is not None and noise_seed is not None:
        raise ValueError("give either noise_seed (a scenario) or world_noise (a noise level's draw), not both")
    scenario = nominal_scenario() if noise_seed is None else draw_scenario(noise_seed, noise)
    if scenario.servo_noise_std > 0.0:
        commands = commands + scenario.rng().normal(0.0, scenario.servo_noise_std, commands.shape)
    world_cfg = terrain_cfg
    if world_noise is not None:
        world_cfg = perturbed_terrain(terrain_cfg, world_noise)
        servo_std = world_noise.level.servo_noise_rad
        if servo_std > 0.0:
            commands = commands + world_noise.servo_rng().normal(0.0, servo_std, commands.shape)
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
    with World(world_cfg, robot, settings) as world:
        # The terrain's nominal friction is its file's, which the plan recorded (the file's hash
        # has been checked); the scenario (or the level's draw) scales it once.
        apply_scenario(world, scenario)
        if world_noise is not None:
            apply_world_noise(world, world_noise)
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
        friction_scale=scenario.friction_scale,
        mass_scale=scenario.mass_scale,
        servo_noise_std=world_noise.level.servo_noise_rad if world_noise is not None else scenario.servo_noise_std,
        noise_level=world_noise.level.name if world_noise is not None else None,
        frames=frames,
        frame_rows=frame_rows,
    )


# --------------------------------------------------------------------------------------------
# Media


def real_time_fps(result: ReplayResult) -> float:
    """Frames per second that play the replay at real speed (from the rows between frames)."""
    if len(result.frame_rows) < 2:
        return 10.0
    rows = np.diff(result.frame_rows)
    step = float(np.median(rows[rows > 0])) if np.any(rows > 0) else 1.0
    return 1.0 / (step * result.control_dt)


def save_replay_media(
    result: ReplayResult,
    gif: str | os.PathLike | None = None,
    mp4: str | os.PathLike | None = None,
    fps: float | None = None,
) -> list[Path]:
    """Write the replay's frames as a GIF (`views.save_gif`) and/or an MP4 (`save_mp4`); `fps`
    defaults to real time (`real_time_fps`). Returns the paths written. ValueError when the
    replay rendered no frames (replay with frame_every > 0)."""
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
        mp4_writer()  # a missing package fails now, not after the simulation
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
                     f"body mass x{result.mass_scale:.3f}, "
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


def render_plan_gif(out_dir: Path, plan_json: Path) -> Path:
    """The plan replayed open-loop, to `climb.gif` (what a person would show)."""
    plan = load_plan(plan_json)
    cfg = load_terrain(resolve_obstacle(plan.obstacle_path))
    result = replay(plan, cfg, frame_every=8)
    save_replay_media(result, gif=out_dir / "climb.gif")
    return out_dir / "climb.gif"
