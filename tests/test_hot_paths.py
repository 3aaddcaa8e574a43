"""The per-control-step fast paths give the same bits as the general code they stand in for (the
committed plans are re-simulated bit for bit, so "close" is not enough), and their reuse of work
arrays and cached floats never leaks into results."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.kinematics import get_kinematics, stance_ik, support_margin_grad, support_margin_grad_of_points
from quadclimb.lowlevel.controller import FootController
from quadclimb.lowlevel.params import DEFAULT_INITIAL as P
from quadclimb.lowlevel.potentials import (
    constraint_gradient,
    constraint_potential,
    goal_potential,
    goal_potential_floats,
    obstacle_geometry,
    orientation_gradient_floats,
    orientation_potential,
    surface_potential,
    surface_potential_floats,
)
from quadclimb.lowlevel.vortex import vortex_field, vortex_field_xz
from quadclimb.robot import load_robot, nominal_stance
from quadclimb.terrain import Box, Terrain

ROBOT = load_robot()
KIN = get_kinematics(ROBOT)


def random_state(rng: np.random.Generator) -> np.ndarray:
    return np.concatenate(
        [rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.3, 0.3, 3), rng.uniform(ROBOT.lower, ROBOT.upper)]
    )


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a, b) and np.array_equal(np.signbit(a), np.signbit(b))


def test_unyawed_single_point_queries_equal_the_rotated_algebra() -> None:
    boxes = [Box("a", (0.2, 0.0, 0.02), (0.2, 0.3, 0.04)), Box("b", (0.0, -0.1, 0.05), (0.1, 0.1, 0.1))]
    fast = Terrain(boxes)
    general = Terrain(boxes)
    general._axis_aligned = False  # the rotation products, as for yawed boxes
    rng = np.random.default_rng(0)
    for _ in range(500):
        p = rng.uniform([-0.2, -0.3, -0.02], [0.4, 0.3, 0.15])
        p[rng.integers(3)] = rng.choice([0.0, -0.0, 0.1, -0.05])  # on faces, centre lines, zero
        assert same_bits(fast.nearest_points_single(p), general.nearest_points_single(p))
        assert same_bits(fast.distances_single(p), general.distances_single(p))
        for x, y in zip(fast.nearest_points_and_distances_single(p), general.nearest_points_and_distances_single(p)):
            assert same_bits(x, y)


def test_fk_results_are_fresh_arrays_not_the_work_arrays() -> None:
    rng = np.random.default_rng(1)
    first = KIN.fk_and_jacobians(random_state(rng), with_cg=True)
    kept = [a.copy() for a in first]
    KIN.fk_and_jacobians(random_state(rng), with_cg=True)
    KIN.link_com_positions(random_state(rng))
    KIN.center_of_gravity(random_state(rng))
    for a, b in zip(first, kept):
        assert same_bits(a, b)


def test_support_margin_grad_of_points_is_support_margin_grad() -> None:
    rng = np.random.default_rng(2)
    for _ in range(200):
        feet, cg = rng.normal(size=(3, 3)), rng.normal(size=3)
        xi, dfeet, dcg = support_margin_grad(feet[:, :2], cg[:2])
        xi2, dfeet2, dcg2 = support_margin_grad_of_points(*feet.tolist(), *cg[:2].tolist())
        assert xi == xi2 and same_bits(dfeet.reshape(6), dfeet2) and same_bits(dcg, dcg2)


def test_float_potentials_are_the_array_potentials() -> None:
    terrain = Terrain(load_terrain(resolve_obstacle("irregular_6_3")).boxes)
    rng = np.random.default_rng(3)
    radius = ROBOT.foot_radius
    for _ in range(200):
        u, ug = rng.uniform([-0.1, -0.1, 0.0], [0.5, 0.1, 0.1]), rng.uniform([-0.1, -0.1, 0.0], [0.5, 0.1, 0.1])
        nearest = terrain.nearest_points_single(u)
        geometry = obstacle_geometry(u, nearest, radius)
        assert same_bits(goal_potential(u, ug, P)[1], np.array(goal_potential_floats(u.tolist(), ug.tolist(), P)[1]))
        surface = surface_potential(u, ug, nearest, radius, P)[1]
        assert same_bits(surface, np.array(surface_potential_floats(u.tolist(), ug.tolist(), geometry, P)[1]))
        xz = vortex_field_xz(u.tolist(), ug.tolist(), geometry, P)
        expected = np.zeros(3) if xz is None else np.array((xz[0], 0.0, xz[1]))
        assert same_bits(vortex_field(u, ug, nearest, radius, P), expected)
        rpy = rng.uniform(-0.3, 0.3, 3)
        assert same_bits(orientation_potential(rpy, P)[1], np.array(orientation_gradient_floats(*rpy.tolist(), P)))
        feet, feet0 = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
        assert same_bits(constraint_potential(feet, feet0, P)[1].reshape(9), constraint_gradient(feet, feet0, P))


def test_a_copied_controller_with_a_new_goal_steers_to_that_goal() -> None:
    # FootMove.fork copies the controller and replaces its goal: the cached goal floats follow.
    terrain = Terrain(load_terrain(resolve_obstacle("step4cm")).boxes)
    stance = nominal_stance(ROBOT)  # CG well inside the support triangle, so the goal terms are on
    omega = np.concatenate([[0.0, 0.0, stance.body_height, 0.0, 0.0, 0.0], stance_ik(ROBOT, stance.feet_body)])
    fk = KIN.fk_and_jacobians(omega, with_cg=True)
    goal, other = fk[0][0] + [0.05, 0.0, 0.01], fk[0][0] + [0.03, 0.01, 0.02]
    params = dataclasses.replace(P, tau1=0, tau2=0, lambda1=0.0)  # no centering phase
    original = FootController(KIN, terrain, params, 0, goal, fk[0])
    forked = copy.copy(original)
    forked.phases = copy.copy(original.phases)
    forked.goal = other
    fresh = FootController(KIN, terrain, params, 0, other, fk[0])
    assert same_bits(forked.direction(omega, fk)[0], fresh.direction(omega, fk)[0])
    assert fresh.last_terms.goal
    assert not np.array_equal(original.direction(omega, fk)[0], fresh.direction(omega, fk)[0])


def test_vortex_strength_is_scipy_expit() -> None:
    from scipy.special import expit

    from quadclimb.lowlevel.vortex import _expit

    rng = np.random.default_rng(5)
    a = np.concatenate([np.linspace(-800.0, 60.0, 200001), rng.uniform(-50.0, 50.0, 200000), [0.0, -0.0, 745.0, -745.0]])
    assert same_bits(expit(a), np.array([_expit(v) for v in a.tolist()]))


def test_a_pickled_or_copied_kinematics_still_computes_the_same_bits() -> None:
    import pickle

    rng = np.random.default_rng(6)
    omega = random_state(rng)
    expected = KIN.fk_and_jacobians(omega, with_cg=True)
    for other in (pickle.loads(pickle.dumps(KIN)), copy.deepcopy(KIN)):
        other.fk_and_jacobians(random_state(rng), with_cg=True)  # its work arrays are its own
        for a, b in zip(other.fk_and_jacobians(omega, with_cg=True), expected):
            assert same_bits(a, b)
