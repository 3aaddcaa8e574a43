"""Potentials, vortex field and phase logic of the low-level controller (pure math, no physics).

Expected values are written out as arithmetic on the chosen numbers, not by calling the formula
code; gradients are checked against central finite differences.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from quadclimb.lowlevel.params import DEFAULT_INITIAL, ControllerParams
from quadclimb.lowlevel.phases import ActiveTerms, PhaseTracker, active_terms
from quadclimb.lowlevel.potentials import (
    cg_potential,
    constraint_potential,
    goal_potential,
    obstacle_geometry,
    orientation_potential,
    surface_potential,
)
from quadclimb.lowlevel.vortex import FLAT_TOL, vortex_components, vortex_field

P = DEFAULT_INITIAL


def with_(**changes) -> ControllerParams:
    return dataclasses.replace(DEFAULT_INITIAL, **changes)


# A step box spanning x in [0.13, 0.43], y in [-0.4, 0.4], z in [0, 0.04], and the ground z = 0.
BOX_LO = np.array([0.13, -0.4, 0.0])
BOX_HI = np.array([0.43, 0.4, 0.04])


def nearest_points(u: np.ndarray) -> np.ndarray:
    """Test's own geometry: nearest point on the ground (obstacle 0) and on the axis-aligned box."""
    ground = np.array([u[0], u[1], min(u[2], 0.0)])
    return np.stack([ground, np.clip(u, BOX_LO, BOX_HI)])


def central_diff(f, x: np.ndarray, h: float = 1e-7) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    grad = np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        e = np.zeros_like(x)
        e[idx] = h
        grad[idx] = (f(x + e) - f(x - e)) / (2 * h)
    return grad


# --------------------------------------------------------------------------------------------
# Goal potential


def test_goal_potential_hand_computed():
    p = with_(rho1=2.0, rho2=0.5, rho3=10.0, rho4=100.0)
    ug = np.array([0.10, 0.0, 0.03])
    u = np.array([0.12, 0.04, 0.07])  # u - ug = (0.02, 0.04, 0.04), norm 0.06
    value, grad = goal_potential(u, ug, p)
    assert value == pytest.approx(2.0 * 0.06 - 0.5 * math.exp(-10.0 * 0.06) + 100.0 * 0.04**2, rel=1e-12)
    radial = (2.0 + 10.0 * 0.5 * math.exp(-0.6)) / 0.06
    expected = [radial * 0.02, radial * 0.04 + 2 * 100.0 * 0.04, radial * 0.04]
    np.testing.assert_allclose(grad, expected, rtol=1e-12)


def test_goal_potential_at_goal_has_zero_gradient():
    ug = np.array([0.2, 0.05, 0.04])
    value, grad = goal_potential(ug.copy(), ug, P)
    assert value == pytest.approx(-P.rho2)
    assert np.all(np.isfinite(grad)) and np.all(grad == 0.0)


def test_goal_gradient_matches_finite_differences():
    rng = np.random.default_rng(1)
    for _ in range(20):
        ug = rng.uniform([0.0, -0.1, 0.0], [0.3, 0.1, 0.06])
        u = ug + rng.uniform(-0.08, 0.08, 3)
        _, grad = goal_potential(u, ug, P)
        fd = central_diff(lambda x: goal_potential(x, ug, P)[0], u)
        np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-6)


# --------------------------------------------------------------------------------------------
# Surface potential


def test_surface_potential_hand_computed():
    p = with_(rho5=0.6, rho6=150.0, rho7=100.0)
    radius = 0.01
    u = np.array([0.10, 0.0, 0.03])
    ug = np.array([0.18, 0.0, 0.04])  # u - ug = (-0.08, 0, -0.01), squared norm 0.0065
    nearest = np.array([[0.10, 0.0, 0.0], [0.13, 0.0, 0.03]])  # ground below, box face ahead
    value, grad = surface_potential(u, ug, nearest, radius, p)
    # Surface gaps: ground 0.03 - 0.01 = 0.02 (below), face 0.13 - 0.10 - 0.01 = 0.02 (ahead).
    fade = 1.0 - math.exp(-100.0 * 0.0065)
    total = 0.6 * math.exp(-150.0 * 0.02) + 0.6 * math.exp(-150.0 * 0.02)
    assert value == pytest.approx(fade * total, rel=1e-12)
    dfade = 2.0 * 100.0 * math.exp(-0.65) * np.array([-0.08, 0.0, -0.01])
    # Ground pushes up (+z), the face pushes back (-x): d(exp(-rho6 d))/du = -rho6 exp(.) n.
    dtotal = -150.0 * 0.6 * math.exp(-3.0) * np.array([0.0, 0.0, 1.0]) - 150.0 * 0.6 * math.exp(-3.0) * np.array(
        [-1.0, 0.0, 0.0]
    )
    np.testing.assert_allclose(grad, total * dfade + fade * dtotal, rtol=1e-12)


