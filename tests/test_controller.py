"""The single-foot controller in the simulator: what a move does, and that it is repeatable."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.kinematics import get_kinematics, support_jacobian
from quadclimb.lowlevel.controller import FootController
from quadclimb.lowlevel.move import MoveLimits, vertical_face_distance
from quadclimb.lowlevel.params import DEFAULT_INITIAL, ControllerParams
from quadclimb.lowlevel.rollout import WorldPool, run_task_move
from quadclimb.lowlevel.tasks import FootTask
from quadclimb.scenarios import make_scenarios
from quadclimb.sim import World
from quadclimb.terrain import Terrain

NOISE_FREE = make_scenarios(0, 1)[0]


def task(obstacle: str, foot: int, goal: tuple[float, float], body_x: float = 0.0) -> FootTask:
    return FootTask(
        name=f"test_{obstacle}_{foot}",
        obstacle=resolve_obstacle(obstacle),
        foot=foot,
        body_xy=(body_x, 0.0),
        body_yaw_deg=0.0,
        stance_offsets=np.zeros((4, 2)),
        goal_offset=goal,
    )


@pytest.fixture(scope="module")
def pool():
    p = WorldPool()
    yield p
    p.close()


def test_flat_move_keeps_support_feet_within_3mm(pool):
    world = pool.start(task("flat", 0, (0.03, 0.0)), NOISE_FREE)
    start = world.foot_positions()
    outcome = run_task_move(pool, task("flat", 0, (0.03, 0.0)), DEFAULT_INITIAL, NOISE_FREE)
    assert outcome.reached, outcome.status
    assert outcome.final_foot_error < MoveLimits().goal_tolerance
    end = world.foot_positions()
    # PyBullet's own foot positions, not our kinematics: the support feet really stayed put.
    assert np.max(np.linalg.norm(end[1:] - start[1:], axis=1)) < 0.003
    assert outcome.max_support_drift < 0.003
    assert end[0, 0] - start[0, 0] == pytest.approx(0.03, abs=0.004)


def test_front_foot_steps_onto_4cm_box_without_touching_its_face(pool):
    # LF starts 3 cm before the face (x = 0.10) and lands 3 cm past it, on top.
    t = task("step4cm", 0, (0.06, 0.0), body_x=-0.005)
    seen = {"non_foot": set(), "foot_on_face": False, "steps": 0, "lf_on_box": 0}
    face_x = 0.10

    def watch(world):
        seen["steps"] += 1
        contacts = world.contacts()
        seen["non_foot"].update(contacts.non_foot_links)
        lf = world.foot_positions()[0]
        if 1 in contacts.foot_obstacles[0]:
            seen["lf_on_box"] += 1
            # touching the vertical face = in contact with the box while below its top
            if lf[2] < 0.04 + world.robot.foot_radius - 1e-3:
                seen["foot_on_face"] = True

    outcome = run_task_move(pool, t, DEFAULT_INITIAL, NOISE_FREE, on_control_step=watch)
    assert outcome.reached, outcome.status
    world = pool.world(t.obstacle)
    lf = world.foot_positions()[0]
    assert lf[0] > face_x + world.robot.foot_radius and lf[2] == pytest.approx(0.04 + world.robot.foot_radius, abs=0.002)
    # The watch ran every control step and its contact test does see LF on the box (on top, at
    # the end): without these, "never touched the face" would also hold for a watch that never
    # ran or a box index that never appears.
    assert seen["steps"] == outcome.control_steps
    assert seen["lf_on_box"] > 0 and 1 in world.contacts().foot_obstacles[0]
    assert not seen["non_foot"] and not seen["foot_on_face"]
    assert 0.0 < outcome.min_face_distance < 0.05  # it did pass the face, at a clearance


def test_same_seed_same_trajectory_and_different_seed_differs(pool):
    t = task("step2_6cm", 1, (0.05, 0.0), body_x=0.0)
    noisy = make_scenarios(5, 2)[1]
    assert noisy.servo_noise_std > 0
    a = run_task_move(pool, t, DEFAULT_INITIAL, noisy)
    b = run_task_move(pool, t, DEFAULT_INITIAL, noisy)
    assert np.array_equal(a.targets, b.targets)
    assert a.reward == b.reward
    other = make_scenarios(6, 2)[1]
    c = run_task_move(pool, t, DEFAULT_INITIAL, other)
    assert not (c.targets.shape == a.targets.shape and np.array_equal(c.targets, a.targets))


def test_direction_keeps_support_feet_still_to_first_order():
    """With the constraint potential off (it acts after the projection by design), ĝ* lies in
    the nullspace of Φᵀ; during centering the moving foot is held too."""
    cfg = load_terrain(resolve_obstacle("step4cm"))
    with World(cfg) as world:
        kin = get_kinematics(world.robot)
        omega = world.omega()
        feet = kin.foot_positions(omega)
        params = dataclasses.replace(DEFAULT_INITIAL, rho12=0.0, tau1=0, tau2=0)
        goal = feet[0] + np.array([0.05, 0.0, 0.03])
        ctl = FootController(kin, Terrain.from_config(cfg), params, 0, goal, feet)
        # step the body to a state with the CG well inside the support triangle of RF, LR, RR
        g, xi = ctl.direction(omega)
        _, jac = kin.fk_and_jacobians(omega)
        # A zero direction would satisfy the nullspace bounds below trivially.
        assert np.linalg.norm(g) > 1e-2
        assert np.linalg.norm(support_jacobian(jac, [1, 2, 3]).T @ g) < 1e-9 * max(1.0, np.linalg.norm(g))

        centering = FootController(kin, Terrain.from_config(cfg), dataclasses.replace(params, tau1=5, tau2=50), 0, goal, feet)
        g, _ = centering.direction(omega)
        assert centering.last_terms.centering
        assert np.linalg.norm(g) > 1e-2  # the body still moves (over four fixed feet)
        assert np.linalg.norm(support_jacobian(jac, [0, 1, 2, 3]).T @ g) < 1e-9 * max(1.0, np.linalg.norm(g))


def test_move_failure_kinds_are_reported(pool):
    # A goal 25 cm away is beyond the leg's reach: the move cannot be reached in time or fails.
    t = task("flat", 0, (0.25, 0.0))
    outcome = run_task_move(pool, t, DEFAULT_INITIAL, NOISE_FREE, limits=MoveLimits(max_duration=1.0))
    assert outcome.status != "reached"
    assert outcome.reward.parts["failure"] < 0
    assert outcome.reward.total == pytest.approx(sum(outcome.reward.parts.values()))
    assert outcome.targets.shape == (outcome.control_steps, 12)


def test_vertical_face_distance_counts_side_faces_only():
    cfg = load_terrain(resolve_obstacle("step4cm"))
    terrain = Terrain.from_config(cfg)
    r = 0.008
    # in front of the face, 2 cm away, below the top
    assert vertical_face_distance(terrain, np.array([0.08 - r, 0.0, 0.02]), r) == pytest.approx(0.02, abs=1e-9)
    # above the top of the step: its nearest point is on the top face, not a side face
    assert vertical_face_distance(terrain, np.array([0.20, 0.0, 0.06]), r) == np.inf
    flat = Terrain.from_config(load_terrain(resolve_obstacle("flat")))
    assert vertical_face_distance(flat, np.array([0.0, 0.0, 0.01]), r) == np.inf


def test_params_with_pitch_term_reduce_body_pitch(pool):
    """DESIGN.md: the CG potential tilts the body nose-up; the named pitch option counters it."""
    t = task("step4cm", 0, (0.06, 0.0), body_x=-0.005)
    pitches = {}
    for weight in (0.0, 90.0):
        params = ControllerParams.from_vector(DEFAULT_INITIAL.to_vector(), pitch_weight=weight)
        trace = []
        run_task_move(pool, t, params, NOISE_FREE, on_control_step=lambda w: trace.append(abs(w.omega()[4])))
        pitches[weight] = max(trace)
    assert pitches[90.0] < pitches[0.0]
