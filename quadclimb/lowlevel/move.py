"""One single-foot move: run the potential-field controller in the simulator until the foot is
placed or the move fails, and score it (paper section III-A).

A move ends as
- `reached`: the foot is within `goal_tolerance` of u_g and touching the terrain for
  `settle_control_steps` consecutive control steps (without such a stop rule the targets keep
  building after touchdown and lift a support foot — DESIGN.md);
- or failed: `time_limit`, `tip_over` (|roll| or |pitch| beyond `tip_limit_deg`), `support_slip`
  (a support foot drifted beyond `slip_tolerance` from where it started), `non_foot_contact` (a
  link other than a foot touched the terrain), `numerical` (NaN or an exploding state).

Its reward is a total plus named parts, keyed like `RewardWeights`: `time` (−seconds taken),
`face_proximity` (how close the moving foot passed to a vertical obstacle face), `failure`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from quadclimb.kinematics import get_kinematics
from quadclimb.lowlevel.controller import ControllerSettings, FootController
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.sim import World
from quadclimb.terrain import Terrain

FAILURE_KINDS = ("time_limit", "tip_over", "support_slip", "non_foot_contact", "numerical")


@dataclass(frozen=True)
class MoveLimits:
    """When a move counts as reached or failed (not learned; DESIGN.md)."""

    goal_tolerance: float = 0.004  # m, foot centre to u_g
    settle_control_steps: int = 1  # consecutive control steps in contact within tolerance
    max_duration: float = 6.0  # s of simulated time
    tip_limit_deg: float = 20.0
    slip_tolerance: float = 0.010  # m, drift of any support foot from its start
    explode_speed: float = 5.0  # m/s of the body: beyond this the simulation has blown up


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward parts, keyed by the part names the reward reports."""

    time: float = 1.0  # per simulated second
    face_proximity: float = 2.0  # at zero clearance to a vertical face; linear to 0 at face_clearance
    face_clearance: float = 0.010  # m: passing farther than this from vertical faces costs nothing
    failure: float = 20.0


@dataclass(frozen=True)
class MoveReward:
    total: float
    parts: dict[str, float]


@dataclass
class MoveOutcome:
    status: str  # "reached" or one of FAILURE_KINDS
    duration: float  # s of simulated time
    control_steps: int
    final_foot_error: float  # m
    min_face_distance: float  # m, moving foot's surface to the nearest vertical box face (inf: none)
    max_support_drift: float  # m
    support_margin_trace: np.ndarray  # (N,) ξ at each control step, m
    targets: np.ndarray  # (N, 12) servo targets sent, rad
    base_positions: np.ndarray  # (N, 3) m, measured after each control step
    joint_positions: np.ndarray  # (N, 12) rad, measured after each control step
    reward: MoveReward = field(default_factory=lambda: MoveReward(0.0, {}))

    @property
    def reached(self) -> bool:
        return self.status == "reached"


def move_reward(outcome: MoveOutcome, weights: RewardWeights = RewardWeights()) -> MoveReward:
    clearance = outcome.min_face_distance
    closeness = 0.0 if not math.isfinite(clearance) else max(0.0, 1.0 - clearance / weights.face_clearance)
    parts = {
        "time": -weights.time * outcome.duration,
        "face_proximity": -weights.face_proximity * closeness,
        "failure": 0.0 if outcome.reached else -weights.failure,
    }
    return MoveReward(float(sum(parts.values())), parts)


def vertical_face_distance(
    terrain: Terrain, point: np.ndarray, foot_radius: float, nearest: np.ndarray | None = None
) -> float:
    """Distance from the foot's surface to the nearest vertical face of any box: a box counts
    when its nearest point to the foot lies on a side face (strictly below its top). `nearest`:
    `terrain.nearest_points_single(point)` if the caller already has it."""
    if terrain.n_obstacles <= 1:
        return math.inf
    nearest = (terrain.nearest_points_single(point) if nearest is None else nearest)[1:]
    tops = terrain.box_top_heights
    on_side = nearest[:, 2] < tops - 1e-6
    if not np.any(on_side):
        return math.inf
    d = np.linalg.norm(nearest[on_side] - point, axis=1) - foot_radius
    return float(max(d.min(), 0.0))