def test_surface_potential_unequal_gaps_and_far_from_goal():
    p = with_(rho5=0.6, rho6=150.0, rho7=4400.0)
    u = np.array([0.09, 0.0, 0.03])
    ug = np.array([0.30, 0.0, 0.04])  # 0.21 m away: fade = 1 - exp(-4400 * 0.0442) = 1 to 1e-80
    nearest = np.array([[0.09, 0.0, 0.0], [0.13, 0.0, 0.03]])
    value, grad = surface_potential(u, ug, nearest, 0.01, p)
    assert value == pytest.approx(0.6 * math.exp(-150 * 0.02) + 0.6 * math.exp(-150 * 0.03), rel=1e-12)
    np.testing.assert_allclose(
        grad, [150 * 0.6 * math.exp(-4.5), 0.0, -150 * 0.6 * math.exp(-3.0)], rtol=1e-12, atol=1e-300
    )


def test_surface_potential_in_contact_has_no_distance_gradient():
    # Foot resting on the ground (centre 5 mm up, radius 10 mm): gap 0, contact term constant.
    p = with_(rho7=100.0)
    u = np.array([0.0, 0.0, 0.005])
    ug = np.array([0.05, 0.0, 0.0])
    value, grad = surface_potential(u, ug, np.array([[0.0, 0.0, 0.0]]), 0.01, p)
    fade_exp = math.exp(-100.0 * (0.05**2 + 0.005**2))
    assert value == pytest.approx((1 - fade_exp) * p.rho5, rel=1e-12)
    np.testing.assert_allclose(grad, 2 * 100.0 * fade_exp * p.rho5 * (u - ug), rtol=1e-12)
    # Centre exactly on the surface point (radius 0): no division by zero.
    with np.errstate(all="raise"):
        _, grad0 = surface_potential(u, ug, u[None, :].copy(), 0.0, p)
    assert np.all(np.isfinite(grad0))


def test_signed_surface_distance_pushes_smoothly_through_lift_off():
    # A foot centre rising through the ground contact (radius 10 mm, centre from 1e-5 m inside to
    # 1e-5 m clear): the clamped gap pushes 0 then jumps to rho5 rho6 fade; the signed one changes
    # by about rho6 * 2e-5 relative (0.3 %).
    p, signed = with_(rho7=100.0), with_(rho7=100.0, surface_distance="signed")
    ug = np.array([0.05, 0.0, 0.0])

    def push_z(params, centre_z):
        u = np.array([0.0, 0.0, centre_z])
        return -surface_potential(u, ug, np.array([[0.0, 0.0, 0.0]]), 0.01, params)[1][2]  # -dU/dz

    inside, clear = 0.01 - 1e-5, 0.01 + 1e-5
    fade = 1.0 - math.exp(-100.0 * (0.05**2 + 0.01**2))
    distance_push = p.rho6 * p.rho5 * fade  # magnitude of the -d(rho5 exp(-rho6 d))/dz part
    jump_clamped = push_z(p, clear) - push_z(p, inside)
    jump_signed = push_z(signed, clear) - push_z(signed, inside)
    assert jump_clamped == pytest.approx(distance_push, rel=1e-2)
    assert abs(jump_signed) < 0.01 * distance_push
    assert push_z(signed, inside) > push_z(p, inside) + 0.9 * distance_push  # resting: already pushed up
    # Clear of the surface the two agree exactly.
    assert push_z(signed, 0.02) == push_z(p, 0.02)
    np.testing.assert_allclose(
        central_diff(lambda z: surface_potential(np.array([0.0, 0.0, z[0]]), ug, np.array([[0.0, 0.0, 0.0]]), 0.01, signed)[0],
                     np.array([inside]), h=1e-8),
        [-push_z(signed, inside)], rtol=1e-5,
    )


def test_surface_gradient_matches_finite_differences_with_moving_nearest_points():
    """The analytic gradient holds the nearest points fixed; finite differences recompute them
    as the foot moves, so this also checks that the distance gradient needs no dp/du term."""
    rng = np.random.default_rng(2)
    radius = 0.008
    ug = np.array([0.2, 0.0, 0.048])
    checked = 0
    for _ in range(200):
        u = rng.uniform([0.05, -0.05, 0.0], [0.3, 0.05, 0.09])
        gaps = np.linalg.norm(u - nearest_points(u), axis=1) - radius
        if np.any(np.abs(gaps) < 1e-4):  # stay off the contact kink
            continue
        _, grad = surface_potential(u, ug, nearest_points(u), radius, P)
        fd = central_diff(lambda x: surface_potential(x, ug, nearest_points(x), radius, P)[0], u)
        np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-7 * max(1.0, np.abs(fd).max()))
        checked += 1
    assert checked > 100


