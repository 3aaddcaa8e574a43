"""The planner's kinematic screens and prediction, and the moves' early ends (issue 10): each on a
constructed case where it must fire and one where it must not."""

from __future__ import annotations

import numpy as np
import pytest

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.highlevel.lookahead import Lookahead, LookaheadSettings, stance_length
from quadclimb.highlevel.mdp import FootstepMDP, PlannerSettings
from quadclimb.kinematics import get_kinematics, support_margin
from quadclimb.lowlevel.move import EarlyEnds, FootMove, MoveLimits, move_foot
from quadclimb.lowlevel.params import DEFAULT_INITIAL
from quadclimb.robot import load_robot, nominal_stance
from quadclimb.sim import World
from quadclimb.terrain import Terrain

ROBOT = load_robot()
KIN = get_kinematics(ROBOT)
R = ROBOT.foot_radius


def standing(x: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Ω and world feet of the nominal stance on flat ground, body centre at (x, 0)."""
    stance = nominal_stance(ROBOT)
    from quadclimb.kinematics import stance_ik

    omega = np.zeros(18)
    omega[:3] = (x, 0.0, stance.body_height)
    omega[6:] = stance_ik(ROBOT, stance.feet_body)
    return omega, KIN.foot_positions(omega)


@pytest.fixture(scope="module")
def step4():
    return Lookahead(KIN, Terrain.from_config(load_terrain(resolve_obstacle("step4cm"))))


def test_unreachable_fires_beyond_the_legs_reach_only(step4):
    omega, feet = standing()
    near = feet[0] + (0.03, 0.0, 0.0)
    far = feet[0] + (0.20, 0.0, 0.0)
    assert step4.screen(omega, feet, 0, np.array([near, far])) == [None, "unreachable"]
    # the slack: a target just beyond the reach passes with slack, fails without
    tight = Lookahead(KIN, step4.terrain, LookaheadSettings(reach_slack=0.0))
    assert step4.unreachable(omega, 0, far[None]).all() and tight.unreachable(omega, 0, far[None]).all()
    assert not tight.unreachable(omega, 0, near[None]).any()


def test_unstable_support_fires_on_a_thin_support_triangle(step4):
    omega, feet = standing()
    target = feet[0] + (0.03, 0.0, 0.0)
    assert step4.screen(omega, feet, 0, target[None]) == [None]
    thin = feet.copy()
    thin[3, :2] = (feet[1, :2] + feet[2, :2]) / 2 + (0.005, 0.0)  # RR almost on the RF-LR line
    assert step4.screen(omega, thin, 0, target[None]) == ["unstable_support"]


def test_on_edge_fires_at_the_rim_of_a_step_only(step4):
    omega, feet = standing()
    rim = np.array([0.10 + 0.0003, feet[0, 1], 0.04 + R])  # face at x = 0.10
    before = np.array([0.08, feet[0, 1], R])
    on_top = np.array([0.12, feet[0, 1], 0.04 + R])
    assert list(step4.on_edge(np.array([rim, before, on_top]))) == [True, False, False]


def test_rise_clearance_keeps_the_foot_of_a_riser_apart_from_the_rim(step4):
    """With the robust plans' 30 mm both sides of the face at x = 0.10 are refused; a 15 mm rise
    clearance lets a foot stand 20 mm before the face (its foot, below) and still refuses 20 mm
    past it (on top, by the rim) and 10 mm before it; 40 mm before it passes either way."""
    y = 0.1
    before_20 = np.array([0.08, y, R])
    before_10 = np.array([0.09, y, R])
    on_top_20 = np.array([0.12, y, 0.04 + R])
    far_before = np.array([0.06, y, R])
    targets = np.array([before_20, before_10, on_top_20, far_before])
    both = Lookahead(KIN, step4.terrain, LookaheadSettings(edge_clearance=0.03))
    assert list(both.on_edge(targets)) == [True, True, True, False]
    apart = Lookahead(KIN, step4.terrain, LookaheadSettings(edge_clearance=0.03, rise_clearance=0.015))
    assert list(apart.on_edge(targets)) == [False, True, True, False]
    # A rise ring as wide as the rim ring is the one ring of None, the screen before the setting
    same = Lookahead(KIN, step4.terrain, LookaheadSettings(edge_clearance=0.03, rise_clearance=0.03))
    assert list(same.on_edge(targets)) == list(both.on_edge(targets))


def test_stance_length_is_measured_along_the_direction_of_travel():
    feet = np.array([[0.10, 0.05, 0.0], [0.12, -0.05, 0.0], [-0.10, 0.05, 0.0], [-0.08, -0.05, 0.0]])
    assert stance_length(feet) == pytest.approx(0.22)
    # Heading along +y: the stance is the feet's spread in y.
    assert stance_length(feet, np.pi / 2) == pytest.approx(0.10)


def test_long_stance_fires_only_with_a_limit_and_only_on_a_stretch():
    look = Lookahead(KIN, Terrain.from_config(load_terrain(resolve_obstacle("flat"))))
    omega, feet = standing()
    now = stance_length(feet)
    ahead = feet[0] + (0.03, 0.0, 0.0)  # the left front stretches the stance by 3 cm
    short = feet[0] + (-0.02, 0.0, 0.0)  # and here shortens it
    targets = np.array([ahead, short])
    assert look.screen(omega, feet, 0, targets) == [None, None]  # no limit: the planner's own searches
    look.max_stance_m = now + 0.02
    assert look.screen(omega, feet, 0, targets) == ["long_stance", None]
    look.max_stance_m = now + 0.04
    assert look.screen(omega, feet, 0, targets) == [None, None]
    # A stance already past the limit: a rear foot stepping up passes, a foot that keeps the
    # stance's length passes, the front foot that stretches it further does not.
    look.max_stance_m = now - 0.05
    rear_up = feet[2] + (0.03, 0.0, 0.0)
    assert look.screen(omega, feet, 2, rear_up[None]) == [None]
    assert look.screen(omega, feet, 0, feet[0][None]) == [None]
    assert look.screen(omega, feet, 0, ahead[None]) == ["long_stance"]
    # An earlier screen's kind wins (SCREEN_KINDS order).
    assert look.screen(omega, feet, 0, (feet[0] + (0.20, 0.0, 0.0))[None]) == ["unreachable"]


def test_prediction_puts_the_foot_at_its_target_and_keeps_the_others(step4):
    omega, feet = standing()
    target = feet[0] + (0.03, 0.0, 0.0)
    predicted, after, cg, duration = step4.predict(omega, feet, 0, target)
    assert np.allclose(KIN.foot_positions(predicted), after, atol=1e-9)  # IK placed all four feet
    assert np.array_equal(after[0], target) and np.array_equal(after[1:], feet[1:])
    # The CG potential shifts the CG away from the lifting foot until it is 2 cm inside the other
    # three feet; from the nominal stance it starts with less than that.
    assert support_margin(feet[1:, :2], KIN.center_of_gravity(omega)[:2]) < 0.015
    no_follow = Lookahead(KIN, step4.terrain, LookaheadSettings(body_follow=0.0), cg_margin=0.02)
    _, _, cg_shifted, _ = no_follow.predict(omega, feet, 0, target)
    # the body is shifted by the CG's shift; the legs' new pose moves the CG by a few mm more
    assert support_margin(after[1:, :2], cg_shifted[:2]) == pytest.approx(0.02, abs=0.004)
    # with the body following the feet forward, it ends ahead of that
    assert cg[0] > cg_shifted[0]
    assert duration == pytest.approx(0.03 / LookaheadSettings().predicted_foot_speed)


def test_screened_placements_are_failed_children_never_simulated():
    mdp = FootstepMDP(load_terrain(resolve_obstacle("step4cm")), DEFAULT_INITIAL)
    try:
        root = mdp.root()
        action = mdp.actions(root)[0]
        t = mdp.screened(root, action, "on_edge")
        assert t.failed and t.info["record"].status == "on_edge" and t.info["record"].outcome is None
        assert t.reward == -PlannerSettings().failure_penalty
    finally:
        mdp.close()


# ---------------------------------------------------------------------------------------------
# Early ends


@pytest.fixture(scope="module")
def flat_world():
    world = World(load_terrain(resolve_obstacle("flat")))
    world.reset_to_start()
    snap = world.snapshot()
    yield world, snap
    world.close()


def run_move(world, snap, goal_offset, limits):
    world.restore(snap)
    start = world.foot_positions()[0]
    return move_foot(world, 0, start + np.array(goal_offset), DEFAULT_INITIAL, np.random.default_rng(0), limits=limits)


def test_a_reached_move_is_the_same_with_early_ends(flat_world):
    world, snap = flat_world
    plain = run_move(world, snap, (0.04, 0.0, 0.0), MoveLimits())
    early = run_move(world, snap, (0.04, 0.0, 0.0), MoveLimits(early_ends=EarlyEnds()))
    assert plain.status == early.status == "reached"
    assert np.array_equal(plain.targets, early.targets) and np.array_equal(plain.base_positions, early.base_positions)


def test_stalled_fires_on_a_goal_in_the_air(flat_world):
    # A goal 5 cm above the foot's start: the foot gets within a mm in about 1.3 s, then hovers
    # there, never touching down, until the time limit.
    world, snap = flat_world
    limits = MoveLimits(max_duration=4.0)
    plain = run_move(world, snap, (0.0, 0.0, 0.05), limits)
    early = run_move(world, snap, (0.0, 0.0, 0.05), MoveLimits(max_duration=4.0, early_ends=EarlyEnds(stall_window_s=1.0)))
    assert plain.status == "time_limit"
    assert early.status == "stalled" and early.duration < plain.duration
    n = early.control_steps  # up to its end, the move is the one without early ends
    assert np.array_equal(early.targets, plain.targets[:n])


def started_move(world, snap, early: EarlyEnds) -> FootMove:
    world.restore(snap)
    goal = world.foot_positions()[0] + (0.04, 0.0, 0.0)
    return FootMove(world, 0, goal, DEFAULT_INITIAL, np.random.default_rng(0), limits=MoveLimits(early_ends=early))


def feed(move: FootMove, xi, tilt_deg, face, touching) -> list[str | None]:
    """Drive `_early_end` with synthetic measurements, the foot closing in 1 mm per step."""
    out = []
    for k in range(len(xi)):
        move.foot_error = 0.05 - 0.001 * k
        omega = np.zeros(18)
        omega[4] = np.radians(tilt_deg[k])
        out.append(move._early_end(k, xi[k], omega, face[k], touching[k]))
    return out


def test_unsupported_fires_after_the_margin_stays_low(flat_world):
    world, snap = flat_world
    e = EarlyEnds(unsupported_margin=-0.01, unsupported_s=0.1)  # 6 control steps at 60 Hz
    n = 10
    dips = feed(started_move(world, snap, e), [-0.02] * 5 + [0.0] + [-0.02] * 4, [0.0] * n, [np.inf] * n, [False] * n)
    assert dips == [None] * n  # never 6 steps in a row
    stays = feed(started_move(world, snap, e), [-0.02] * n, [0.0] * n, [np.inf] * n, [False] * n)
    assert stays.index("unsupported") == 5


def test_tipping_fires_on_a_tilt_heading_past_the_limit(flat_world):
    world, snap = flat_world
    e = EarlyEnds(tipping_deg=10.0, tipping_horizon_s=0.25)
    n = 4
    for rate, fires in ((0.0, False), (0.25, False), (1.0, True)):  # deg per control step (1/60 s)
        move = started_move(world, snap, e)
        move._tilt = np.radians(12.0)  # already tilted when the measurements start
        tilts = [12.0 + rate * (k + 1) for k in range(n)]
        # 0.25 deg/step is 15 deg/s: at most 13 + 3.75 < 20 within 0.25 s; 1 deg/step gets there
        assert ("tipping" in feed(move, [0.05] * n, tilts, [np.inf] * n, [False] * n)) == fires


def test_foot_on_face_fires_when_pressed_against_a_face(flat_world):
    world, snap = flat_world
    e = EarlyEnds(face_contact_s=0.1)
    n = 8
    on_top = feed(started_move(world, snap, e), [0.05] * n, [0.0] * n, [np.inf] * n, [True] * n)
    assert on_top == [None] * n  # touching, but not a face
    near_untouched = feed(started_move(world, snap, e), [0.05] * n, [0.0] * n, [0.0005] * n, [False] * n)
    assert near_untouched == [None] * n
    pressed = feed(started_move(world, snap, e), [0.05] * n, [0.0] * n, [0.0005] * n, [True] * n)
    assert pressed.index("foot_on_face") == 5


def test_stall_rule_counts_best_progress_over_the_window(flat_world):
    world, snap = flat_world
    move = started_move(world, snap, EarlyEnds(stall_window_s=0.1, stall_progress=0.002))
    outs = []
    for k in range(12):
        move.foot_error = 0.05 if k >= 3 else 0.05 + 0.001 * (3 - k)  # closes 3 mm, then stops
        outs.append(move._early_end(k, 0.05, np.zeros(18), np.inf, False))
    # best 53, 52, 51, then 50 mm from k=3; window 6 steps: at k=7 it is 2 mm better than at k=1
    # (not stalled), at k=8 only 1 mm better than at k=2
    assert outs.index("stalled") == 8
