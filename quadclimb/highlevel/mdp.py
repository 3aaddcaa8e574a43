"""The footstep MDP of section IV: states, the 15 placements, F(s, a), R(s, a) and the goal test.

- State: the simulator state after the last footstep (a `CompactState`, so it can be sent to
  another process) plus the number of footsteps taken, which fixes the foot to move next in the
  crawl order LF, RR, RF, LR (footnote 5). Ω, the feet and the CG are kept beside it for the
  features and the goal test.
- Action: a target for the next foot, one of `len(stride_dx) x len(stride_dy)` = 15 placements
  around its nominal position — the nominal stance's foot position carried by the body's current
  position and turned to the direction of travel — offset by (dx, dy) along and across that
  direction; z is the terrain height there plus the foot radius.
- Transition F(s, a): the low-level controller's move from s in the deterministic simulator
  (noise-free), the same `move_foot` policy search trained. A robust plan (issue 12,
  `PlannerSettings.perturbed_worlds`) also asks each reached move to succeed from s in a few
  perturbed copies of that simulator, fixed like PEGASUS scenarios; the state after is still the
  noise-free one.
- Reward (section IV-A): + `progress_weight` per metre of CG progress along +x, − `time_weight`
  per simulated second the move took, − `failure_penalty` when the low-level move fails.
- Goal (DESIGN.md): all four feet and the CG beyond goal.x, standing on four feet
  (`World.standing_feet`: touching, or within 2 mm of the surface) with |roll|, |pitch| below
  `upright_limit_deg`; a non-foot touch fails the move already. The planner asks for more
  (issue 12): the line is `goal_margin_m` beyond goal.x, so a few mm of drift in execution cannot
  undo a climb, and a move that crosses it is judged after the robot has rested `rest_s` on its
  last servo targets: a foot 1.4 mm above a step at the end of a move (inside the standing
  tolerance) rose to 4.8 mm within 0.5 s of rest and the robot stood on three feet (measured).
  The rest is simulated and recorded as part of that move; its seconds cost no reward.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from quadclimb.config import TerrainConfig
from quadclimb.highlevel.features import feature_vector
from quadclimb.highlevel.lookahead import Lookahead, LookaheadSettings
from quadclimb.highlevel.search import Transition
from quadclimb.kinematics import get_kinematics
from quadclimb.lowlevel.move import EarlyEnds, FootMove, MoveLimits, MoveOutcome, move_foot
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.robot import CRAWL_ORDER, LEG_NAMES, body_to_world_xy, nominal_stance
from quadclimb.scenarios import apply_world_noise, draw_world_noise, load_noise_level
from quadclimb.sim import CompactState, World
from quadclimb.success import UPRIGHT_LIMIT_DEG, climbed


@dataclass(frozen=True)
class PlannerSettings:
    """The footstep MDP's constants (not learned)."""

    stride_dx: tuple[float, ...] = (-0.01, 0.01, 0.03, 0.05, 0.07)  # m, body frame, from nominal
    stride_dy: tuple[float, ...] = (-0.015, 0.0, 0.015)  # m, body frame (+ = left)
    gamma: float = 0.9
    progress_weight: float = 100.0  # reward per m of CG progress toward the goal (+x)
    time_weight: float = 0.5  # cost per simulated second of a move
    failure_penalty: float = 100.0  # "very large negative reward" for a failed low-level move
    upright_limit_deg: float = UPRIGHT_LIMIT_DEG
    max_steps: int = 32  # footsteps before a plan gives up
    goal_margin_m: float = 0.02  # m beyond goal.x the planner's goal test asks for (success: goal.x)
    rest_s: float = 0.5  # s the robot rests on its last targets before a goal state is judged
    # Simulating less (issue 10): kinematic screens and lazy expansion (`lookahead`), moves ended
    # early when they cannot succeed (`early_ends`). None for both is the exhaustive planner of
    # the paper (`quadclimb plan --no-screen`), which simulates every placement to its end.
    lookahead: LookaheadSettings | None = LookaheadSettings()
    early_ends: EarlyEnds | None = EarlyEnds()
    # Placements of one state per worker job; they share one simulated centering phase
    # (`FootstepMDP.step_many`), bit for bit. 1 simulates every move apart. Smaller jobs balance
    # the workers better at the end of a depth; larger ones share more.
    siblings_per_job: int = 5
    # m a non-foot link must keep from the terrain in every planned move (`MoveLimits.clearance`;
    # 0: the paper's planner, where only a touch fails a move). Clearance to spare is what lets a
    # plan survive boxes a few mm off and a state a few mm from the plan's (issue 12).
    clearance_m: float = 0.0
    # m a support foot may drift from where it started in a planned move (`MoveLimits.slip_tolerance`),
    # in the planner's world and in each perturbed one. The closed loop's safety monitor allows 30 mm
    # (`ExecuteSettings.slip_tolerance_m`; 15 mm until session 21); a move planned at 7-10 mm of drift without noise ended in
    # a support slip in 10% of the closed-loop runs that made it at `mild`, one under 4 mm in 1%
    # (session 19), so a robust plan asks for less than the default. The loop's replans search at
    # the default whatever the plan asked (`ExecuteSettings.replan_slip_tolerance_m`).
    slip_tolerance_m: float = 0.010
    # Moves that must also succeed in perturbed copies of the planner's world (issue 12): each
    # move reached here is run again from the same state in `perturbed_worlds` worlds whose
    # dynamics are drawn from the noise level `perturbed_noise` (its seeds `perturbed_first_seed`,
    # the next, ...: friction per contact pair, masses, torque caps, and its servo-target noise
    # from a stream fixed by the state and placement, as PEGASUS fixes its scenarios; the seeds
    # are far from those a robustness run is judged with, 1-10 in the suite, so no test world's
    # dynamics are a planning world's), and fails as
    # `perturbed_<kind>` when it fails in one of them. Neither the terrain error nor the state
    # estimate's noise is drawn: the state is the planner's own. 0: every move is judged by one
    # noise-free simulation, which near the slip limit is a coin toss in a noisy world.
    perturbed_worlds: int = 0
    perturbed_noise: str = "mild"
    perturbed_first_seed: int = 1_000_001

    @classmethod
    def from_dict(cls, recorded: dict[str, Any]) -> PlannerSettings:
        """The settings a plan file records (`dataclasses.asdict` of them). A plan from before
        the screened planner names none of `lookahead`, `early_ends`, `siblings_per_job`: it was
        made by the exhaustive planner, each move on its own. Raises KeyError/TypeError on a
        field today's settings do not have."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(recorded) - known)
        if unknown:
            raise TypeError(f"unknown planner settings {unknown}")
        values = {k: tuple(v) if isinstance(v, list) else v for k, v in recorded.items()}
        if not {"lookahead", "early_ends", "siblings_per_job"} & set(values):
            values.update(lookahead=None, early_ends=None, siblings_per_job=1)
        if not {"goal_margin_m", "rest_s"} & set(values):
            # Before issue 12 the goal test was goal.x itself, judged the instant a move ended.
            values.update(goal_margin_m=0.0, rest_s=0.0)
        if "perturbed_worlds" in values and "perturbed_first_seed" not in values:
            # The first plans with perturbed worlds (session 14) drew them from seeds 1, 2, ...
            values["perturbed_first_seed"] = 1
        if isinstance(values.get("lookahead"), dict):
            values["lookahead"] = LookaheadSettings(**values["lookahead"])
        if isinstance(values.get("early_ends"), dict):
            values["early_ends"] = EarlyEnds(**values["early_ends"])
        return cls(**values)

    @classmethod
    def exhaustive(cls, **overrides: Any) -> PlannerSettings:
        """Every placement simulated, every move run to its end (the paper's planner). Sharing
        the centering phase (`siblings_per_job`) stays: it changes no result."""
        return cls(lookahead=None, early_ends=None, **overrides)

    @property
    def n_actions(self) -> int:
        return len(self.stride_dx) * len(self.stride_dy)

    def __post_init__(self) -> None:
        if int(self.perturbed_worlds) < 0:
            raise ValueError(f"perturbed_worlds must be >= 0, got {self.perturbed_worlds!r}")


@dataclass(frozen=True)
class FootAction:
    index: int  # position in the action grid, 0..n_actions-1
    foot: int  # 0..3
    offset: tuple[float, float]  # (dx, dy) m, body frame, from the nominal position
    target: tuple[float, float, float]  # world, the foot centre

    def describe(self) -> str:
        return f"{LEG_NAMES[self.foot]} -> ({self.target[0]:.3f}, {self.target[1]:.3f}, {self.target[2]:.3f})"


@dataclass(frozen=True, eq=False)
class PlanState:
    compact: CompactState
    omega: np.ndarray  # (18,)
    feet: np.ndarray  # (4, 3) world foot centres
    cg: np.ndarray  # (3,)
    steps: int  # footsteps taken so far
    sim_time: float  # s of simulated motion so far (settling excluded)

    @property
    def next_foot(self) -> int:
        return CRAWL_ORDER[self.steps % 4]


@dataclass
class StepRecord:
    """What one footstep did, for the plan report and the trajectory file."""

    status: str
    duration: float
    reward_parts: dict[str, float]
    outcome: MoveOutcome | None = field(repr=False)  # None: screened, never simulated
    # s of this move the simulator actually ran for it: its duration, less a centering phase
    # simulated once for it and its siblings (`step_many`) and counted with the first of them,
    # plus its runs in perturbed worlds
    simulated_s: float | None = None
    perturbed_moves: int = 0  # runs of this move in perturbed copies of the world (`perturbed_worlds`)

    def __post_init__(self) -> None:
        if self.simulated_s is None:
            self.simulated_s = self.duration


class FootstepMDP:
    """The footstep MDP on one terrain, with its own simulator (one per process)."""

    def __init__(
        self,
        terrain: TerrainConfig,
        params: ControllerParams,
        settings: PlannerSettings = PlannerSettings(),
        limits: MoveLimits | None = None,
    ):
        self.cfg = terrain
        self.params = params
        self.settings = settings
        if limits is None:
            limits = MoveLimits(early_ends=settings.early_ends, clearance=settings.clearance_m,
                                slip_tolerance=settings.slip_tolerance_m)
        self.limits = limits
        self.world = World(terrain)
        self.kin = get_kinematics(self.world.robot)
        self.heading = math.radians(terrain.start_yaw_deg)  # rad, the direction of travel
        self.lookahead = None if settings.lookahead is None else Lookahead(self.kin, self.world.terrain, settings.lookahead,
                                                                           params.rho8, self.heading)
        self.stance = nominal_stance(self.world.robot)
        self._rng = np.random.default_rng(0)  # noise-free moves never draw from it
        self._servo_noise_std = 0.0  # rad; the planner's world has none (`set_servo_noise`)
        # The perturbed copies every reached move is run in again (`PlannerSettings.perturbed_worlds`).
        self.perturbed: list[World] = []
        self._perturbed_servo_noise = 0.0
        if settings.perturbed_worlds:
            level = load_noise_level(settings.perturbed_noise)
            self._perturbed_servo_noise = level.servo_noise_rad
            first = settings.perturbed_first_seed
            for seed in range(first, first + settings.perturbed_worlds):
                world = World(terrain)
                apply_world_noise(world, draw_world_noise(level, seed, terrain, self.world.robot))
                self.perturbed.append(world)

    def close(self) -> None:
        self.world.close()
        for world in self.perturbed:
            world.close()

    # -- states ---------------------------------------------------------------------------
    def _state_here(self, steps: int, sim_time: float) -> PlanState:
        omega = self.world.omega()
        feet, _, cg, _ = self.kin.fk_and_jacobians(omega, with_cg=True)
        return PlanState(self.world.compact_state(), omega, feet, cg, steps, sim_time)

    def root(self) -> PlanState:
        self.world.reset_to_start()
        return self._state_here(0, 0.0)

    def features(self, state: PlanState) -> np.ndarray:
        return feature_vector(self.kin, self.world.terrain, self.cfg.goal_x, state.omega, state.next_foot, feet=state.feet)

    @property
    def goal_line_x(self) -> float:
        """m: the x the planner's goal test asks the feet and CG to pass (goal.x + margin)."""
        return self.cfg.goal_x + self.settings.goal_margin_m

    def is_goal(self, state: PlanState, feet_in_contact: np.ndarray, non_foot_links: Sequence[str] = ()) -> bool:
        """The success rule (`success.climbed`) at the planner's goal line on the state after a
        completed move; a non-foot touch during the move has already failed it, and
        `non_foot_links` are those touching now (after a rest)."""
        touches = {link: state.sim_time for link in non_foot_links}
        return climbed(state.feet, state.cg, state.omega[3:6], feet_in_contact, touches, self.goal_line_x,
                       self.settings.upright_limit_deg)

    # -- actions --------------------------------------------------------------------------
    def nominal_position(self, state: PlanState, foot: int) -> np.ndarray:
        """The foot's nominal stance position (xy, world): the nominal stance carried by the
        body's current position, turned to the direction of travel (the start yaw) rather than
        the body's current yaw. Turned with the body, a few degrees of yaw drift rotated every
        later placement with it and the gait walked off sideways (measured on step4cm)."""
        return body_to_world_xy(self.stance.feet_body[foot, :2], state.omega[:2], self.heading)[0]

    def placements(self, state: PlanState, offsets: list[tuple[float, float]], first_index: int = 0) -> list[FootAction]:
        """Targets for the next foot at (dx, dy) offsets from its nominal position, along and
        across the direction of travel; z from the terrain (one height query for all)."""
        foot = state.next_foot
        base = self.nominal_position(state, foot)
        xy = body_to_world_xy(np.array(offsets, dtype=float).reshape(-1, 2), base, self.heading)
        z = self.world.terrain.height(xy) + self.world.robot.foot_radius
        return [
            FootAction(first_index + k, foot, (float(dx), float(dy)), (float(xy[k, 0]), float(xy[k, 1]), float(z[k])))
            for k, (dx, dy) in enumerate(offsets)
        ]

    def actions(self, state: PlanState) -> list[FootAction]:
        """The action grid: `stride_dx` x `stride_dy` placements, indexed 0..n_actions-1."""
        return self.placements(state, [(dx, dy) for dx in self.settings.stride_dx for dy in self.settings.stride_dy])

    # -- transitions ----------------------------------------------------------------------
    def set_servo_noise(self, std: float, rng: np.random.Generator) -> None:
        """Gaussian noise of `std` rad on every servo target the following moves send, drawn
        from `rng` (a `scenarios.Scenario.rng()`): for a noisy robot's world such as the
        `FootstepClimb-v0` environment's, never for planning. `std` = 0 draws nothing."""
        self._servo_noise_std, self._rng = float(std), rng

    def step(self, state: PlanState, action: FootAction, defer_perturbed: bool = False) -> Transition:
        """F(s, a) and R(s, a): run the move from s in this MDP's simulator. `defer_perturbed`: a
        move reached here is not yet run in the perturbed worlds; its transition is provisional
        (`settle` makes it final), as it will be if it reaches in all of them."""
        self._check_foot(state, action)
        self.world.set_compact_state(state.compact)
        outcome = move_foot(self.world, action.foot, np.array(action.target), self.params, self._rng, limits=self.limits,
                            servo_noise_std=self._servo_noise_std)
        return self._transition(state, action, outcome, defer_perturbed)

    def step_many(self, state: PlanState, actions: Sequence[FootAction], defer_perturbed: bool = False) -> list[Transition]:
        """`step(state, a)` for each of `actions`, bit for bit, simulating their common start once.

        A move begins with the centering phase, in which the goal plays no part
        (`FootMove.centering_next`): 22-29 % of the simulated time of a width-10 search
        (measured on step2_6cm and step4cm). It is run once, the world saved, and each goal's move
        continues from there (`FootMove.fork`); a goal the shared steps would already have ended
        is run from the start. With servo noise every move is run apart."""
        if len(actions) < 2 or self._servo_noise_std > 0.0:
            return [self.step(state, a, defer_perturbed) for a in actions]
        for a in actions:
            self._check_foot(state, a)
        world = self.world
        world.set_compact_state(state.compact)
        shared = FootMove(world, state.next_foot, np.array(actions[0].target), self.params, self._rng, limits=self.limits)
        while shared.status is None and shared.centering_next():
            shared._advance(shared.policy_delta())  # within the servo speed, as in `move_foot`
        snap = world.snapshot()
        try:
            out = []
            shared_s = shared.steps * shared.control_dt
            shared_counted = False  # the first forked move carries the shared steps' seconds
            for a in actions:
                move = shared.fork(np.array(a.target))
                if move is None:
                    out.append(self.step(state, a, defer_perturbed))
                    continue
                world.restore(snap)
                while move.status is None:
                    move._advance(move.policy_delta())
                transition = self._transition(state, a, move.outcome(), defer_perturbed)
                record = transition.info["record"]
                if shared_counted:
                    record.simulated_s -= shared_s
                shared_counted = True
                out.append(transition)
        finally:
            world.remove_snapshot(snap)
        return out

    def _check_foot(self, state: PlanState, action: FootAction) -> None:
        if action.foot != state.next_foot:
            raise ValueError(f"action moves {LEG_NAMES[action.foot]}, but {LEG_NAMES[state.next_foot]} is next")

    def reward_parts(self, progress_m: float, duration_s: float, failed: bool) -> dict[str, float]:
        """R(s, a) by parts (section IV-A): `progress_m` of CG progress along +x, a move of
        `duration_s`, and whether it failed."""
        return {
            "progress": self.settings.progress_weight * progress_m,
            "time": -self.settings.time_weight * duration_s,
            "failure": -self.settings.failure_penalty if failed else 0.0,
        }

    def _transition(self, state: PlanState, action: FootAction, outcome: MoveOutcome, defer_perturbed: bool = False) -> Transition:
        """The transition of a move that has just ended in this MDP's world; with
        `defer_perturbed`, a reached move's is provisional on the perturbed worlds."""
        after = self._state_here(state.steps + 1, state.sim_time + outcome.duration)
        perturbed_s, perturbed_moves = 0.0, 0
        deferred = None
        if outcome.reached and self.perturbed:
            if defer_perturbed:
                deferred = DeferredVerdict(state, action, after, outcome)
            else:
                kind, perturbed_s, perturbed_moves = self.perturbed_verdict(state, action)
                if kind is not None:
                    return self._failed_in_perturbed_world(DeferredVerdict(state, action, after, outcome), kind,
                                                           outcome.duration + perturbed_s, perturbed_moves)
        failed = not outcome.reached
        parts = self.reward_parts(float(after.cg[0] - state.cg[0]), outcome.duration, failed)
        success = not failed and self.is_goal(after, self.world.standing_feet())
        if success and self.settings.rest_s > 0.0:
            outcome = self._rest(outcome)
            after = self._state_here(state.steps + 1, state.sim_time + outcome.duration)
            success = self.is_goal(after, self.world.standing_feet(), self.world.contacts().non_foot_links)
        record = StepRecord(outcome.status, outcome.duration, parts, outcome,
                            simulated_s=outcome.duration + perturbed_s, perturbed_moves=perturbed_moves)
        return Transition(
            action=action,
            reward=float(sum(parts.values())),
            state=after,
            terminal=failed or success,
            success=success,
            info={"record": record} if deferred is None else {"record": record, "deferred": deferred},
            provisional=deferred is not None,
        )

    def _failed_in_perturbed_world(self, deferred: DeferredVerdict, kind: str, simulated_s: float, moves: int) -> Transition:
        """The failed transition of a move reached in this world that failed (`kind`) in a
        perturbed one: the state where the move ended here, no rest, the failure penalty;
        `simulated_s` in all, `moves` perturbed runs."""
        outcome = dataclasses.replace(deferred.outcome, status=f"perturbed_{kind}")
        parts = self.reward_parts(float(deferred.after.cg[0] - deferred.state.cg[0]), outcome.duration, True)
        record = StepRecord(outcome.status, outcome.duration, parts, outcome, simulated_s=simulated_s, perturbed_moves=moves)
        return Transition(action=deferred.action, reward=float(sum(parts.values())), state=deferred.after, terminal=True,
                          success=False, info={"record": record})

    def settle(self, provisional: Transition, verdict: tuple[str | None, float, int]) -> Transition:
        """The transition a provisional one (`step(..., defer_perturbed=True)`) is, given its
        move's `perturbed_verdict`: the same one, with the perturbed runs counted, when it reached in
        every perturbed world, else the failure the eager `step` makes. Bit for bit either way:
        the perturbed runs start from the move's start state and change nothing of this world's."""
        kind, seconds, moves = verdict
        if kind is not None:
            simulated_s = provisional.info["record"].simulated_s + seconds  # a centering shared with siblings (`step_many`) counted once
            return self._failed_in_perturbed_world(provisional.info["deferred"], kind, simulated_s, moves)
        return settled(provisional, seconds, moves)

    def perturbed_verdict(self, state: PlanState, action: FootAction) -> tuple[str | None, float, int]:
        """The perturbed worlds' verdict on the move of `action` from `state`, run in each
        perturbed world in turn until one fails: (that failure's kind or None, s simulated, moves
        run). The servo noise of a run comes from a stream fixed by (world, state, placement), so a
        move's verdict does not depend on which worker or in what order it is judged."""
        key = int.from_bytes(hashlib.blake2b(state_key(state), digest_size=8).digest(), "little")
        target = np.array(action.target)
        seconds = 0.0
        for k, world in enumerate(self.perturbed, start=1):
            world.set_compact_state(state.compact)
            rng = np.random.default_rng([k, action.index, key])
            outcome = move_foot(world, action.foot, target, self.params, rng, limits=self.limits,
                                servo_noise_std=self._perturbed_servo_noise)
            seconds += outcome.duration
            if not outcome.reached:
                return outcome.status, seconds, k
        return None, seconds, len(self.perturbed)

    def _rest(self, outcome: MoveOutcome) -> MoveOutcome:
        """The move `outcome` followed by `settings.rest_s` of standing on its last servo
        targets, simulated in this world and appended to its recorded rows (the replay sends
        them too). The support margin of the rest rows repeats the move's last one."""
        world = self.world
        n = int(round(self.settings.rest_s / world.settings.control_dt))
        held = outcome.targets[-1] if outcome.control_steps else world.targets
        world.set_targets(held)
        measured = np.empty((n, 18))
        for k in range(n):
            world.control_step()
            measured[k] = world.omega()
        last_margin = outcome.support_margin_trace[-1:] if outcome.control_steps else np.zeros(1)
        return dataclasses.replace(
            outcome,
            duration=outcome.duration + n * world.settings.control_dt,
            control_steps=outcome.control_steps + n,
            support_margin_trace=np.concatenate([outcome.support_margin_trace, np.repeat(last_margin, n)]),
            targets=np.concatenate([outcome.targets, np.tile(world.targets, (n, 1))]),
            base_positions=np.concatenate([outcome.base_positions, measured[:, :3]]),
            joint_positions=np.concatenate([outcome.joint_positions, measured[:, 6:]]),
            body_rpy=np.concatenate([outcome.body_rpy, measured[:, 3:6]]),
        )

    def screened(self, state: PlanState, action: FootAction, kind: str) -> Transition:
        """The failed child of a placement a kinematic screen ruled out (`lookahead`): the failure
        penalty, no time, no progress, never simulated."""
        parts = self.reward_parts(0.0, 0.0, True)
        record = StepRecord(kind, 0.0, parts, None)
        return Transition(action=action, reward=float(sum(parts.values())), state=state, terminal=True, success=False,
                          info={"record": record})

    def expand(self, state: PlanState, actions: list[FootAction] | None = None) -> list[Transition]:
        return [self.step(state, a) for a in (actions if actions is not None else self.actions(state))]


@dataclass(frozen=True, eq=False)
class DeferredVerdict:
    """What a provisional transition needs to become final once the perturbed worlds have
    judged its move: the move's start state and placement, and the state and outcome where the
    move ended in the planner's world (before any rest), which a failure keeps."""

    state: PlanState
    action: FootAction
    after: PlanState
    outcome: MoveOutcome


def settled(provisional: Transition, perturbed_s: float = 0.0, perturbed_moves: int = 0) -> Transition:
    """A provisional transition as final: its move reached in every perturbed world
    (`perturbed_s` seconds over `perturbed_moves` runs), or there are none to judge it."""
    record: StepRecord = provisional.info["record"]
    final_record = dataclasses.replace(record, simulated_s=record.simulated_s + perturbed_s, perturbed_moves=perturbed_moves)
    return dataclasses.replace(provisional, info={"record": final_record}, provisional=False)


def state_key(state: PlanState) -> bytes:
    """The bytes that identify a search state: its whole simulator state and footstep count (the
    next foot). Equal keys give equal moves, the simulation being deterministic."""
    c = state.compact
    arrays = (c.base_pos, c.base_quat, c.base_lin_vel, c.base_ang_vel, c.q, c.qdot, c.targets)
    return b"".join(a.tobytes() for a in arrays) + np.array([c.time, state.sim_time, state.steps], dtype=float).tobytes()


def failure_kinds(failures: Sequence[Any], depth: int) -> Counter[str]:
    """How a search's failed nodes (`SearchResult.failures`) at `depth` failed: {move failure
    kind, or screen kind for a placement never simulated: count}."""
    return Counter(n.transitions[-1].info["record"].status for n in failures if n.depth == depth)


def plan_info(transition: Transition) -> dict[str, Any]:
    """A footstep as plain data for plan.json."""
    record: StepRecord = transition.info["record"]
    action: FootAction = transition.action
    return {
        "foot": LEG_NAMES[action.foot],
        "action_index": action.index,
        "offset": list(action.offset),
        "target": list(action.target),
        "status": record.status,
        "duration_s": record.duration,
        "reward": transition.reward,
        "reward_parts": record.reward_parts,
        "final_foot_error_m": record.outcome.final_foot_error,
        "max_support_drift_m": record.outcome.max_support_drift,
        "min_support_margin_m": float(record.outcome.support_margin_trace.min()) if record.outcome.control_steps else None,
    }