# --------------------------------------------------------------------------------------------
# CG, orientation, constraint potentials


def test_cg_potential_hand_computed():
    p = with_(rho8=0.02, rho9=100.0)
    assert cg_potential(0.01, p) == pytest.approx((math.exp(-1.0), -100.0 * math.exp(-1.0)), rel=1e-12)
    assert cg_potential(-0.01, p) == pytest.approx((math.exp(1.0), -100.0 * math.exp(1.0)), rel=1e-12)
    value, grad = cg_potential(0.03, p)  # beyond rho8: saturated at exp(-rho9 rho8), flat
    assert value == pytest.approx(math.exp(-2.0), rel=1e-12) and grad == 0.0
    # Extreme margins must not overflow.
    assert math.isfinite(cg_potential(-10.0, with_(rho9=2000.0))[0])


def test_cg_gradient_matches_finite_differences():
    rng = np.random.default_rng(3)
    for xi in rng.uniform(-0.03, 0.05, 30):
        if abs(xi - P.rho8) < 1e-5:
            continue
        fd = (cg_potential(xi + 1e-7, P)[0] - cg_potential(xi - 1e-7, P)[0]) / 2e-7
        assert cg_potential(xi, P)[1] == pytest.approx(fd, rel=1e-5, abs=1e-8)


def test_orientation_potential_hand_computed_with_and_without_pitch():
    rpy = np.array([0.1, 0.2, -0.3])
    value, grad = orientation_potential(rpy, with_(rho10=90.0, rho11=40.0))
    assert value == pytest.approx(90.0 * (1 - math.cos(0.1)) + 40.0 * (1 - math.cos(-0.3)), rel=1e-12)
    np.testing.assert_allclose(grad, [90.0 * math.sin(0.1), 0.0, 40.0 * math.sin(-0.3)], rtol=1e-12)
    value, grad = orientation_potential(rpy, with_(rho10=90.0, rho11=40.0, pitch_weight=50.0))
    assert value == pytest.approx(
        90.0 * (1 - math.cos(0.1)) + 50.0 * (1 - math.cos(0.2)) + 40.0 * (1 - math.cos(-0.3)), rel=1e-12
    )
    assert grad[1] == pytest.approx(50.0 * math.sin(0.2), rel=1e-12)


def test_constraint_potential_hand_computed():
    feet0 = np.array([[0.06, 0.14, 0.0], [-0.06, 0.14, 0.0], [-0.06, -0.14, 0.0]])
    feet = feet0.copy()
    feet[1] += [0.001, 0.0, -0.002]
    value, grad = constraint_potential(feet, feet0, with_(rho12=6000.0))
    assert value == pytest.approx(6000.0 * (0.001**2 + 0.002**2), rel=1e-9)
    expected = np.zeros((3, 3))
    expected[1] = [2 * 6000.0 * 0.001, 0.0, 2 * 6000.0 * -0.002]
    np.testing.assert_allclose(grad, expected, rtol=1e-9, atol=1e-12)


def test_orientation_and_constraint_gradients_match_finite_differences():
    rng = np.random.default_rng(4)
    p = with_(pitch_weight=35.0)
    for _ in range(10):
        rpy = rng.uniform(-0.5, 0.5, 3)
        fd = central_diff(lambda x: orientation_potential(x, p)[0], rpy)
        np.testing.assert_allclose(orientation_potential(rpy, p)[1], fd, rtol=1e-6, atol=1e-6)
        feet0 = rng.uniform(-0.2, 0.2, (3, 3))
        feet = feet0 + rng.normal(0, 0.003, (3, 3))
        fd = central_diff(lambda x: constraint_potential(x, feet0, p)[0], feet, h=1e-6)
        np.testing.assert_allclose(constraint_potential(feet, feet0, p)[1], fd, rtol=1e-5, atol=1e-6)


# --------------------------------------------------------------------------------------------
# Vortex field


