"""One single-foot move: run the potential-field controller in the simulator until the foot is
placed or the move fails, and score it (paper section III-A).

A move ends as
- `reached`: the foot is within `goal_tolerance` of u_g and touching the terrain for
  `settle_control_steps` consecutive control steps (without such a stop rule the targets keep
  building after touchdown and lift a support foot — DESIGN.md);
- or failed: `time_limit`, `tip_over` (|roll| or |pitch| beyond `tip_limit_deg`), `support_slip`
  (a support foot drifted beyond `slip_tolerance` from where it started), `non_foot_contact` (a
  link other than a foot touched the terrain), `clearance` (with `MoveLimits.clearance`: one
  came closer to it than that), `numerical` (NaN or an exploding state);
- or, with `MoveLimits.early_ends` (the planner's, not the policy search's), ended early because it
  cannot succeed (`EarlyEnds`): `stalled`, `unsupported`, `tipping`, `foot_on_face`. An early end
  only ever turns a move that goes on into a failure, so a move that is reached with early ends
  has exactly the trajectory it has without them.

Its reward is a total plus named parts, keyed like `RewardWeights`: `time` (−seconds taken),
`face_proximity` (how close the moving foot passed to a vertical obstacle face), `failure`.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from quadclimb.kinematics import get_kinematics, support_margin
from quadclimb.lowlevel.controller import ControllerSettings, FootController
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.lowlevel.phases import active_terms
from quadclimb.sim import World
from quadclimb.terrain import Terrain

EARLY_END_KINDS = ("stalled", "unsupported", "tipping", "foot_on_face")
FAILURE_KINDS = ("time_limit", "tip_over", "support_slip", "non_foot_contact", "clearance", "numerical", *EARLY_END_KINDS)


@dataclass(frozen=True)
class EarlyEnds:
    """Ends of a move that cannot succeed, before its time limit or a fall (issue 10). Thresholds
    from the moves an exhaustive width-10 search simulates (`scripts/measure_moves.py`; counts of
    failed / reached moves each rule would have ended, step2_6cm then step4cm):

    - `stalled`: the moving foot's best distance to the goal has not improved by
      `stall_progress` within `stall_window_s` (2 mm in 2 s: 4 / 0 and 16 / 5; in 1.5 s the
      4 cm step loses 22 reached moves);
    - `unsupported`: the CG has been more than `-unsupported_margin` outside the support triangle
      (ξ below it) for `unsupported_s` (10 mm for 0.25 s: 0 / 0 and 45 / 0, saving 60 s of the
      515 s of failed moves on step4cm; reached moves dip to ξ = -26 mm, but not for long);
    - `tipping`: |roll| or |pitch| above `tipping_deg` and, at its current rate, beyond the tip
      limit within `tipping_horizon_s` (no simulated move tilted beyond 8 deg, so it never fired
      on either);
    - `foot_on_face`: the moving foot has been touching the terrain within `face_distance` of a
      vertical face (not on a top) for `face_contact_s`: pressed against a step's face.
    """

    stall_window_s: float = 2.0
    stall_progress: float = 0.002  # m
    unsupported_margin: float = -0.010  # m of ξ
    unsupported_s: float = 0.25
    tipping_deg: float = 10.0
    tipping_horizon_s: float = 0.25
    face_distance: float = 0.001  # m, foot surface to the face
    face_contact_s: float = 0.25


@dataclass(frozen=True)
class MoveLimits:
    """When a move counts as reached or failed (not learned; DESIGN.md). `early_ends`: None runs
    every move until it is reached, fails or times out (the policy search and replays do)."""

    goal_tolerance: float = 0.004  # m, foot centre to u_g
    settle_control_steps: int = 1  # consecutive control steps in contact within tolerance
    max_duration: float = 6.0  # s of simulated time
    tip_limit_deg: float = 20.0
    slip_tolerance: float = 0.010  # m, drift of any support foot from its start
    explode_speed: float = 5.0  # m/s of the body: beyond this the simulation has blown up
    early_ends: EarlyEnds | None = None
    # m of vertical error the reached test forgives before `goal_tolerance` counts it: a foot
    # aimed below a mapped surface that is uncertain by this much (closed-loop execution). 0 (the
    # default) is the plain distance to the goal.
    vertical_slack: float = 0.0
    # m: a non-foot link closer than this to the terrain fails the move (`clearance`), so that a
    # plan keeps its legs and body that far from every box (robust plans, issue 12). 0 (the
    # default): only a touch fails it.
    clearance: float = 0.0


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
    body_rpy: np.ndarray  # (N, 3) rad, roll, pitch, yaw measured after each control step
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
    if not on_side.any():
        return math.inf
    # The row norms as np.linalg.norm(axis=1) computes them, without its Python-level dispatch
    # (this runs every control step).
    offsets = nearest[on_side] - point
    d = np.sqrt(np.add.reduce(offsets * offsets, axis=1)) - foot_radius
    return float(max(d.min(), 0.0))


class FootMove:
    """One single-foot move in progress, a control step at a time (what `move_foot` runs to the
    end, and what the `FootMove-v0` environment exposes step by step).

    Each control step: an increment of the 12 servo targets (`policy_delta()`: the
    potential-field controller's, or any other policy's), bounded by the servo speed; the targets
    are clipped to the joint limits and sent with the servo noise drawn from `rng`; one control
    step of the simulator; then the state is measured and the move's end checked (module
    docstring). `status` is None while the move goes on, then "reached" or a failure kind.

    What the controller sees (closed-loop execution in a noisy world, issue 12): `observe`, if
    given, turns the world's measured Ω (18,) into the state the controller works from (a state
    estimate: `scenarios.estimate_state`), every control step; `terrain_model` is the terrain
    the controller believes in (nearest points, face distances; the planner's file) when the
    world's boxes are elsewhere. The controller's decisions (its direction, the support margin,
    the foot reaching its goal, the early ends' progress and support) then come from the
    observation, while the safety monitor (a fall, a non-foot touch, a support foot slipping, a
    blown-up simulation) judges the world's true state, and the recorded trajectory is the true
    one. With neither (the default) the move is bit for bit what it always was.
    """

    def __init__(
        self,
        world: World,
        foot: int,
        goal: np.ndarray,
        params: ControllerParams,
        rng: np.random.Generator,
        settings: ControllerSettings = ControllerSettings(),
        limits: MoveLimits = MoveLimits(),
        servo_noise_std: float = 0.0,
        observe: Callable[[np.ndarray], np.ndarray] | None = None,
        terrain_model: Terrain | None = None,
    ) -> None:
        self.world, self.foot, self.settings, self.limits = world, foot, settings, limits
        self.goal = np.asarray(goal, dtype=float)
        self.rng, self.servo_noise_std = rng, servo_noise_std
        self.observe = observe
        self.terrain = world.terrain if terrain_model is None else terrain_model
        self.kin = get_kinematics(world.robot)
        self.support = [j for j in range(4) if j != foot]
        measured = world.omega()
        self.omega = measured if observe is None else observe(measured)
        # One kinematics pass and one nearest-point query per control step, shared by the checks
        # and the next controller step.
        self.fk = self.kin.fk_and_jacobians(self.omega, with_cg=True)
        self.feet_start = self.fk[0]
        # The slip check's reference: where the support feet truly are.
        true_feet = self.feet_start if observe is None else self.kin.foot_positions(measured)
        self._support_start = true_feet[self.support]
        self.nearest = self.terrain.nearest_points_single(self.feet_start[foot])
        self.controller = FootController(self.kin, self.terrain, params, foot, self.goal, self.feet_start, settings)
        self.control_dt = world.settings.timestep * world.settings.steps_per_control
        self.max_steps = int(round(limits.max_duration / self.control_dt))
        self.max_delta = world.robot.max_velocity * self.control_dt  # rad per control step: servo speed
        self.targets = world.targets
        self._tip = math.radians(limits.tip_limit_deg)
        self._explode_speed_sq = limits.explode_speed**2
        self._sent = np.empty((self.max_steps, 12))
        self._measured = np.empty((self.max_steps, 18))
        self._margins = np.empty(self.max_steps)
        # The moving foot's position and contact after each step: what `fork` needs to judge the
        # same steps against another goal.
        self._foot_trace = np.empty((self.max_steps, 3))
        self._foot_touching = np.empty(self.max_steps, dtype=bool)
        self._xi: float | None = None  # ξ of the current state, if the controller computed it
        self.min_face = math.inf
        self.max_drift = 0.0
        self.foot_touching = False  # the moving foot touched the terrain at the last control step
        self._settled = 0
        self.steps = 0
        self.status: str | None = None if self.max_steps > 0 else "time_limit"
        self.foot_error = float(np.linalg.norm(self.feet_start[foot] - self.goal))
        self._early = limits.early_ends
        if self._early is not None:
            e, dt = self._early, self.control_dt
            self._stall_steps = max(1, int(round(e.stall_window_s / dt)))
            self._unsupported_steps = max(1, int(round(e.unsupported_s / dt)))
            self._face_steps = max(1, int(round(e.face_contact_s / dt)))
            self._tipping = math.radians(e.tipping_deg)
            self._best_error = np.empty(self.max_steps)  # best foot distance to the goal so far
            self._unsupported_run = self._face_run = 0
            self._tilt = max(abs(float(measured[3])), abs(float(measured[4])))

    def policy_delta(self) -> np.ndarray:
        """The potential-field controller's increment of the 12 servo targets for the current
        state: η ĝ* (joint part), scaled down as a whole to the servo speed rather than clipped
        joint by joint (which would bend ĝ* out of the nullspace and push the support feet
        against the ground). Call it once per control step: the controller keeps its phase."""
        direction, self._xi = self.controller.direction(self.omega, self.fk, self.nearest)
        delta = self.settings.step_size * direction[6:]
        overshoot = float((np.abs(delta) / self.max_delta).max())
        if overshoot > 1.0:
            delta /= overshoot
        return delta

    def support_margin(self) -> float:
        """ξ (m) of the current state: the CG's margin inside the three support feet."""
        if self._xi is None:
            feet, _, cg, _ = self.fk
            self._xi = float(support_margin(feet[self.support, :2], cg[:2]))
        return self._xi

    def step(self, delta: np.ndarray) -> str | None:
        """Apply one increment of the servo targets (rad, (12,), at most the servo speed per
        joint; larger entries are clipped) and run one control step; returns `status`."""
        delta = np.asarray(delta, dtype=float)
        # Within a rounding error of the bound is left alone: the controller's own increment is
        # scaled to the servo speed, and plans are compared bit for bit.
        if np.any(np.abs(delta) > self.max_delta * (1.0 + 1e-9)):
            delta = np.clip(delta, -self.max_delta, self.max_delta)
        return self._advance(delta)

    def _advance(self, delta: np.ndarray) -> str | None:
        """`step` for an increment already within the servo speed (`policy_delta`'s): the move
        loop skips the bound check every control step."""
        if self.status is not None:
            raise RuntimeError(f"the move has ended ({self.status})")
        world, limits = self.world, self.limits
        xi = self.support_margin()
        # np.clip's result, without its Python-level dispatch (this runs every control step).
        targets = self.targets + delta
        np.maximum(targets, world.robot.lower, out=targets)
        self.targets = np.minimum(targets, world.robot.upper, out=targets)
        noise = self.servo_noise_std
        command = self.targets if noise <= 0.0 else self.targets + self.rng.normal(0.0, noise, 12)
        world.set_targets(command)
        world.control_step()
        k = self.steps
        self.steps += 1
        self._sent[k] = world.targets
        self._margins[k] = xi
        self._xi = None

        measured = world.omega()  # the true state: the safety checks and the record
        self._measured[k] = measured
        velocity = world.base_velocity()
        if not np.isfinite(measured).all() or float(velocity @ velocity) > self._explode_speed_sq:
            self.status = "numerical"
            return self.status
        omega = self.omega = measured if self.observe is None else self.observe(measured)
        self.fk = self.kin.fk_and_jacobians(omega, with_cg=True)
        feet = self.fk[0]
        u = feet[self.foot]
        to_goal = u - self.goal
        self.foot_error = math.sqrt(float(to_goal @ to_goal))
        true_feet = feet if self.observe is None else self.kin.foot_positions(measured)
        drift = true_feet[self.support] - self._support_start
        self.max_drift = max(self.max_drift, math.sqrt(float(np.einsum("ij,ij->i", drift, drift).max())))
        terrain = self.terrain
        self.nearest = terrain.nearest_points_single(u)
        face = vertical_face_distance(terrain, u, world.robot.foot_radius, self.nearest)
        self.min_face = min(self.min_face, face)
        contacts = world.contacts()
        touching = bool(contacts.feet[self.foot])
        self._foot_trace[k] = u
        self._foot_touching[k] = self.foot_touching = touching
        if contacts.non_foot_links:
            self.status = "non_foot_contact"
        elif limits.clearance > 0.0 and world.non_foot_links_within(limits.clearance):
            self.status = "clearance"
        elif abs(measured[3]) > self._tip or abs(measured[4]) > self._tip:
            self.status = "tip_over"
        elif self.max_drift > limits.slip_tolerance:
            self.status = "support_slip"
        elif self._reach_error(to_goal) < limits.goal_tolerance and touching:
            self._settled += 1
            if self._settled >= limits.settle_control_steps:
                self.status = "reached"
        else:
            self._settled = 0
        if self.status is None and self._early is not None:
            self.status = self._early_end(k, xi, measured, face, touching)
        if self.status is None and self.steps >= self.max_steps:
            self.status = "time_limit"
        return self.status

    def _reach_error(self, to_goal: np.ndarray) -> float:
        """m, what the reached test compares with `goal_tolerance`: the foot error, less the
        limits' `vertical_slack` of its vertical part."""
        slack = self.limits.vertical_slack
        if slack <= 0.0:
            return self.foot_error
        dx, dy, dz = to_goal.tolist()
        dz = max(0.0, abs(dz) - slack)
        return math.sqrt(dx * dx + dy * dy + dz * dz)

    def _early_end(self, k: int, xi: float, omega: np.ndarray, face: float, foot_touching: bool) -> str | None:
        """The `EarlyEnds` kind that ends the move at control step `k`, or None."""
        e = self._early
        best = self._best_error
        best[k] = self.foot_error if k == 0 else min(best[k - 1], self.foot_error)
        w = self._stall_steps
        if k >= w and best[k] > best[k - w] - e.stall_progress:
            return "stalled"
        self._unsupported_run = self._unsupported_run + 1 if xi < e.unsupported_margin else 0
        if self._unsupported_run >= self._unsupported_steps:
            return "unsupported"
        tilt = max(abs(float(omega[3])), abs(float(omega[4])))
        rate = (tilt - self._tilt) / self.control_dt
        self._tilt = tilt
        if tilt > self._tipping and tilt + rate * e.tipping_horizon_s > self._tip:
            return "tipping"
        self._face_run = self._face_run + 1 if (foot_touching and face <= e.face_distance) else 0
        if self._face_run >= self._face_steps:
            return "foot_on_face"
        return None

    # -- one centering phase for several goals -----------------------------------------------
    def centering_next(self) -> bool:
        """Whether the next control step belongs to the centering phase (`phases`), in which the
        goal plays no part: goal, vortex and surface terms are off, only the CG, orientation and
        constraint terms move the body over four planted feet."""
        return active_terms(self.steps, self.support_margin(), self.controller.phases.centering, self.controller.params).centering

    def fork(self, goal: np.ndarray) -> FootMove | None:
        """This move as it would stand had it been heading for `goal` from the start: for a move
        that has run only centering steps (`centering_next` was True before each), so the world
        is in the same state for every goal. The copy shares the world; restore the world to the
        state of the fork point before running it. The goal-dependent checks (the foot reached,
        `stalled`) are replayed over the steps done; None if one would have ended the move there
        (run that goal from the start instead). Noise-free moves only: with servo noise the
        copies would share the noise generator."""
        if self.servo_noise_std > 0.0 or self.observe is not None:
            raise ValueError("fork() needs a noise-free move (the copies would share the noise generator)")
        if self.status in ("reached", "stalled"):
            return None  # ended by this move's own goal: another goal may not have ended there
        goal = np.asarray(goal, dtype=float)
        n, limits = self.steps, self.limits
        offsets = self._foot_trace[:n] - goal
        errors = [math.sqrt(float(d @ d)) for d in offsets]  # exactly as `_advance` computes them
        settled = 0
        for k in range(n):
            if errors[k] < limits.goal_tolerance and self._foot_touching[k]:
                settled += 1
                if settled >= limits.settle_control_steps:
                    return None
            else:
                settled = 0
        child = copy.copy(self)
        child.goal = goal
        child.controller = copy.copy(self.controller)
        child.controller.goal = goal
        child.controller.phases = copy.copy(self.controller.phases)
        for name in ("targets", "_sent", "_measured", "_margins", "_foot_trace", "_foot_touching"):
            setattr(child, name, getattr(self, name).copy())
        child._settled = settled
        child.foot_error = errors[-1] if n else float(np.linalg.norm(self.feet_start[self.foot] - goal))
        if self._early is not None:
            child._best_error = self._best_error.copy()
            if n:
                child._best_error[:n] = np.minimum.accumulate(errors)
                w, best = self._stall_steps, child._best_error
                if any(best[k] > best[k - w] - self._early.stall_progress for k in range(w, n)):
                    return None
        return child

    def outcome(self, weights: RewardWeights = RewardWeights()) -> MoveOutcome:
        """The move as it stands (`status` "time_limit" if it has not ended) and its reward."""
        n = self.steps
        outcome = MoveOutcome(
            status=self.status or "time_limit",
            duration=n * self.control_dt,
            control_steps=n,
            final_foot_error=self.foot_error,
            min_face_distance=self.min_face,
            max_support_drift=self.max_drift,
            support_margin_trace=self._margins[:n].copy(),
            targets=self._sent[:n].copy(),
            base_positions=self._measured[:n, :3].copy(),
            joint_positions=self._measured[:n, 6:].copy(),
            body_rpy=self._measured[:n, 3:6].copy(),
        )
        outcome.reward = move_reward(outcome, weights)
        return outcome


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
    observe: Callable[[np.ndarray], np.ndarray] | None = None,
    terrain_model: Terrain | None = None,
) -> MoveOutcome:
    """Move `foot` (0..3: LF, RF, LR, RR) to `goal` (3,) m, world frame (the foot centre, so
    terrain height + foot radius for a foot on the ground), keeping the other three still, with
    the potential-field controller (`FootMove` driven by its own `policy_delta`).

    `rng` draws the servo target noise (std `servo_noise_std` rad, added to the commanded
    targets, never accumulated) — the PEGASUS scenarios freeze it. `on_control_step(world)`, if
    given, is called after each control step (rendering a GIF, logging). `observe` and
    `terrain_model`: what the controller sees, as in `FootMove` (None: the world itself)."""
    move = FootMove(world, foot, goal, params, rng, settings, limits, servo_noise_std, observe, terrain_model)
    while move.status is None:
        move._advance(move.policy_delta())  # already within the servo speed
        if on_control_step is not None:
            on_control_step(world)
    return move.outcome(weights)