def move_foot(
    world: World,
    foot: int,
    goal: np.ndarray,
    params: ControllerParams,
    rng: np.random.Generator,
    settings: ControllerSettings = ControllerSettings(),
    limits: MoveLimits = MoveLimits(),
    weights: RewardWeights = RewardWeights(),
    servo_noise_std: float = 0.0,
    on_control_step: Callable[[World], None] | None = None,
) -> MoveOutcome:
    """Move `foot` (0..3: LF, RF, LR, RR) to `goal` (3,) m, world frame (the foot centre, so
    terrain height + foot radius for a foot on the ground), keeping the other three still.

    `rng` draws the servo target noise (std `servo_noise_std` rad, added to the commanded
    targets, never accumulated) — the PEGASUS scenarios freeze it. `on_control_step(world)`, if
    given, is called after each control step (rendering a GIF, logging)."""
    kin = get_kinematics(world.robot)
    terrain = world.terrain
    radius = world.robot.foot_radius
    support = [j for j in range(4) if j != foot]
    omega = world.omega()
    # One kinematics pass and one nearest-point query per control step, shared by the checks
    # and the next controller step.
    fk = kin.fk_and_jacobians(omega, with_cg=True)
    feet_start = fk[0]
    nearest = terrain.nearest_points_single(feet_start[foot])
    controller = FootController(kin, terrain, params, foot, np.asarray(goal, dtype=float), feet_start, settings)
    control_dt = world.settings.timestep * world.settings.steps_per_control
    max_steps = int(round(limits.max_duration / control_dt))
    max_delta = world.robot.max_velocity * control_dt  # rad per control step: servo speed
    targets = world.targets
    tip = math.radians(limits.tip_limit_deg)
    explode_speed_sq = limits.explode_speed**2

    sent = np.empty((max_steps, 12))
    measured = np.empty((max_steps, 18))
    margins = np.empty(max_steps)
    min_face = math.inf
    max_drift = 0.0
    settled = 0
    status = "time_limit"
    steps = 0
    foot_error = float(np.linalg.norm(feet_start[foot] - goal))
    for steps in range(1, max_steps + 1):
        direction, xi = controller.direction(omega, fk, nearest)
        delta = settings.step_size * direction[6:]
        # Servo speed: scale the whole step down rather than clipping joints one by one, which
        # would bend ĝ* out of the nullspace and push the support feet against the ground.
        overshoot = float(np.max(np.abs(delta) / max_delta))
        if overshoot > 1.0:
            delta /= overshoot
        targets = np.clip(targets + delta, world.robot.lower, world.robot.upper)
        command = targets if servo_noise_std <= 0.0 else targets + rng.normal(0.0, servo_noise_std, 12)
        world.set_targets(command)
        world.control_step()
        sent[steps - 1] = world.targets
        margins[steps - 1] = xi
        if on_control_step is not None:
            on_control_step(world)

        omega = world.omega()
        measured[steps - 1] = omega
        velocity = world.base_velocity()
        if not np.all(np.isfinite(omega)) or float(velocity @ velocity) > explode_speed_sq:
            status = "numerical"
            break
        fk = kin.fk_and_jacobians(omega, with_cg=True)
        feet = fk[0]
        to_goal = feet[foot] - goal
        foot_error = math.sqrt(float(to_goal @ to_goal))
        drift = feet[support] - feet_start[support]
        max_drift = max(max_drift, math.sqrt(float(np.einsum("ij,ij->i", drift, drift).max())))
        nearest = terrain.nearest_points_single(feet[foot])
        min_face = min(min_face, vertical_face_distance(terrain, feet[foot], radius, nearest))
        contacts = world.contacts()
        if contacts.non_foot_links:
            status = "non_foot_contact"
            break
        if abs(omega[3]) > tip or abs(omega[4]) > tip:
            status = "tip_over"
            break
        if max_drift > limits.slip_tolerance:
            status = "support_slip"
            break
        if foot_error < limits.goal_tolerance and contacts.feet[foot]:
            settled += 1
            if settled >= limits.settle_control_steps:
                status = "reached"
                break
        else:
            settled = 0

    outcome = MoveOutcome(
        status=status,
        duration=steps * control_dt,
        control_steps=steps,
        final_foot_error=foot_error,
        min_face_distance=min_face,
        max_support_drift=max_drift,
        support_margin_trace=margins[:steps].copy(),
        targets=sent[:steps].copy(),
        base_positions=measured[:steps, :3].copy(),
        joint_positions=measured[:steps, 6:].copy(),
    )
    outcome.reward = move_reward(outcome, weights)
    return outcome