def test_vortex_in_front_of_step_pushes_up_hand_computed():
    """Foot in front of the face and below the top, goal on the step ahead: the vortex is +z."""
    p = with_(rho13=30.0, rho14=100.0, rho15=0.01)
    radius = 0.01
    u = np.array([0.10, 0.0, 0.02])
    ug = np.array([0.20, 0.0, 0.04 + radius])
    v = vortex_field(u, ug, nearest_points(u), radius, p)
    # Box: p = (0.13, 0, 0.02), centre distance 0.03, surface gap 0.02; v_k = (0, 0, -0.03),
    # sign(0.10 - 0.20) = -1 -> +z. Ground: flat below the foot -> 0.
    strength = 30.0 / (1.0 + math.exp(100.0 * (0.02 - 0.01)))
    np.testing.assert_allclose(v, [0.0, 0.0, strength], rtol=1e-12, atol=1e-15)
    comps = vortex_components(u, ug, nearest_points(u), radius, p)
    np.testing.assert_allclose(comps[0], 0.0)  # the ground's vortex is always zero
    np.testing.assert_allclose(comps.sum(axis=0), v, rtol=1e-12)


def test_vortex_behind_step_moving_backwards_also_pushes_up():
    u = np.array([0.45, 0.0, 0.02])  # behind the back face x = 0.43
    ug = np.array([0.30, 0.0, 0.05])
    v = vortex_field(u, ug, nearest_points(u), 0.01, P)
    assert v[2] > 0.0 and abs(v[0]) < 1e-12 and v[1] == 0.0


def test_vortex_above_front_edge_goes_forward_and_up():
    p = with_(rho13=30.0, rho14=500.0, rho15=0.02)
    radius = 0.005
    u = np.array([0.12, 0.0, 0.05])  # p = (0.13, 0, 0.04), u - p = (-0.01, 0, 0.01)
    ug = np.array([0.25, 0.0, 0.045])
    v = vortex_field(u, ug, nearest_points(u), radius, p)
    gap = math.sqrt(0.01**2 + 0.01**2) - radius
    strength = 30.0 / (1.0 + math.exp(500.0 * (gap - 0.02)))
    np.testing.assert_allclose(v, [strength / math.sqrt(2), 0.0, strength / math.sqrt(2)], rtol=1e-12)


def test_vortex_zero_above_flat_region_with_tolerance():
    ug = np.array([0.35, 0.0, 0.045])
    u = np.array([0.20, 0.0, 0.06])  # above the box top: nearest points straight below
    np.testing.assert_array_equal(vortex_field(u, ug, nearest_points(u), 0.005, P), 0.0)
    nearest = nearest_points(u)
    nearest[1, 0] += 0.5 * FLAT_TOL  # rounding-level offset (yawed boxes): still flat
    np.testing.assert_array_equal(vortex_field(u, ug, nearest, 0.005, P), 0.0)
    nearest[1, 0] = u[0] + 1e-6  # a real offset: the box now counts as a face
    assert np.linalg.norm(vortex_field(u, ug, nearest, 0.005, P)) > 1.0


def test_vortex_zero_when_above_and_near_goal():
    ug = np.array([0.20, 0.0, 0.045])
    u = np.array([0.19, 0.0, 0.06])  # 1 cm before the goal in x, above it
    nearest = np.array([[0.19, 0.0, 0.0], [0.175, 0.0, 0.06]])  # a face 1.5 cm behind the foot
    np.testing.assert_array_equal(vortex_field(u, ug, nearest, 0.005, with_(rho16=0.02)), 0.0)
    # Outside the rho16 window, or below the goal, the same face does act.
    assert np.linalg.norm(vortex_field(u, ug, nearest, 0.005, with_(rho16=0.005))) > 1.0
    below = u - [0.0, 0.0, 0.02]
    nearest_below = nearest - [0.0, 0.0, 0.02]
    assert np.linalg.norm(vortex_field(below, ug, nearest_below, 0.005, with_(rho16=0.02))) > 1.0


def test_vortex_decays_with_distance_and_never_overflows():
    ug = np.array([0.3, 0.0, 0.045])
    mags = []
    for x in (0.12, 0.10, 0.08, 0.05, 0.0, -0.5):
        u = np.array([x, 0.0, 0.02])
        mags.append(np.linalg.norm(vortex_field(u, ug, nearest_points(u), 0.005, P)))
    assert all(a > b for a, b in zip(mags, mags[1:]))
    assert mags[-2] < 1e-6 * P.rho13 and mags[-1] < 1e-100
    # Far obstacle with the sharpest decay in the search box: exp() argument is huge.
    u = np.array([-2.0, 0.0, 0.02])
    with np.errstate(all="raise"):
        v = vortex_field(u, ug, nearest_points(u), 0.005, with_(rho14=5000.0))
    assert np.all(np.isfinite(v)) and np.linalg.norm(v) < 1e-200


