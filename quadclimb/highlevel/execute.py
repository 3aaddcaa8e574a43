"""`quadclimb execute`: closed-loop climbing in a noisy world (issue 12, paper footnote 11).

The robot's world is not the planner's. A noise level (`scenarios.load_noise_level`) and a seed
draw one `WorldNoise`; the robot's `World` is built from `perturbed_terrain` (every box a few mm
off the file) and `apply_world_noise` changes its friction, masses and torque caps. Every servo
target sent carries Gaussian noise from `noise.servo_rng()`.

Low level, every control step: the single-foot controller works from `estimate_state` of the
world's true Ω (the camera array and IMU of footnote 11, from `noise.estimate_rng()`) and from
the planner's terrain file as its model of the terrain (`FootMove(observe=, terrain_model=)`).
The safety monitor — a fall, a non-foot touch, a support foot slipping — judges the true world.

High level, after every footstep: the state reached is estimated once and compared with the
state the plan being followed predicted for that footstep. The robot follows the plan while the
estimated feet stay within `ExecuteSettings.drift_tolerance_m` of the predicted ones, and
replans — a beam search of width `replan_width` and depth `replan_horizon` from a copy of the
estimated state placed in the planner's own noise-free world (`World.place_posture`, the
estimated joints and the servo targets the robot holds) — when
- `drift`: the estimate is farther than that from the prediction;
- `move_failed`: a move failed and left the robot standing (a move that stalls, times out, runs
  out of support or lets a support foot slip); the same foot is tried again from where it is;
- `plan_exhausted`: the plan ran out before the goal (a receding-horizon plan does);
- `goal_not_reached`: the plan ran out at the goal, but after resting on its last targets the
  robot does not climb by DESIGN.md's rule (a foot a few mm short, say).
With `ExecuteSettings.touch_map_tolerance_m` the replans search a map corrected by what the feet
touched (`touch_map.TouchedMap`). A fall (`tip_over`, `non_foot_contact`, `numerical`) ends the
run; so do `max_moves` moves, or `progress_window` footsteps in which the estimated body gets
no farther (`no_progress`), each judged after a rest as at the end of a plan. Why this design,
and the measurements behind its numbers, are in `docs/execution_format.md`.

Success: `success.climb_failures` in the noisy world after the robot has rested
`ExecuteSettings.rest_s` on its last servo targets (issue 12, item 3).

Determinism: every random number comes from the seed's streams (`WorldNoise`), the moves run in
this process, and the replans' expansions go through the executor as the planner's do
(`planner.BeamExpander`), whose results do not depend on the number of workers: the same seed
gives the same record with any `--workers`.

Files (written atomically after every footstep, so an interrupted run keeps what it did):
`execution.json` (kind `closed_loop_execution`), `trajectory.npz` (DESIGN.md's format from the
noisy world, with every world setting a replay needs) and `summary.md`; the format is
`docs/execution_format.md`. Units: SI (m, s, rad); quaternions xyzw.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from scipy.spatial.transform import Rotation

from quadclimb.artifacts import (
    atomic_save_npz,
    atomic_write_text,
    display_path,
    provenance,
    sha256_file,
    write_artifact,
)
from quadclimb.config import TerrainConfig, load_terrain, resolve_obstacle
from quadclimb.highlevel.commands import planner_settings as command_planner_settings
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.lookahead import stance_length
from quadclimb.highlevel.mdp import FootAction, FootstepMDP, PlannerSettings, PlanState, failure_kinds
from quadclimb.highlevel.plan_io import (
    LoadedPlan,
    check_terrain,
    load_plan,
    start_arrays,
    world_setting_arrays,
    write_plan,
)
from quadclimb.highlevel.planner import DEFAULT_FALLBACK_WIDTH, BeamExpander, plan_footsteps, widths_to_search
from quadclimb.highlevel.search import SearchInterrupted, beam_search
from quadclimb.highlevel.touch_map import TouchedMap
from quadclimb.highlevel.value import load_value
from quadclimb.kinematics import Kinematics, get_kinematics, stance_ik
from quadclimb.lowlevel.move import FootMove, MoveLimits, MoveOutcome
from quadclimb.lowlevel.params import ControllerParams, load_params
from quadclimb.media import save_gif
from quadclimb.parallel import Executor, SerialExecutor
from quadclimb.robot import CRAWL_ORDER, FOOT_INDEX, LEG_NAMES, load_robot, rpy_matrix
from quadclimb.scenarios import (
    NoiseLevel,
    WorldNoise,
    apply_world_noise,
    draw_world_noise,
    estimate_state,
    load_noise_level,
    perturbed_terrain,
)
from quadclimb.schema import ConfigError
from quadclimb.sim import SimSettings, World, quaternions_from_rpy, rpy_from_quaternion
from quadclimb.sim.render import add_marker, remove_marker
from quadclimb.success import climb_failures

EXECUTION_KIND = "closed_loop_execution"
# Move ends after which the robot is down: the run is over (any other failure is replanned).
FALL_KINDS = ("tip_over", "non_foot_contact", "numerical")
# m: an estimated foot this close to the map's surface (or below it) is taken to stand on it when
# a replan places the estimate in the planner's world; a raised foot is farther.
STANDING_SNAP_M = 0.008
# m: a touch within this horizontal distance of the target is the foot landing on the surface
# under it (`ExecuteSettings.touchdown_guard`); farther it meets the rim or a face on the way.
TOUCHDOWN_GUARD_RADIUS_M = 0.015
# m: a landed foot's touch measures the box under it only this far inside its top face: the foot's
# 8 mm radius and a few mm of landing and estimate error (`ExecuteSettings.touch_map_tolerance_m`).
TOUCH_INSET_M = 0.015
# m: a touch this much farther from the mapped top than the level's height error is of something
# else (the estimate's few mm of height error beyond it).
TOUCH_SLACK_M = 0.004
# What the controller works from (`ExecuteSettings.estimator`).
ESTIMATORS = ("odometry", "readings")


@dataclass(frozen=True)
class ExecuteSettings:
    """How the closed loop follows, checks and replans (measured choices: docs/execution_format.md).

    Attributes:
        plan_width: beam width of the nominal plan made before the run when none is given
            (`quadclimb plan`'s default, 10).
        plan_fallback_width: that plan's second, wider beam when the first dead-ends
            (`plan_footsteps`; `quadclimb plan`'s default; None: none). Replans widen by
            `replan_fallback_width`.
        replan_width: beam width of a replan. 3 keeps a replan at a few seconds on 2 workers.
        replan_fallback_width: a replan's second, wider beam (None or <= replan_width: none),
            searched from the same root when the first beam dies after its first footstep (every
            child of its last beam failed before the horizon); the placements the first search
            simulated are not simulated again. Without it most replans at `hard` dead-ended within
            one to three footsteps, and the robot walked those short plans into the next dead end
            (runs out of moves). Measured on the robustness suite's robust plans at `hard`, seeds
            1-5: 10 of 40 climbed with 10, 2 of 40 without (docs/execution_format.md).
        replan_perturbed_worlds: the perturbed copies of the planner's world a replan's moves
            must also succeed in (`PlannerSettings.perturbed_worlds`; None: as many as the plan
            followed asked for). 0: a nominal plan made with them is followed, its replans judge
            each move by one noise-free simulation. Measured on the robustness suite's four
            heights at `mild` (the plan made with 3 worlds of `mild`), the four seeds whose runs
            replanned most (2, 4, 8, 10): 3 of 4 climbed with 0, 2 of 4 with the plan's 3, and
            the runs took 43-91 s against 148-229 s.
        replan_slip_tolerance_m: the support-foot drift a replan's moves may make in the
            planner's world (`PlannerSettings.slip_tolerance_m`; None: the plan's). A nominal plan
            held to a tighter limit (the robustness suite's 6 mm) keeps its own; its replans start
            from wherever the noise left the robot and find fewer moves under it. Measured at
            `hard` on the 6 mm plans of the -20 deg and irregular 2/4 steps: with the plan's 6 mm
            0 of 16 climbed (14 out of moves), with 10 mm 3 of 16 (session 20).
        replan_stance_slack_m: how much longer than the longest stance of the nominal plan
            (`lookahead.stance_length`: foremost foot ahead of rearmost along the direction of
            travel, over the plan's start and every footstep it predicts) a replan may stretch
            the robot's stance (the `long_stance` screen; None: no limit; none either when the
            replans search without the screens, following a plan made with them off). Without
            it, a run that ran out of moves had mostly got there by stretching: replans from a
            noisy state chose front-foot placements far ahead while the rear foot could not
            follow, and the run shuffled on the spot: the longest stance of 25 of the robustness suite's 28 runs at
            `hard` that ran out of moves went more than 1 cm past their plan's longest, of 8 of
            its 31 climbs (session 25). Measured with 1 cm against none on the suite's robust
            plans and worlds (session 26, all 240 closed-loop runs, docs/execution_format.md):
            `hard` seeds 1-10 climbed 37 of 80 against 31 (10 won, 4 lost), `mild` seeds 1-10 78
            against 76 (3 won, 1 lost), `mild` seeds 11-20 71 against 71 (1 won, 1 lost); 5 of the
            22 `hard` runs out of moves stretched past their plan's longest by more than 1 cm.
        replan_rise_clearance_m: how far a replan's foothold keeps from a rise, the foot of a
            riser (`LookaheadSettings.rise_clearance`; None: the plan's rim screen on both sides).
            The robust plans keep 30 mm from a rim on either side of a riser: on top for the foot
            that slides back off it; below it a foot has nothing to slide off. A rear foot that
            slipped back into that band below the step could only leave it in a stride past both
            sides, which ends `unsupported`: 588 of the placements refused at the stuck feet's
            replans at `hard` were `on_edge` (session 26). 20 mm is the foot's 8 mm radius,
            `hard`'s 6 mm box error and about 6 mm of landing error. Measured with 20 mm against
            none on the robustness suite's plans and worlds (session 27, docs/execution_format.md):
            `hard` seeds 1-10 climbed 41 of 80 against 37 (10 won, 6 lost; 13 runs out of moves
            against 22, 26 falls against 21), seeds 11-20 39 of the 76 runs made against 36 (7
            won, 4 lost), `mild` seeds 1-10 78 of 80 against 78 (75 runs the same trajectory).
            Fewer runs stuck, more falls; off by default until `mild` is measured beyond seed 10.
        replan_horizon: footsteps a replan searches ahead (its `max_depth`); 4 is one crawl
            cycle. A replan that does not reach the goal within it is followed to its end and
            replanned again (`plan_exhausted`).
        drift_tolerance_m: replan when an estimated foot is farther than this from where the
            plan predicted it after the footstep. Lower replans on estimate noise alone (the
            estimate of a foot is a few mm off at `mild`); higher lets the robot walk a plan
            whose footholds no longer fit where it stands. Measured on step4cm at `mild`
            (seeds 1-10, the shipped plan): 1 cm climbed 3 of 10, 2 cm, 3 cm and never (1 m)
            6 of 10 each: a replan from a placed copy of the estimate often finds every placement
            failing in the planner's world, where the plan's next footholds would still do.
        rest_s: s the robot rests on its last servo targets before success is judged (item 3).
        recovery_rest_s: s it rests after a failed move before its state is estimated, so the
            replan starts from a robot at rest as a placed state is.
        touchdown_depth_m: how far below the mapped surface a foot aims (None: the noise
            level's `terrain_error.max_height_offset_m`). A box of the robot's world may be that
            much lower than the map; aimed at the map's surface, the foot would stop in the air
            above it and the move would never be reached (it stalls).
        touchdown_slack_m: vertical error a reached foot is forgiven (`MoveLimits.vertical_slack`;
            None: twice the level's height error, since a foot aimed that deep touches a surface
            anywhere from the aimed height to twice the error above it). The horizontal error
            keeps the planner's 4 mm tolerance: with 4 mm + twice the error on the whole
            distance, feet landed 10-17 mm from their targets at `mild` and the plan drifted.
        absolute_weight: how far the leg odometry's planted feet move before each move toward
            where the absolute readings of the move before put them, on average (`LegOdometry`);
            0 (the default) is odometry alone between rests, re-planted from the averaged
            readings of each rest. Measured on step4cm at `mild` (seeds 2-4, one nominal plan):
            0 climbed 2 of 3, 0.5 none of 2, 1 none of 3: the correction before a move shifts
            the believed feet by a few mm at once, and the move after it slipped within 0.2 s.
        frame_gain: the leg odometry's frame correction (`LegOdometry`): every control step the
            whole estimate, body and planted feet together as one rigid body, moves this
            fraction of the way toward the pose the absolute sensors read, and the support feet
            the controller holds move with it. 0 is the odometry alone between rests. The
            odometry cannot see a support foot slip, so without it its frame wandered a few mm
            from the world's per footstep and feet landed a median 10.6 mm (p90 22) from their
            targets on the 2.6 cm step at `mild`; with 0.03 (about 33 control steps, 0.55 s, of
            readings averaged) 5.2 mm over the robustness suite's runs (docs/execution_format.md).
        other_feet_when_stuck: when a replan finds no placement of the foot whose turn it is
            that succeeds in the planner's world, search again from the same state with the
            next feet of the crawl order (up to three), and go on from the one that moves;
            only when none does is the stuck foot's least-failed placement tried.
        stuck_partner_back_dx: on from session 28 (empty: off). When a replan finds no
            placement of the foot whose turn it is and most of them failed `unsupported`
            (lifting it puts the CG outside the triangle of the other three feet), the other
            foot at the same end of the
            body (the other rear foot for a rear one) steps back first: placements this far
            along the direction of travel from its nominal position (m, negative: behind it;
            the grid's `stride_dy` across), below the grid's shortest stride. A search runs
            from that foot's turn for each back-step, the shortest first, and the first path
            that moves the stuck foot too (the third footstep of the crawl from there) is
            taken; else the feet are passed over as without it (`other_feet_when_stuck`). A
            foot left behind is held by the diagonal of the two feet it does not share an end
            with: the forward placements of every foot of the grid walk that diagonal forward,
            and none moves it back. Measured on the four heights at `mild`, seed 20 (the
            committed run, out of progress with the left rear foot on the 1.5 cm box): all 15
            of its placements failed `unsupported`, and after the right rear foot stepped 7 cm
            behind its nominal place 12 of them reached. Over the robustness suites' seeds
            1-20 it changed 80 of the 320 closed-loop runs: `mild` 152 of 160 climbs against
            149, `hard` 84 against 75 (session 28, docs/execution_format.md).
        touch_map_tolerance_m: correct the planner's map by touch (`touch_map.TouchedMap`; None:
            the file's map throughout, the loop before session 30). After every reached move
            the estimated centre of the foot that landed, less its radius, measures the top of
            the box under it (at least `TOUCH_INSET_M` inside its top face); once the median
            of a box's measurements is farther than this from the top the map gives it, the
            replans (and the controller's model of the terrain) use a map with that box's top
            moved there. The plan being
            followed is kept, and the replans that drift or a failed move call for search the
            corrected map: a replan forced at each correction (the first footstep, as a rule)
            trades the robust plan for a width-3 search, and on the first 16 `hard` runs tried
            so (session 29) it climbed 10, as many as without the map. The record lists the
            corrections (`map_corrections`). With 2 mm, on the robustness suites' seeds 1-20:
            `hard` 101 of 160 climbs against 84 (34 runs won, 17 lost), `mild` 152 of 160 as
            without it (3 won, 3 lost); the default since session 30 (docs/execution_format.md).
        settle_control_steps: consecutive control steps a foot must touch within the goal
            tolerance for its move to be reached (`MoveLimits.settle_control_steps`). More
            keeps the targets building after touchdown: 5 made 3 of 4 first moves of step4cm
            slip at `mild`, against none with the planner's 1.
        slip_tolerance_m: the safety monitor's limit on a support foot's drift in a move
            (`MoveLimits.slip_tolerance`; the planner's is 1 cm). 30 mm from session 21, with
            `touchdown_guard` (measured there); 15 mm before, which stopped moves that creep
            10-16 mm over 1-2 s at `hard` just before they were reached.
        max_moves: moves attempted (reached or failed) before the run gives up; then the robot
            rests and is judged as at the end of a plan (`judge_at_rest`).
        progress_window: footsteps (reached or failed) in which the estimated body must get
            `progress_min_m` farther along x than it had ever been before them; when it does
            not (`made_no_progress`), the robot rests, is judged as at the end of a plan, and
            the run ends as `no_progress` (None: only `max_moves` ends it). A run stuck behind
            a foot otherwise shuffles on the spot, replanning every footstep, until its moves
            run out. Measured on the 423 distinct closed-loop records of sessions 20-22 (suite
            and ad-hoc runs, `mild` and `hard`, every loop variant of then), 12 footsteps and
            5 mm stop 69 of the 237 failed runs, 52 of the 71 that ran out of moves, and 2 of the
            186 climbs, both of which climbed on their 40th and last move after a stall (16
            footsteps: no climb, 48 failures); on session 21's runs of today's loop (18 at
            `hard`, 16 at `mild`) it stops the 6 runs that ran out of moves 2-12 footsteps
            early, and no climb, saving 498 s of replanning of their 3,207 s (session 23).
        progress_min_m: m the body must advance within `progress_window` footsteps.
        frame_every: control steps between GIF frames (with a GIF).
        restart_contacts: drop the robot world's contact manifolds before every move, as the
            planner does when it restarts a footstep from a saved state (a simulator check, not
            a robot's behaviour). At `none` a run then makes the plan's footsteps with the plan's
            control rows, move for move; without it, contacts that persist from one footstep
            to the next (PyBullet's warm-started impulses and friction anchors) make the first
            move of step4cm 2 rows shorter than planned and the run drifts from there
            (tests/test_execute.py).
        replay_targets: make a planned footstep by sending the servo targets the planner's move
            sent (the plan's own rows, as the open-loop replay does), with the safety monitor
            and the estimate running, instead of running the controller on the estimate; the
            checks after it (drift from the plan's prediction, a failed move) and the replans
            are as without it. A move tried after a replan found no placement that succeeds
            (`replan_least_failed`) has no rows and runs the controller.
        estimator: what the controller works from every control step: "odometry" (`LegOdometry`,
            at every level, `none` included) or "readings" (each reading as it comes,
            `SensorReadings`). At `none` the readings are the true state, which the planner's
            own moves work from, so with `restart_contacts` they make a plan move for move (the
            simulator checks of tests/test_execute.py). Before session 21 `none` used the
            readings and every other level the odometry; on the robustness suite's robust
            plans at `none` (seed 1, default settings otherwise) the readings climbed 3 of 8
            (2 cm, -20 deg, irregular 2/4; the 4 cm, 6 cm, +20 deg and irregular 6/3 steps
            fell, four heights ran out of moves) and the odometry 7 of 8 (the 4 cm step ran
            out of moves after 13 replans).
        touchdown_guard: when the moving foot touches the surface under its target above the
            depth it aims at, its goal rises to that surface (`guarded_goal`), so the leg
            stops pressing down. Without it, at `hard` (6 mm of box error, so feet aim 6 mm
            deep) a foot that touched short of its 4 mm tolerance pressed on while it slid
            there, the body rose on it, and another foot came off the ground; the next move
            stood on that foot, the robot dropped onto it and every foot slid. Measured in
            session 21 (closed loop, `hard`, six robust plans, seeds 1-3, ad-hoc runs side by
            side): a support foot was more than 4 mm above the surface at the start of 121 of
            633 moves with 15 mm and no guard, of 6 of 408 with the guard and 30 mm; the runs
            climbed 6 and 7 of 18, the climbs with median 9.5 and 3 replans, and more of the
            failures were falls (docs/execution_format.md, "Session 21").
    """

    plan_width: int = 10
    plan_fallback_width: int | None = DEFAULT_FALLBACK_WIDTH
    replan_width: int = 3
    replan_horizon: int = 4
    drift_tolerance_m: float = 0.020
    rest_s: float = 0.5
    recovery_rest_s: float = 0.25
    touchdown_depth_m: float | None = None
    touchdown_slack_m: float | None = None
    absolute_weight: float = 0.0
    frame_gain: float = 0.03
    other_feet_when_stuck: bool = True
    replan_fallback_width: int | None = 10
    replan_perturbed_worlds: int | None = 0
    replan_slip_tolerance_m: float | None = 0.010
    replan_stance_slack_m: float | None = 0.010
    replan_rise_clearance_m: float | None = None
    stuck_partner_back_dx: tuple[float, ...] = (-0.07, -0.05, -0.03)
    touch_map_tolerance_m: float | None = 0.002
    # What a record written before a field existed ran with (`from_record`).
    BEFORE_FIELDS_EXISTED: ClassVar[dict[str, Any]] = {"frame_gain": 0.0, "other_feet_when_stuck": False,
                                                       "replan_fallback_width": None, "replan_slip_tolerance_m": None,
                                                       # the odometry at every level but `none` (the
                                                       # readings there); the suites run mild and hard
                                                       "estimator": "odometry", "touchdown_guard": False,
                                                       "progress_window": None, "replan_stance_slack_m": None,
                                                       "replan_rise_clearance_m": None, "stuck_partner_back_dx": (),
                                                       "touch_map_tolerance_m": None}
    settle_control_steps: int = 1
    slip_tolerance_m: float = 0.030
    max_moves: int = 40
    progress_window: int | None = 12
    progress_min_m: float = 0.005
    frame_every: int = 8
    restart_contacts: bool = False
    replay_targets: bool = False
    estimator: str = "odometry"
    touchdown_guard: bool = True

    @classmethod
    def from_record(cls, recorded: dict[str, Any]) -> ExecuteSettings:
        """The settings an execution record (or a robustness cell) wrote, `asdict` of them. A
        field added since takes the value that means what the loop did before it existed, not
        today's default. Raises TypeError on a field today's settings do not have."""
        return cls(**{**cls.BEFORE_FIELDS_EXISTED, **recorded})

    def __post_init__(self) -> None:
        # A record's JSON list and a tuple are the same setting (frozen: set through object).
        object.__setattr__(self, "stuck_partner_back_dx", tuple(float(dx) for dx in self.stuck_partner_back_dx))
        if any(not dx < 0.0 for dx in self.stuck_partner_back_dx):
            raise ValueError(f"stuck_partner_back_dx must be negative (behind the nominal place), got {self.stuck_partner_back_dx!r}")
        for name in ("plan_width", "replan_width", "replan_horizon", "max_moves", "frame_every", "settle_control_steps"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")
        if self.progress_window is not None and int(self.progress_window) < 1:
            raise ValueError(f"progress_window must be >= 1 or None, got {self.progress_window!r}")
        for name in ("drift_tolerance_m", "rest_s", "recovery_rest_s", "slip_tolerance_m", "progress_min_m"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if self.replan_perturbed_worlds is not None and int(self.replan_perturbed_worlds) < 0:
            raise ValueError(f"replan_perturbed_worlds must be >= 0 or None, got {self.replan_perturbed_worlds!r}")
        if self.replan_slip_tolerance_m is not None and not self.replan_slip_tolerance_m > 0.0:
            raise ValueError(f"replan_slip_tolerance_m must be > 0 or None, got {self.replan_slip_tolerance_m!r}")
        if self.replan_stance_slack_m is not None and not self.replan_stance_slack_m >= 0.0:
            raise ValueError(f"replan_stance_slack_m must be >= 0 or None, got {self.replan_stance_slack_m!r}")
        if self.touch_map_tolerance_m is not None and not self.touch_map_tolerance_m >= 0.0:
            raise ValueError(f"touch_map_tolerance_m must be >= 0 or None, got {self.touch_map_tolerance_m!r}")
        if self.replan_rise_clearance_m is not None and not self.replan_rise_clearance_m >= 0.0:
            raise ValueError(f"replan_rise_clearance_m must be >= 0 or None, got {self.replan_rise_clearance_m!r}")
        if self.replan_fallback_width is not None and int(self.replan_fallback_width) < 0:
            raise ValueError(f"replan_fallback_width must be >= 0 or None, got {self.replan_fallback_width!r}")
        if not 0.0 <= self.absolute_weight <= 1.0:
            raise ValueError(f"absolute_weight must be in [0, 1], got {self.absolute_weight!r}")
        if not 0.0 <= self.frame_gain <= 1.0:
            raise ValueError(f"frame_gain must be in [0, 1], got {self.frame_gain!r}")
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {list(ESTIMATORS)}, got {self.estimator!r}")


class LegOdometry:
    """The robot's state estimator: leg odometry anchored on the planted feet, its frame pulled
    toward the absolute sensors' readings (a complementary filter).

    Every call takes one reading of the sensors (`scenarios.estimate_state`: body position and
    orientation from the camera array and IMU, joints from the encoders) and keeps its joints;
    the body pose is the one that puts the support feet, through the encoders, where they were
    planted (`anchors`, (4, 3) m), by `iterations` Gauss-Newton steps on the 9 support-foot
    coordinates from the last pose. Planted feet do not move, so the pose is nearly as precise
    as the encoders and does not scatter from one control step to the next as the raw readings
    do (2 mm and 0.5 deg at `mild`). Fed the raw readings, the controller's support-foot
    potential chased their scatter until a support foot slipped; an exponential filter of them
    lagged, and its lag alone made moves slip at `none` (docs/execution_format.md).

    Feet creep a few mm per move and slip, which the odometry cannot see: its frame wanders from
    the world's, and a foot it moves lands that far from its target. So every call moves the
    whole estimate, body and planted feet as one rigid body, `frame_gain` of the way toward the
    body pose the reading gives (`last_shift` is that move, for the support feet the controller
    holds): the posture the controller sees, support feet against body, is untouched, so it
    has nothing to push against, while where the robot stands follows the readings' average
    (the 2 mm scatter of one reading falls to about 0.3 mm at 0.03). Moving each anchor on its
    own toward its own reading's foot instead (`absolute_weight`, before each move, of the
    mean offset over the move before) bends that posture by a few mm at once, and the moves
    after it slipped (measured: see `ExecuteSettings`). While
    the robot rests (at the start, after a failed move, before the verdict) `replant` puts the
    estimate and the anchors where the mean of the rest's readings says. It runs at every
    level, `none` included (`ExecuteSettings.estimator`).

    Measured (issue 12, step4cm, the shipped plan, drift replans off, seeds 1-10): at `mild`
    without its state-estimate noise the raw readings (the true state) climbed 0 of 10; the
    odometry run on them anyway climbed 3 of 10, and at `none` it climbed where the readings do
    not. With perfect sensors it kept the readings until session 21, from a measurement on the
    flat course of tests/test_execute.py with an older loop (the odometry made a support foot
    slip 8 times there); with today's loop the course climbs either way, and on the robustness
    suite's robust plans at `none` the readings climbed 3 of 8 and the odometry 7 of 8
    (`ExecuteSettings.estimator`).
    """

    def __init__(self, level: NoiseLevel, rng: np.random.Generator, kin: Kinematics, absolute_weight: float,
                 iterations: int = 2, frame_gain: float = 0.0):
        self.level, self.rng, self.kin = level, rng, kin
        self.absolute_weight, self.iterations = float(absolute_weight), int(iterations)
        self.frame_gain = float(frame_gain)
        # The rigid shift the last call gave the estimate (`frame_gain`), for the controller's
        # held support feet; None while there is none.
        self.last_shift: Callable[[np.ndarray], np.ndarray] | None = None
        self.state: np.ndarray | None = None  # (18,) the last estimate
        self.anchors: np.ndarray | None = None  # (4, 3) m, where the planted feet are believed to be
        self.support = [0, 1, 2, 3]
        self._offset_sum = np.zeros((4, 3))  # m, readings' feet minus the odometry's, summed
        self._offsets = 0

    def reading(self, measured: np.ndarray) -> np.ndarray:
        """One reading of the sensors for the true Ω `measured` (18,)."""
        return estimate_state(self.level, measured, self.rng)

    def replant(self, readings: np.ndarray) -> None:
        """The estimate and every anchor from the mean of readings (n, 18) taken at rest."""
        self.state = np.mean(np.asarray(readings, dtype=float).reshape(-1, 18), axis=0)
        self.anchors = self.kin.foot_positions(self.state)
        self._offset_sum[:], self._offsets = 0.0, 0
        self.last_shift = None

    def start_move(self, support: list[int]) -> None:
        """Before a move of the foot not in `support`: every foot where the odometry has it now,
        corrected by the readings of the move before (class docstring)."""
        if self.state is None:
            raise RuntimeError("the odometry has no state yet: replant it from readings at rest first")
        self.anchors = self.kin.foot_positions(self.state)
        if self._offsets:
            self.anchors = self.anchors + self.absolute_weight * self._offset_sum / self._offsets
        self._offset_sum[:], self._offsets = 0.0, 0
        self.support = list(support)

    def _move_frame(self, error: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
        """Move the estimated body by `error` (6,): a position (m) and a rotation vector (rad),
        world frame. The joints stay, so every foot moves with the body as one rigid body and
        the controller sees the same posture, only placed where the readings say. Returns that
        rigid move for other world points (the anchors, the controller's held support feet)."""
        rotation = Rotation.from_rotvec(error[3:])
        orientation = rotation * Rotation.from_euler("xyz", self.state[3:6])
        body = self.state[:3].copy()
        self.state = self.state.copy()
        self.state[:3] = body + error[:3]
        self.state[3:6] = orientation.as_euler("xyz")

        def shift(points: np.ndarray) -> np.ndarray:
            """World points (n, 3) moved with the estimated body."""
            return rotation.apply(np.asarray(points, dtype=float) - body) + body + error[:3]

        return shift

    def __call__(self, measured: np.ndarray) -> np.ndarray:
        """The estimate (18,) after one more reading of the true Ω `measured`."""
        reading = self.reading(measured)
        if self.state is None:
            raise RuntimeError("the odometry has no state yet: replant it from readings at rest first")
        omega = np.concatenate([self.state[:6], reading[6:]])
        for _ in range(self.iterations):
            feet, jac = self.kin.fk_and_jacobians(omega)[:2]
            residual = (feet[self.support] - self.anchors[self.support]).reshape(-1)
            base_jacobian = jac[self.support][:, :, :6].reshape(-1, 6)
            omega[:6] -= np.linalg.lstsq(base_jacobian, residual, rcond=None)[0]
        self.state = omega
        if self.absolute_weight:  # the offsets only serve `start_move`'s per-foot correction
            self._offset_sum += self.kin.foot_positions(reading) - self.kin.foot_positions(omega)
            self._offsets += 1
        if self.frame_gain:
            # The frame correction: the whole estimate, body and planted feet as one rigid
            # body, `frame_gain` of the way toward this reading's body pose.
            turn = Rotation.from_euler("xyz", reading[3:6]) * Rotation.from_euler("xyz", omega[3:6]).inv()
            self.last_shift = self._move_frame(self.frame_gain * np.concatenate([reading[:3] - omega[:3],
                                                                                 turn.as_rotvec()]))
            self.anchors = self.last_shift(self.anchors)
        return self.state.copy()


class SensorReadings(LegOdometry):
    """The controller works from every reading of the sensors as it comes, with nothing fused
    (`ExecuteSettings.estimator` "readings"): a simulator check at `none`, where the readings
    are the true state the planner's own moves work from, and an ablation elsewhere. Rests
    still average their readings (`replant`)."""

    def __call__(self, measured: np.ndarray) -> np.ndarray:
        reading = self.reading(measured)  # first, so the sensor stream is drawn as the odometry's
        if self.state is None:
            raise RuntimeError("the estimate has no state yet: replant it from readings at rest first")
        self.state = reading
        return reading.copy()


@dataclass(frozen=True)
class PlannedStep:
    """One placement of the plan being followed and what the plan predicted after it: the body
    position (3,) m and, when the plan knows the orientation, the four feet (4, 3) m (neither
    for a placement whose move failed in the planner's world)."""

    action: FootAction
    base_pos: np.ndarray | None
    feet: np.ndarray | None
    source: str  # "plan" (the nominal plan) or "replan"
    targets: np.ndarray | None = None  # (N, 12) rad: the servo targets the planner's move sent


@dataclass(frozen=True)
class ReplanRecord:
    """What one replan did, written with the footstep it chose: why it ran, its wall time (s),
    the moves it simulated, how far settling the estimate's copy in the planner's world moved a
    foot (m), the beam widths of the search that chose the footstep (the fallback's when the
    first beam died), how many feet of the crawl order it passed over because no placement
    of theirs succeeded (`other_feet_when_stuck`), and how the placements of the foot whose turn
    it was failed in the planner's world ({failure kind: count}, `mdp.failure_kinds`):
    why a foot was passed over, or what the least-failed move was chosen from."""

    reason: str
    wall_s: float
    moves_simulated: int
    root_settled_m: float
    widths: list[int]
    feet_skipped: int
    root_failures: dict[str, int]


def failed_mostly_unsupported(root_failures: dict[str, int]) -> bool:
    """Whether the placements of a foot that could be placed nowhere failed most often
    `unsupported` ({kind: count}, the first of equal counts in the record's sorted order): the
    foot `stuck_partner_back_dx` steps a partner back for."""
    return bool(root_failures) and max(root_failures, key=root_failures.get) == "unsupported"


def guarded_goal(goal: np.ndarray, foot: np.ndarray, target: Sequence[float], depth: float) -> np.ndarray:
    """The goal (3,) m of a moving foot aimed `depth` below its mapped `target` that touches the
    terrain with its centre at `foot` (3,) m, estimated (`ExecuteSettings.touchdown_guard`). A
    touch near the target, above the goal and no higher than the box's highest (`depth` above
    the map), is the surface under the target: the goal rises to it, since pressing on toward
    the deeper goal the leg pushed the body up and lifted another foot off the ground, which the
    next move then stood on. A foot that starts its move within that distance of its target
    stands on that surface already and aims at it the same way. Any other touch (the rim or a
    face on the way, or a foot already at its goal's height) leaves `goal` itself."""
    target = np.asarray(target, dtype=float)
    if float(np.hypot(*(foot[:2] - target[:2]))) > TOUCHDOWN_GUARD_RADIUS_M:
        return goal
    if not goal[2] < foot[2] <= target[2] + depth:
        return goal
    return np.array([goal[0], goal[1], foot[2]])


class ExecutionInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM made one) during `execute`: the record of the footsteps done is on
    disk; `kept` says where (the line the CLI prints)."""

    def __init__(self, kept: str):
        super().__init__("execution interrupted")
        self.kept = kept


@dataclass
class ExecutionResult:
    success: bool
    failure_kind: str | None  # None on a climb, else e.g. "fall:tip_over", "not_climbed", "stuck"
    reasons: list[str]  # climb_failures after the final rest, or what ended the run
    record: dict[str, Any]  # the execution.json payload
    out_dir: Path
    wall_s: float


@dataclass
class _Trajectory:
    """The rows of the noisy world's trajectory, one per control step, as they are run."""

    targets: list[np.ndarray] = field(default_factory=list)
    base_pos: list[np.ndarray] = field(default_factory=list)
    rpy: list[np.ndarray] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)
    footstep: list[np.ndarray] = field(default_factory=list)

    @property
    def rows(self) -> int:
        return sum(len(t) for t in self.footstep)

    def add(self, targets: np.ndarray, measured: np.ndarray, footstep: int) -> None:
        """Rows of sent targets (n, 12) and measured Ω (n, 18) belonging to `footstep` (-1: a rest)."""
        self.targets.append(np.asarray(targets, dtype=float).reshape(-1, 12))
        measured = np.asarray(measured, dtype=float).reshape(-1, 18)
        self.base_pos.append(measured[:, :3])
        self.rpy.append(measured[:, 3:6])
        self.q.append(measured[:, 6:])
        self.footstep.append(np.full(len(measured), footstep, dtype=np.int64))

    def arrays(self) -> dict[str, np.ndarray]:
        def rows(parts: list[np.ndarray], width: int) -> np.ndarray:
            return np.concatenate(parts) if parts else np.zeros((0, width))

        return {
            "q_target": rows(self.targets, 12),
            "base_pos": rows(self.base_pos, 3),
            "base_quat": quaternions_from_rpy(rows(self.rpy, 3)),
            "q": rows(self.q, 12),
            "footstep_index": np.concatenate(self.footstep) if self.footstep else np.zeros(0, dtype=np.int64),
        }


def nominal_steps_of_result(transitions, source: str) -> list[PlannedStep]:
    """The placements of a search path (planner transitions) with their predicted states."""
    return [PlannedStep(t.action, t.state.omega[:3].copy(), t.state.feet.copy(), source, _sent_targets(t)) for t in transitions]


def _sent_targets(transition) -> np.ndarray | None:
    outcome = transition.info["record"].outcome
    return None if outcome is None else np.array(outcome.targets, dtype=float)


def nominal_steps_of_plan(plan: LoadedPlan) -> list[PlannedStep]:
    """The placements of a plan file, each with the state its trajectory measured at the end of
    the footstep (the feet from the recorded orientation, when the plan has `base_quat` rows)."""
    kin = get_kinematics(load_robot())
    a = plan.arrays
    steps = []
    for info, (start, stop) in zip(plan.document["footsteps"], plan.footstep_rows):
        action = FootAction(int(info["action_index"]), FOOT_INDEX[info["foot"]], tuple(info["offset"]), tuple(info["target"]))
        last = stop - 1
        base = np.array(a["base_pos"][last], dtype=float)
        feet = None
        if "base_quat" in a and last >= 0:
            omega = np.concatenate([base, rpy_from_quaternion(a["base_quat"][last]), a["q"][last]])
            feet = kin.foot_positions(omega)
        steps.append(PlannedStep(action, base, feet, "plan", np.array(a["q_target"][start:stop], dtype=float)))
    return steps


def made_no_progress(xs: Sequence[float], window: int, min_advance_m: float) -> bool:
    """Whether the last `window` of the body positions `xs` (m along x, one per footstep, oldest
    first) got less than `min_advance_m` past the farthest of those before them
    (`ExecuteSettings.progress_window`). False while there are no more than `window`."""
    if len(xs) <= window:
        return False
    return max(xs[-window:]) - max(xs[:-window]) < min_advance_m


def _plain_float(value: float) -> float | None:
    """JSON has no infinity: a distance never measured (inf) is recorded as null."""
    return float(value) if math.isfinite(value) else None


class ClosedLoopRun:
    """One closed-loop execution in progress (what `execute` runs): the robot's noisy world, the
    planner's world for replans, the trajectory and the record so far."""

    def __init__(
        self,
        terrain: TerrainConfig,
        params: ControllerParams,
        value: Callable[[np.ndarray], np.ndarray],
        level: NoiseLevel,
        seed: int,
        planner_settings: PlannerSettings,
        settings: ExecuteSettings,
        executor: Executor,
        out_dir: Path,
        prov: dict[str, Any],
        gif: Path | None = None,
    ):
        self.cfg, self.params, self.value, self.level = terrain, params, value, level
        self.settings, self.planner_settings, self.executor = settings, planner_settings, executor
        self.out_dir, self.prov, self.gif = Path(out_dir), prov, gif
        self.noise: WorldNoise = draw_world_noise(level, seed, terrain)
        self.robot_terrain = perturbed_terrain(terrain, self.noise)
        self.world = World(self.robot_terrain)
        apply_world_noise(self.world, self.noise)
        self.world.reset_to_start()  # settled again, with the noisy masses, friction and servos
        self.start = self.world.compact_state()
        self.kin = get_kinematics(self.world.robot)
        self.servo_rng = self.noise.servo_rng()
        estimator = LegOdometry if settings.estimator == "odometry" else SensorReadings
        self.estimator = estimator(level, self.noise.estimate_rng(), self.kin, settings.absolute_weight,
                                   frame_gain=settings.frame_gain)
        # The robot has stood still while it settled: the sensors' readings of that time, as
        # many as the rest after a failed move takes.
        at_rest = self.world.omega()
        readings = [self.estimator.reading(at_rest) for _ in range(self.rest_rows(settings.recovery_rest_s))]
        self.estimator.replant(np.array(readings))
        # The planner's own world: replans start from copies of the estimated state placed here,
        # and the controller's model of the terrain is this world's (the file's boxes, or the map
        # the feet corrected: `touch`).
        self.replan_settings = replan_planner_settings(planner_settings, settings)
        self.mdp = FootstepMDP(terrain, params, self.replan_settings)
        self.touched: TouchedMap | None = None
        if settings.touch_map_tolerance_m is not None:
            self.touched = TouchedMap(terrain, Path(tempfile.mkdtemp(prefix="quadclimb-touch-map-")),
                                      float(settings.touch_map_tolerance_m), TOUCH_INSET_M,
                                      level.max_height_offset_m + TOUCH_SLACK_M)
        self.stance_limit_m: float | None = None  # the replans' `long_stance` limit, once a plan is adopted
        height_error = level.max_height_offset_m
        self.touchdown_depth = height_error if settings.touchdown_depth_m is None else settings.touchdown_depth_m
        slack = 2.0 * height_error if settings.touchdown_slack_m is None else settings.touchdown_slack_m
        self.limits = MoveLimits(vertical_slack=slack, settle_control_steps=settings.settle_control_steps,
                                 slip_tolerance=settings.slip_tolerance_m, early_ends=planner_settings.early_ends)
        self.control_dt = self.world.settings.control_dt
        self.intended = self.world.targets  # the targets the robot holds, before servo noise
        self.trajectory = _Trajectory()
        self.footsteps: list[dict[str, Any]] = []
        self.rests: list[dict[str, Any]] = []
        self.non_foot_touches: dict[str, float] = {}
        self.queue: list[PlannedStep] = []
        self.queue_reaches_goal = False
        self.steps_reached = 0  # footsteps placed: the crawl order's position
        self.sim_time = 0.0
        self.planning_wall_s = 0.0
        self.nominal_plan_wall_s = 0.0
        self.nominal_plan: str | None = None  # the plan.json followed first
        self.moves_simulated = 0
        self.replans: Counter[str] = Counter()
        # What the last replan did, for the record of the footstep it chose (`record_footstep`).
        self.pending_replan: ReplanRecord | None = None
        self.stop_reason = "running"
        self.outcome: dict[str, Any] = {"success": False, "failure_kind": None, "reasons": []}
        self.frames: list[np.ndarray] = []
        self.markers: list[int] = []
        self._started = time.perf_counter()
        if gif is not None:
            self.frames.append(self.world.render(400, 300))

    def close(self) -> None:
        self.world.close()
        self.mdp.close()
        if self.touched is not None:
            shutil.rmtree(self.touched.directory, ignore_errors=True)

    def touch(self, step: PlannedStep, estimate: np.ndarray) -> bool:
        """`touch_map_tolerance_m`: the foot that just landed measures the box under it; a map
        corrected by it replaces the planner's world the replans search in (its stance limit
        kept). True when the map changed."""
        if self.touched is None:
            return False
        self.touched.touch(self.kin.foot_positions(estimate)[step.action.foot], self.world.robot.foot_radius)
        corrected = self.touched.corrected(len(self.footsteps) - 1)
        if corrected is None:
            return False
        self.mdp.close()
        self.mdp = FootstepMDP(corrected, self.params, self.replan_settings)
        if self.stance_limit_m is not None and self.mdp.lookahead is not None:
            self.mdp.lookahead.max_stance_m = self.stance_limit_m
        return True

    # -- what the robot senses ----------------------------------------------------------------
    def observe(self, measured: np.ndarray) -> np.ndarray:
        """The robot's view of the true Ω: the state estimate (one sensor reading per call)."""
        return self.estimator(measured)

    # -- the plan being followed --------------------------------------------------------------
    def adopt(self, steps: list[PlannedStep], reaches_goal: bool) -> None:
        self.queue, self.queue_reaches_goal = list(steps), reaches_goal
        if steps and steps[0].source == "plan":
            self.limit_stance(steps)
        if self.gif is not None:  # the footholds of the plan now followed, for the reader of the GIF
            for body in self.markers:
                remove_marker(self.world.client, body)
            colour = (0.1, 0.75, 0.2, 1.0) if steps and steps[0].source == "plan" else (0.95, 0.45, 0.05, 1.0)
            self.markers = [add_marker(self.world.client, np.array(s.action.target), rgba=colour) for s in steps]

    def limit_stance(self, steps: list[PlannedStep]) -> None:
        """Hold the replans to the nominal plan's longest stance plus `replan_stance_slack_m`:
        over the plan's own start (the planner's world at rest) and the feet it predicts after
        each footstep (a plan file without orientations predicts none: its start alone). None
        when the replans search without the screens (a plan made with `--no-screen`)."""
        slack = self.settings.replan_stance_slack_m
        if slack is None or self.mdp.lookahead is None:
            return
        heading = self.mdp.heading
        longest = max([stance_length(self.mdp.root().feet, heading)]
                      + [stance_length(s.feet, heading) for s in steps if s.feet is not None])
        self.stance_limit_m = longest + float(slack)
        self.mdp.lookahead.max_stance_m = self.stance_limit_m

    def plan_nominal(self, on_depth=None) -> None:
        """The nominal plan from the start, in the planner's world, as `quadclimb plan` makes it;
        written to `nominal_plan/` beside the record, so another run can follow it (`--plan`)."""
        result = plan_footsteps(self.cfg, self.params, self.value, self.executor, width=self.settings.plan_width,
                                settings=self.planner_settings, on_depth=on_depth, fallback_width=self.settings.plan_fallback_width)
        plan_json = write_plan(result, self.out_dir / "nominal_plan", self.cfg, self.params, self.prov, SimSettings())
        self.nominal_plan = display_path(plan_json)
        self.nominal_plan_wall_s = result.wall_s
        self.planning_wall_s += result.wall_s
        self.moves_simulated += result.moves_simulated
        self.adopt(nominal_steps_of_result(result.best.transitions, "plan"), result.success)

    def replan(self, reason: str, estimate: np.ndarray) -> bool:
        """Beam search from a copy of the estimated state in the planner's world (module
        docstring); the plan found is followed next. False when every placement failed."""
        started = time.perf_counter()
        mdp = self.mdp
        self.place_estimate(estimate)
        omega = mdp.world.omega()
        feet, _, cg, _ = self.kin.fk_and_jacobians(omega, with_cg=True)
        root = PlanState(mdp.world.compact_state(), omega, feet, cg, self.steps_reached, 0.0)
        # How far settling the copy in the planner's world moved its feet from the estimate's.
        settled_m = float(np.linalg.norm(feet - self.kin.foot_positions(estimate), axis=1).max())
        expander = BeamExpander(mdp, self.executor)

        def score(states: list[PlanState]) -> np.ndarray:
            if not states:
                return np.zeros(0)
            return np.asarray(self.value(np.stack([mdp.features(s) for s in states])), dtype=float)

        def search(start: PlanState):
            deepest: list = []  # the best open node of the deepest beam the search kept

            def keep_deepest(depth, beam, best) -> None:
                if beam:
                    deepest[:] = [beam[0]]

            searched: list[int] = []
            for width in widths_to_search(self.settings.replan_width, self.settings.replan_fallback_width):
                searched.append(width)
                deepest.clear()
                try:
                    result = beam_search(start, expander, score, width,
                                         max_depth=self.settings.replan_horizon, gamma=self.planner_settings.gamma,
                                         on_depth=keep_deepest)
                except SearchInterrupted:
                    raise KeyboardInterrupt from None
                # Widen only a search whose beam died after its first footstep: with no child of
                # the root succeeding a wider beam has nothing more to keep (every placement of
                # the root is simulated at any width), and the expander's cache makes the moves
                # the narrow search simulated free the second time.
                if result.success or result.stop_reason != "exhausted" or not deepest:
                    break
            # A receding horizon commits to the best path it searched to its end: the search's own
            # best partial plan may be the root itself, whose V̂ can outscore every child after a few
            # moves' time costs (measured on flat after a failed move), which would leave the robot
            # standing still.
            best = result.best if result.success or not deepest else deepest[0]
            return result, nominal_steps_of_result(best.transitions, "replan"), searched

        result, steps, widths = search(root)
        failures, first_widths = result.failures, widths  # the least-failed move is the stuck foot's own
        root_failures = dict(sorted(failure_kinds(failures, depth=1).items()))
        skipped = 0
        if not steps and self.settings.stuck_partner_back_dx and failed_mostly_unsupported(root_failures):
            backed = self.partner_back_search(root, expander, search)
            if backed is not None:
                result, steps, widths, skipped = backed
        # When no placement of the foot whose turn it is works, the next feet of the crawl order
        # are tried in its place (`other_feet_when_stuck`), before a least-failed move.
        for skip in range(1, 4 if self.settings.other_feet_when_stuck else 1):
            if steps:
                break
            result, steps, widths = search(replace(root, steps=root.steps + skip))
            skipped = skip
        wall = time.perf_counter() - started
        self.planning_wall_s += wall
        self.moves_simulated += expander.moves
        self.replans[reason.split(":")[0]] += 1
        if steps:
            self.steps_reached += skipped
        else:
            steps, skipped, widths = self.least_failed(failures), 0, first_widths
        self.pending_replan = ReplanRecord(reason, wall, expander.moves, settled_m, widths, skipped, root_failures)
        self.adopt(steps, result.success)
        return bool(steps)

    def partner_back_search(self, root: PlanState, expander: BeamExpander,
                            search: Callable[[PlanState], tuple[Any, list[PlannedStep], list[int]]]):
        """`stuck_partner_back_dx`: searches from the turn of the stuck foot's partner (the other
        foot at its end), whose root placements are the partner's back-steps, the shortest
        first; (result, steps, widths, feet skipped) of the first whose path also moves the
        stuck foot, else None. Shortest first, since every cm the partner steps back it must
        climb again: taking the best path over all of them, the partner stepped 7 cm back, got
        stuck there in turn and the two rear feet took turns stepping back (the four heights
        at `mild`, seed 12, which climbed without the setting; session 28)."""
        stuck = root.next_foot
        partner = stuck ^ 1  # LEG_NAMES: lf, rf, lr, rr, so the foot beside it at the same end
        skip = (CRAWL_ORDER.index(partner) - CRAWL_ORDER.index(stuck)) % len(CRAWL_ORDER)
        start = replace(root, steps=root.steps + skip)
        across = self.mdp.settings.stride_dy
        backs = self.settings.stuck_partner_back_dx
        for k in sorted(range(len(backs)), key=lambda k: -backs[k]):
            # Indices past the grid's, one block of `across` per back-step of the setting.
            first_index = self.mdp.settings.n_actions + k * len(across)
            expander.root_placements = (start, self.mdp.placements(start, [(backs[k], dy) for dy in across], first_index))
            try:
                result, steps, widths = search(start)
            finally:
                expander.root_placements = None
            # The crawl from the partner reaches the stuck foot after (4 - skip) footsteps.
            if len(steps) >= len(CRAWL_ORDER) - skip + 1:
                steps[0] = replace(steps[0], source="replan_partner_back")
                return result, steps, widths, skip
        return None

    @staticmethod
    def least_failed(failures) -> list[PlannedStep]:
        """When every placement failed in the planner's world: the simulated one whose support
        feet slipped least, to try in the robot's world, whose safety monitor allows more slip
        (`slip_tolerance_m`) than the planner's 1 cm. From the states where this happened the
        planner's moves slipped 10-12 mm (measured on step4cm at `mild`), so the robot stood
        still for want of a plan it could have walked. Empty when none was simulated."""
        simulated = [n for n in failures if n.depth == 1 and n.transitions[-1].info["record"].outcome is not None]
        if not simulated:
            return []
        best = min(simulated, key=lambda n: n.transitions[-1].info["record"].outcome.max_support_drift)
        t = best.transitions[-1]
        return [PlannedStep(t.action, None, None, "replan_least_failed")]  # a failed move predicts nothing

    def place_estimate(self, estimate: np.ndarray) -> None:
        """Put a copy of the estimated state Ω (18,) into the planner's world, as the planner
        places its own start: the body at the estimated pose, every foot that stands (within
        `STANDING_SNAP_M` of the mapped surface) on that surface at its estimated x, y, a raised
        foot where it is, joints by inverse kinematics, then settled (`World.place_stance`).
        Placed with the estimated joints and the held targets instead (`place_posture`), the
        estimate's few mm put feet into the map's boxes or above them, settling pushed them
        about, and every placement of the replan slipped (measured on step4cm at `mild`)."""
        mdp = self.mdp
        feet = self.kin.foot_positions(estimate)
        surface = mdp.world.terrain.height(feet[:, :2]) + mdp.world.robot.foot_radius
        standing = feet[:, 2] - surface < STANDING_SNAP_M
        feet[standing, 2] = surface[standing]
        try:
            q = stance_ik(mdp.world.robot, (feet - estimate[:3]) @ rpy_matrix(*estimate[3:6]))
        except ValueError:  # a foot beyond reach or a joint limit: the estimate as it is
            q = estimate[6:]
        # The servos as loaded as the robot's: each target as far from its joint as the robot's is.
        mdp.world.place_posture(np.concatenate([estimate[:6], q]), targets=q + (self.intended - estimate[6:]))

    # -- the robot's world --------------------------------------------------------------------
    def run_move(self, step: PlannedStep) -> MoveOutcome:
        """One footstep in the noisy world: the controller on the estimate, the servo noise on
        every target; its rows join the trajectory."""
        world = self.world
        if self.settings.restart_contacts:
            world.set_compact_state(world.compact_state())
        # The next move builds on the targets the robot meant to hold, not on the last noisy
        # command, so servo noise never accumulates across moves.
        world.set_targets(self.intended)
        self.estimator.start_move([j for j in range(4) if j != step.action.foot])
        if self.settings.replay_targets and step.targets is not None and len(step.targets):
            return self.replay_move(step)
        goal = np.array(step.action.target) - np.array([0.0, 0.0, self.touchdown_depth])
        move = FootMove(world, step.action.foot, goal, self.params, self.servo_rng,
                        limits=self.limits, servo_noise_std=self.level.servo_noise_rad, observe=self.observe,
                        terrain_model=self.mdp.world.terrain)
        index = len(self.footsteps)
        guard = self.settings.touchdown_guard and self.touchdown_depth > 0.0
        while move.status is None:
            move._advance(move.policy_delta())  # within the servo speed, as in `move_foot`
            if guard and move.status is None and move.foot_touching:
                self.guard_touchdown(move, step)
            shift = self.estimator.last_shift
            if shift is not None and move.status is None:
                # The estimate moved as one rigid body: the support feet the controller holds move with it.
                move.controller.support_start = shift(move.controller.support_start)
            if self.gif is not None and move.steps % self.settings.frame_every == 0:
                self.frames.append(world.render(400, 300))
        self.intended = move.targets.copy()
        outcome = move.outcome()
        measured = np.concatenate([outcome.base_positions, outcome.body_rpy, outcome.joint_positions], axis=1)
        self.trajectory.add(outcome.targets, measured, index)
        self.sim_time += outcome.duration
        contacts = world.contacts()
        for link in contacts.non_foot_links:
            self.non_foot_touches.setdefault(link, self.sim_time)
        return outcome

    def guard_touchdown(self, move: FootMove, step: PlannedStep) -> None:
        """`touchdown_guard`: the moving foot touches the terrain; its goal rises to the surface
        found (`guarded_goal`)."""
        goal = guarded_goal(move.goal, move.fk[0][move.foot], step.action.target, self.touchdown_depth)
        if goal is not move.goal:
            move.goal = move.controller.goal = goal

    def replay_move(self, step: PlannedStep) -> MoveOutcome:
        """One footstep made by sending the planner's servo targets (`replay_targets`), each
        with the servo noise, the estimate fed one reading per control step as in a controlled
        move. It ends early as a controlled move's safety monitor would (a non-foot touch, a
        tip, a support foot slipping past `slip_tolerance_m`); otherwise it is reached, and the
        drift check after it judges where the foot went."""
        world, limits = self.world, self.limits
        foot = step.action.foot
        support = [j for j in range(4) if j != foot]
        rows = np.asarray(step.targets, dtype=float)
        n = len(rows)
        sent, base, rpy, joints = np.empty((n, 12)), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 12))
        support_start = world.foot_positions()[support]
        tip = math.radians(limits.tip_limit_deg)
        status, max_drift, done = "reached", 0.0, 0
        for k in range(n):
            command = rows[k]
            if self.level.servo_noise_rad > 0.0:
                command = command + self.servo_rng.normal(0.0, self.level.servo_noise_rad, 12)
            world.set_targets(command)
            world.control_step()
            sent[k] = world.targets
            measured = world.omega()
            base[k], rpy[k], joints[k] = measured[:3], measured[3:6], measured[6:]
            estimate = self.observe(measured)
            done = k + 1
            drift = world.foot_positions()[support] - support_start
            max_drift = max(max_drift, float(np.sqrt(np.einsum("ij,ij->i", drift, drift).max())))
            if self.gif is not None and done % self.settings.frame_every == 0:
                self.frames.append(world.render(400, 300))
            contacts = world.contacts()
            if contacts.non_foot_links:
                status = "non_foot_contact"
            elif abs(measured[3]) > tip or abs(measured[4]) > tip:
                status = "tip_over"
            elif max_drift > limits.slip_tolerance:
                status = "support_slip"
            if status != "reached":
                break
        sent, base, rpy, joints = sent[:done], base[:done], rpy[:done], joints[:done]
        self.intended = rows[done - 1].copy()
        foot_error = float(np.linalg.norm(self.kin.foot_positions(estimate)[foot] - np.array(step.action.target)))
        outcome = MoveOutcome(status, done * self.control_dt, done, foot_error, math.inf, max_drift,
                              np.full(done, np.nan), sent, base, joints, rpy)
        self.trajectory.add(sent, np.concatenate([base, rpy, joints], axis=1), len(self.footsteps))
        self.sim_time += outcome.duration
        for link in contacts.non_foot_links:  # the last control step's, as run_move records them
            self.non_foot_touches.setdefault(link, self.sim_time)
        return outcome

    def rest(self, seconds: float, why: str) -> None:
        """Hold the intended targets (with servo noise on every one sent) for `seconds`."""
        world = self.world
        n = self.rest_rows(seconds)
        sent, measured = np.empty((n, 12)), np.empty((n, 18))
        start = self.trajectory.rows
        for k in range(n):
            command = self.intended
            if self.level.servo_noise_rad > 0.0:
                command = command + self.servo_rng.normal(0.0, self.level.servo_noise_rad, 12)
            world.set_targets(command)
            world.control_step()
            sent[k], measured[k] = world.targets, world.omega()
            self.sim_time += self.control_dt
            for link in world.contacts().non_foot_links:
                self.non_foot_touches.setdefault(link, self.sim_time)
            if self.gif is not None and (start + k + 1) % self.settings.frame_every == 0:
                self.frames.append(world.render(400, 300))
        world.set_targets(self.intended)
        if n:
            self.estimator.replant(np.array([self.estimator.reading(m) for m in measured]))
        self.trajectory.add(sent, measured, -1)
        self.rests.append({"after_footstep": len(self.footsteps) - 1, "reason": why, "duration_s": n * self.control_dt,
                           "control_rows": [start, start + n]})

    def rest_rows(self, seconds: float) -> int:
        """Control steps in a rest of `seconds`."""
        return max(1, int(round(seconds / self.world.settings.control_dt)))

    def fallen(self) -> str | None:
        """The fall kind the true world shows at rest, or None while the robot stands."""
        omega = self.world.omega()
        if not np.all(np.isfinite(omega)):
            return "numerical"
        if self.world.contacts().non_foot_links or self.non_foot_touches:
            return "non_foot_contact"
        if max(abs(omega[3]), abs(omega[4])) > math.radians(self.limits.tip_limit_deg):
            return "tip_over"
        return None

    def verdict(self) -> list[str]:
        """DESIGN.md's success rule on the true world now (`success.climb_failures`)."""
        omega = self.world.omega()
        feet = self.kin.foot_positions(omega)
        cg = self.kin.center_of_gravity(omega)
        return climb_failures(feet, cg, omega[3:6], self.world.standing_feet(), self.non_foot_touches, self.cfg.goal_x)

    def estimate_now(self) -> np.ndarray:
        return self.observe(self.world.omega())

    def drift(self, step: PlannedStep, estimate: np.ndarray) -> float | None:
        """m, how far the estimated state is from the plan's prediction after `step`: the worst
        foot, or the body when the plan does not know its feet; None without a prediction."""
        if step.base_pos is None:
            return None
        if step.feet is None:
            return float(np.linalg.norm(estimate[:3] - step.base_pos))
        return float(np.linalg.norm(self.kin.foot_positions(estimate) - step.feet, axis=1).max())

    # -- the record ---------------------------------------------------------------------------
    def record_footstep(self, step: PlannedStep, outcome: MoveOutcome, rows: tuple[int, int], estimate: np.ndarray,
                        drift: float | None) -> None:
        replan, self.pending_replan = self.pending_replan, None
        true = self.world.omega()
        true_foot = self.kin.foot_positions(true)[step.action.foot]
        self.footsteps.append({
            "foot": LEG_NAMES[step.action.foot],
            "action_index": step.action.index,
            "offset": list(step.action.offset),
            "target": list(step.action.target),
            "source": step.source,
            "replanned": replan is not None,
            "replan_reason": replan.reason if replan else None,
            "planning_wall_s": round(replan.wall_s, 3) if replan else 0.0,
            "moves_simulated": replan.moves_simulated if replan else 0,
            "replan_root_settled_m": replan.root_settled_m if replan else None,
            "replan_widths": list(replan.widths) if replan else None,
            "replan_feet_skipped": replan.feet_skipped if replan else None,
            "replan_root_failures": replan.root_failures if replan else None,
            "status": outcome.status,
            "duration_s": outcome.duration,
            "final_foot_error_m": float(np.linalg.norm(true_foot - np.array(step.action.target))),
            "estimated_foot_error_m": outcome.final_foot_error,
            "max_support_drift_m": outcome.max_support_drift,
            "min_face_distance_m": _plain_float(outcome.min_face_distance),
            "drift_from_plan_m": drift,
            "control_rows": list(rows),
            "base_pos": true[:3],
            "rpy": true[3:6],
            "estimated_base_pos": estimate[:3],
            "estimated_rpy": estimate[3:6],
        })

    def payload(self) -> dict[str, Any]:
        statuses = Counter(f["status"] for f in self.footsteps)
        return {
            "obstacle": {"name": self.cfg.name, "path": display_path(self.cfg.path), "sha256": self.cfg.sha256},
            "noise": {"level": self.level.name, "path": display_path(self.level.path) if self.level.path else None,
                      "seed": self.noise.seed, "draws": self.noise.to_dict()},
            "nominal_plan": self.nominal_plan,
            "stance_limit_m": self.stance_limit_m,
            "robot_terrain": {"boxes": [b.to_dict() for b in self.robot_terrain.boxes]},
            "map_corrections": [] if self.touched is None else self.touched.corrections,
            "success": self.outcome["success"],
            "failure_kind": self.outcome["failure_kind"],
            "reasons": self.outcome["reasons"],
            "footsteps": self.footsteps,
            "rests": self.rests,
            "totals": {
                "footsteps": len(self.footsteps),
                "footsteps_reached": statuses.get("reached", 0),
                "move_outcomes": dict(sorted(statuses.items())),
                "replans": sum(self.replans.values()),
                "replans_by_reason": dict(sorted(self.replans.items())),
                "sim_time_s": round(self.sim_time, 6),
                "planning_wall_s": round(self.planning_wall_s, 2),
                "nominal_plan_wall_s": round(self.nominal_plan_wall_s, 2),
                "moves_simulated": self.moves_simulated,
                "wall_s": round(time.perf_counter() - self._started, 2),
                "stop_reason": self.stop_reason,
                "non_foot_touches": dict(sorted(self.non_foot_touches.items())),
            },
            "settings": asdict(self.settings),
            "planner_settings": asdict(self.planner_settings),
            "params": self.params.to_record(),
            "trajectory": "trajectory.npz",
        }

    def trajectory_arrays(self) -> dict[str, np.ndarray]:
        """DESIGN.md's trajectory.npz from the noisy world, with every world setting it differs by."""
        world, s, root = self.world, self.world.settings, self.start
        boxes = self.robot_terrain.boxes
        return {
            **start_arrays(root),
            **self.trajectory.arrays(),
            **world_setting_arrays(s, world.friction["links"], self.robot_terrain.friction),
            # what the noisy world draws per servo, foot and link, beside the nominal values above
            "servo_forces": np.array(world.servo_forces),
            "foot_frictions": world.foot_frictions,
            "friction_anchor": np.int64(1),
            "solver_iterations": np.int64(s.solver_iterations),
            "gravity": np.float64(s.gravity),
            "link_masses": world.link_masses,
            "link_mass_scales": np.array(self.noise.link_mass_scales),
            "box_centers": np.array([b.center for b in boxes]).reshape(-1, 3),
            "box_sizes": np.array([b.size for b in boxes]).reshape(-1, 3),
            "box_yaw_deg": np.array([b.yaw_deg for b in boxes], dtype=float),
        }

    def save(self) -> Path:
        """The trajectory, the summary, then execution.json last (each atomic)."""
        self.out_dir.mkdir(parents=True, exist_ok=True)
        trajectory = atomic_save_npz(self.out_dir / "trajectory.npz", **self.trajectory_arrays())
        payload = self.payload()
        payload["trajectory_sha256"] = sha256_file(trajectory)
        atomic_write_text(self.out_dir / "summary.md", summary_markdown(payload))
        return write_artifact(self.out_dir / "execution.json", EXECUTION_KIND, payload, self.prov)

    # -- the loop -----------------------------------------------------------------------------
    def finish(self, success: bool, failure_kind: str | None, reasons: list[str], stop_reason: str) -> None:
        self.outcome = {"success": success, "failure_kind": failure_kind, "reasons": reasons}
        self.stop_reason = stop_reason

    def judge_at_rest(self, otherwise: str | None) -> list[str]:
        """Rest on the last targets (`rest_s`), then judge DESIGN.md's rule as at the end of a
        plan: a fall, or a climb, ends the run. Otherwise the run ends with `otherwise` as its
        failure kind and stop reason (None: it goes on). Returns the rule's reasons. Out of
        moves (`max_moves`, checked after every footstep) the robot is judged so too: a last
        footstep that carried it over the goal line is a climb (two runs of the robustness
        suite at `hard` had stopped with every part of the rule met, judged failed)."""
        self.rest(self.settings.rest_s, "final")
        fall = self.fallen()
        reasons = self.verdict()
        if fall is not None:
            self.finish(False, f"fall:{fall}", reasons, "fall")
        elif not reasons:
            self.finish(True, None, [], "climbed")
        elif otherwise is not None:
            self.finish(False, otherwise, reasons, otherwise)
        return reasons

    def out_of_moves(self) -> str | None:
        """Why the run ends after the footstep just recorded, short of a fall or a climb:
        `max_moves`, `no_progress` (`ExecuteSettings.progress_window`, judged on the estimated
        body, which is all the robot knows), or None to go on."""
        settings = self.settings
        if len(self.footsteps) >= settings.max_moves:
            return "max_moves"
        if settings.progress_window is not None:
            xs = [float(step["estimated_base_pos"][0]) for step in self.footsteps]
            if made_no_progress(xs, int(settings.progress_window), settings.progress_min_m):
                return "no_progress"
        return None

    def run(self, on_footstep: Callable[[ClosedLoopRun], None] | None = None) -> None:
        """Follow, check and replan until a climb, a fall, `max_moves` or `no_progress` (module
        docstring)."""
        settings = self.settings
        while True:
            if not self.queue:
                if self.queue_reaches_goal:
                    reasons = self.judge_at_rest(None)
                    if self.stop_reason != "running":
                        return
                    reason = "goal_not_reached: " + "; ".join(reasons)
                else:
                    reason = "plan_exhausted"
                if not self.replan(reason, self.estimate_now()):
                    self.finish(False, "stuck", ["every placement of the replan failed in the planner's world"], "stuck")
                    return
            step = self.queue.pop(0)
            start = self.trajectory.rows
            outcome = self.run_move(step)
            rows = (start, self.trajectory.rows)
            if outcome.status in FALL_KINDS:
                self.record_footstep(step, outcome, rows, self.estimate_now(), None)
                self.finish(False, f"fall:{outcome.status}", [f"the move of {LEG_NAMES[step.action.foot]} ended in "
                                                               f"{outcome.status}"], "fall")
                return
            if not outcome.reached:
                self.record_footstep(step, outcome, rows, self.estimate_now(), None)
                self.rest(settings.recovery_rest_s, f"after a failed move ({outcome.status})")
                estimate = self.estimate_now()
                fall = self.fallen()
                if fall is not None:
                    self.finish(False, f"fall:{fall}", [f"fell ({fall}) after a failed move ({outcome.status})"], "fall")
                    return
                self.queue, self.queue_reaches_goal = [], False
                if on_footstep is not None:
                    on_footstep(self)
                if (stop := self.out_of_moves()) is not None:
                    self.judge_at_rest(stop)
                    return
                if not self.replan(f"move_failed: {outcome.status}", estimate):
                    self.finish(False, "stuck", ["every placement of the replan failed in the planner's world"], "stuck")
                    return
                continue
            self.steps_reached += 1
            estimate = self.estimate_now()
            drift = self.drift(step, estimate)
            self.record_footstep(step, outcome, rows, estimate, drift)
            self.touch(step, estimate)
            if on_footstep is not None:
                on_footstep(self)
            if (stop := self.out_of_moves()) is not None:
                self.judge_at_rest(stop)
                return
            if self.queue and drift is not None and drift > settings.drift_tolerance_m:
                if not self.replan(f"drift: {drift * 1e3:.1f} mm", estimate):
                    self.finish(False, "stuck", ["every placement of the replan failed in the planner's world"], "stuck")
                    return


def execute(
    terrain: TerrainConfig,
    params: ControllerParams,
    value: Callable[[np.ndarray], np.ndarray],
    level: NoiseLevel,
    seed: int,
    out_dir: Path,
    prov: dict[str, Any],
    planner_settings: PlannerSettings = PlannerSettings(),
    settings: ExecuteSettings = ExecuteSettings(),
    executor: Executor | None = None,
    plan: LoadedPlan | None = None,
    gif: Path | None = None,
    on_footstep: Callable[[ClosedLoopRun], None] | None = None,
    on_depth=None,
) -> ExecutionResult:
    """Climb `terrain` closed-loop in the noisy world of `level` and `seed` (module docstring).

    Args:
        terrain: the planner's terrain file (the robot's world is `perturbed_terrain` of it).
        params, value: the low-level controller and V̂ (feature rows -> values) the planner uses.
        plan: a nominal plan to follow (from `load_plan`, checked against `terrain` by the
            caller), else one is planned first with `settings.plan_width`.
        out_dir: where execution.json, trajectory.npz and summary.md go, rewritten after every
            footstep; `prov` their provenance block.
        on_footstep(run): after each footstep is recorded (progress; tests interrupt here).
        on_depth: the nominal plan's progress callback (`plan_footsteps`).

    Returns an `ExecutionResult`; a fall is a result, never an exception. Raises
    `ExecutionInterrupted` on Ctrl-C once the run has begun, after writing the record so far."""
    run = ClosedLoopRun(terrain, params, value, level, seed, planner_settings, settings, executor or SerialExecutor(),
                        out_dir, prov, gif)
    try:
        run.save()
        try:
            if plan is None:
                run.plan_nominal(on_depth)
            else:
                run.nominal_plan = display_path(plan.plan_json)
                run.adopt(nominal_steps_of_plan(plan), plan.planned_success)
            run.save()
            run.run(lambda r: (r.save(), on_footstep(r) if on_footstep is not None else None))
        except KeyboardInterrupt:
            run.finish(False, "interrupted", ["interrupted before the climb ended"], "interrupted")
            path = run.save()
            raise ExecutionInterrupted(f"kept the record of {len(run.footsteps)} footsteps in {path}") from None
        path = run.save()
        if gif is not None and run.frames:
            save_gif(run.frames, gif, fps=1.0 / (settings.frame_every * run.control_dt))
    finally:
        run.close()
    return ExecutionResult(run.outcome["success"], run.outcome["failure_kind"], run.outcome["reasons"], run.payload(),
                           path.parent, time.perf_counter() - run._started)


def summary_markdown(payload: dict[str, Any]) -> str:
    """A person's view of an execution record."""
    t = payload["totals"]
    verdict = "**climbed**" if payload["success"] else f"**did not climb** ({payload['failure_kind'] or t['stop_reason']})"
    lines = [
        f"# Closed-loop execution: {payload['obstacle']['name']}, noise {payload['noise']['level']}, seed "
        f"{payload['noise']['seed']}",
        "",
        f"- {verdict}" + "".join(f"\n  - {r}" for r in payload["reasons"]),
        f"- footsteps: {t['footsteps']} ({t['footsteps_reached']} reached), replans {t['replans']} "
        f"{t['replans_by_reason']}, simulated {t['sim_time_s']:.1f} s",
        f"- wall {t['wall_s']:.1f} s, of which planning {t['planning_wall_s']:.1f} s (nominal plan "
        f"{t['nominal_plan_wall_s']:.1f} s), {t['moves_simulated']} moves simulated by the planner",
        "",
        "| # | foot | source | target x, y, z (m) | status | time (s) | foot error (mm) | drift (mm) | replanned |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for k, f in enumerate(payload["footsteps"]):
        x, y, z = f["target"]
        drift = "" if f["drift_from_plan_m"] is None else f"{f['drift_from_plan_m'] * 1e3:.1f}"
        why = "" if not f["replanned"] else f"{f['replan_reason']} ({f['planning_wall_s']:.1f} s)"
        lines.append(f"| {k} | {f['foot']} | {f['source']} | {x:.3f}, {y:.3f}, {z:.3f} | {f['status']} | "
                     f"{f['duration_s']:.2f} | {f['final_foot_error_m'] * 1e3:.1f} | {drift} | {why} |")
    return "\n".join(lines) + "\n"


def default_execution_dir(obstacle: Path, level: str, seed: int) -> Path:
    return Path("runs") / f"execute-{obstacle.stem}-{level}-seed{seed}"


def run_execute(
    obstacle: str,
    noise: str,
    seed: int,
    params_path: Path,
    value_path: Path,
    command: str,
    executor: Executor,
    out: Path | None = None,
    gif: Path | None = None,
    plan_json: Path | None = None,
    settings: ExecuteSettings = ExecuteSettings(),
    on_depth=None,
    on_footstep: Callable[[ClosedLoopRun], None] | None = None,
    clearance: float | None = None,
    edge_clearance: float | None = None,
    perturbed_worlds: int | None = None,
    perturbed_noise: str | None = None,
    slip_tolerance: float | None = None,
) -> ExecutionResult:
    """`quadclimb execute`: read and check every input (ConfigError / ArtifactError, one line,
    before anything is simulated), then `execute`. `plan_json` must be a plan of `obstacle`'s
    terrain file (its sha256 is checked); the replans search with that plan's own planner
    settings (`plan_settings`), else with those of `quadclimb plan` with `clearance`,
    `edge_clearance`, `perturbed_worlds`, `perturbed_noise` and `slip_tolerance` (`commands.planner_settings`)
    and the value's own gamma, with `settings.replan_perturbed_worlds` perturbed worlds."""
    if seed < 0:
        raise ConfigError("<command line>", "--seed", f"a non-negative integer, got {seed}")
    path = resolve_obstacle(obstacle)
    terrain = load_terrain(path)
    level = load_noise_level(noise)
    params = load_params(params_path)
    fit = load_value(value_path, FEATURE_NAMES)
    plan = None
    if plan_json is None:
        planner = command_planner_settings(gamma=fit.gamma, clearance=clearance, edge_clearance=edge_clearance,
                                           perturbed_worlds=perturbed_worlds, perturbed_noise=perturbed_noise,
                                           slip_tolerance=slip_tolerance)
    else:
        for option, given in (("--clearance", clearance), ("--edge-clearance", edge_clearance),
                              ("--perturbed-worlds", perturbed_worlds), ("--perturbed-noise", perturbed_noise),
                              ("--slip-tolerance", slip_tolerance)):
            if given is not None:
                raise ConfigError("<command line>", option, "no value with --plan (replans search with the plan's own settings)")
        plan = load_plan(plan_json)
        check_terrain(plan, path)
        planner = plan_settings(plan, fit.gamma)
    configs: dict[str, Any] = {"obstacle": path, "params": params_path, "value": value_path}
    if level.path is not None:
        configs["noise"] = level.path
    if plan_json is not None:
        configs["plan"] = plan_json
    prov = provenance(command=command, seed=seed, configs=configs, workers=executor.workers)
    out_dir = out or default_execution_dir(path, level.name, seed)
    return execute(terrain, params, fit.value, level, seed, out_dir, prov, planner, settings, executor, plan, gif,
                   on_footstep, on_depth)


def replan_planner_settings(planner_settings: PlannerSettings, settings: ExecuteSettings) -> PlannerSettings:
    """What a replan searches with: the plan's planner settings with the loop's own perturbed
    worlds, slip tolerance and rise clearance where `settings` gives them
    (`replan_perturbed_worlds`, `replan_slip_tolerance_m`, `replan_rise_clearance_m`; None keeps
    the plan's)."""
    if settings.replan_perturbed_worlds is not None:
        planner_settings = replace(planner_settings, perturbed_worlds=int(settings.replan_perturbed_worlds))
    if settings.replan_slip_tolerance_m is not None:
        planner_settings = replace(planner_settings, slip_tolerance_m=float(settings.replan_slip_tolerance_m))
    if settings.replan_rise_clearance_m is not None and planner_settings.lookahead is not None:
        planner_settings = replace(planner_settings, lookahead=replace(planner_settings.lookahead,
                                                                       rise_clearance=float(settings.replan_rise_clearance_m)))
    return planner_settings


def plan_settings(plan: LoadedPlan, gamma: float) -> PlannerSettings:
    """The planner settings a plan was made with (its file's `settings`), searched with `gamma`
    (the value's own): what a replan of a run following it searches with, so that a robust
    plan's margins (`clearance_m`, the edge screen) hold in its replans too."""
    return replace(PlannerSettings.from_dict(plan.document["settings"]), gamma=gamma)