def test_vortex_degenerate_inputs_are_finite():
    with np.errstate(all="raise"):
        u = np.array([0.2, 0.0, 0.02])  # inside the box: nearest point is u itself
        np.testing.assert_array_equal(vortex_field(u, np.array([0.3, 0, 0.05]), nearest_points(u), 0.005, P), 0.0)
        u = np.array([0.1, 0.0, 0.02])  # exactly at the goal's x: sign 0
        np.testing.assert_array_equal(vortex_field(u, np.array([0.1, 0, 0.05]), nearest_points(u), 0.005, P), 0.0)


def test_shared_geometry_gives_identical_results():
    rng = np.random.default_rng(6)
    ug = np.array([0.25, 0.0, 0.045])
    for _ in range(20):
        u = rng.uniform([0.0, -0.05, 0.0], [0.3, 0.05, 0.08])
        nearest = nearest_points(u)
        geo = obstacle_geometry(u, nearest, 0.006)
        assert surface_potential(u, ug, nearest, 0.006, P, geo)[0] == surface_potential(u, ug, nearest, 0.006, P)[0]
        np.testing.assert_array_equal(
            surface_potential(u, ug, nearest, 0.006, P, geo)[1], surface_potential(u, ug, nearest, 0.006, P)[1]
        )
        np.testing.assert_array_equal(vortex_field(u, ug, nearest, 0.006, P, geo), vortex_field(u, ug, nearest, 0.006, P))
        np.testing.assert_allclose(
            vortex_components(u, ug, nearest, 0.006, P, geo).sum(axis=0), vortex_field(u, ug, nearest, 0.006, P),
            rtol=1e-12, atol=1e-12,
        )


# --------------------------------------------------------------------------------------------
# Phases

PH = with_(tau1=3, tau2=6, lambda1=0.01, lambda2=0.02)


def run_phases(xis, params=PH) -> list[ActiveTerms]:
    tracker = PhaseTracker(params)
    return [tracker.update(t, xi) for t, xi in enumerate(xis)]


def test_centering_lasts_at_least_tau1():
    terms = run_phases([0.05] * 5)  # well inside from the start
    assert [t.centering for t in terms] == [True, True, True, False, False]
    for t in terms[:3]:
        assert (t.goal, t.surface, t.cg, t.vortex) == (False, False, True, False)
    assert (terms[3].goal, terms[3].surface, terms[3].cg) == (True, True, False)  # xi > lambda2


def test_centering_ends_when_margin_reaches_lambda1():
    terms = run_phases([0.0, 0.002, 0.004, 0.006, 0.009, 0.010, 0.012])
    assert [t.centering for t in terms] == [True] * 5 + [False, False]
    assert (terms[5].goal, terms[5].surface, terms[5].cg) == (True, True, True)  # lambda1 <= xi < lambda2


def test_centering_capped_at_tau2():
    terms = run_phases([0.0] * 8)
    assert [t.centering for t in terms] == [True] * 6 + [False, False]
    assert (terms[6].goal, terms[6].surface, terms[6].cg) == (False, False, True)


def test_after_centering_gates_follow_lambda1_and_lambda2():
    xis = [0.05, 0.05, 0.05, 0.05, 0.015, 0.005, 0.015, 0.025]
    terms = run_phases(xis)
    after = terms[3:]
    assert not any(t.centering for t in after)  # centering never comes back
    assert [t.goal for t in after] == [True, True, False, True, True]
    assert [t.surface for t in after] == [t.goal for t in after]
    assert [t.cg for t in after] == [False, True, True, True, False]


def test_tau2_zero_means_no_centering_and_tau1_equal_tau2():
    assert not active_terms(0, 0.0, True, with_(tau1=0, tau2=0)).centering
    terms = run_phases([0.05] * 6, with_(tau1=4, tau2=4, lambda1=0.01, lambda2=0.02))
    assert [t.centering for t in terms] == [True] * 4 + [False, False]


def test_pure_function_matches_tracker_and_tracker_checks_order():
    xis = np.random.default_rng(5).uniform(-0.01, 0.03, 12)
    centering = True
    for t, (xi, tracked) in enumerate(zip(xis, run_phases(xis))):
        pure = active_terms(t, float(xi), centering, PH)
        assert pure == tracked
        centering = pure.centering
    assert active_terms(1, 0.05, False, PH) == ActiveTerms(True, True, False, False)
    tracker = PhaseTracker(PH)
    tracker.update(0, 0.0)
    with pytest.raises(ValueError, match="increase"):
        tracker.update(0, 0.0)
