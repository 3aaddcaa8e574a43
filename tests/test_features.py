"""Planner state features (quadclimb.highlevel.features) against hand-computed states.

No simulator: feet come from our kinematics or are passed in; terrains are in-memory configs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadclimb import kinematics
from quadclimb.config import terrain_config_from_dict
from quadclimb.highlevel import features as F
from quadclimb.highlevel.features import (
    FEATURE_NAMES,
    N_FEATURES,
    feature_matrix,
    feature_vector,
    features_dict,
)
from quadclimb.robot import LEG_NAMES, NOMINAL_FOOT_X, NOMINAL_FOOT_Y, load_robot, nominal_stance
from quadclimb.terrain import Terrain

ROBOT = load_robot()
KIN = kinematics.get_kinematics(ROBOT)
FLAT = Terrain([])
R_FOOT = ROBOT.foot_radius


def terrain(*boxes: dict) -> Terrain:
    """An in-memory terrain; the start pose is far away so any box is valid."""
    data = {"name": "t", "start": {"x": -2.0}, "goal": {"x": 1.0}, "boxes": list(boxes)}
    return Terrain.from_config(terrain_config_from_dict(data))


def omega(base=(0.0, 0.0, 0.075), rpy=(0.0, 0.0, 0.0), q=None) -> np.ndarray:
    if q is None:
        q = kinematics.stance_ik(ROBOT, nominal_stance(ROBOT).feet_body)
    return np.concatenate([base, rpy, q]).astype(float)


def feat(vec: np.ndarray, name: str) -> float:
    return float(vec[FEATURE_NAMES.index(name)])


def rough(vec: np.ndarray) -> np.ndarray:
    return np.array([feat(vec, f"roughness_{n}") for n in LEG_NAMES])


def curv(vec: np.ndarray) -> np.ndarray:
    return np.array([feat(vec, f"curvature_{n}") for n in LEG_NAMES])


# ---------------------------------------------------------------------------------------------
# Names and layout


def test_names_vector_and_dict_agree() -> None:
    assert len(FEATURE_NAMES) == N_FEATURES == len(set(FEATURE_NAMES)) == 28
    v = feature_vector(KIN, FLAT, 0.3, omega(), 0)
    assert v.shape == (N_FEATURES,) and np.all(np.isfinite(v))
    d = features_dict(KIN, FLAT, 0.3, omega(), 0)
    assert list(d) == list(FEATURE_NAMES)
    np.testing.assert_array_equal(list(d.values()), v)
    assert FEATURE_NAMES[0] == "cg_to_goal" and FEATURE_NAMES[-1] == "bias" and v[-1] == 1.0
    # The paper's items first, then ours (one-hot, bias).
    assert FEATURE_NAMES[-5:] == ("next_lf", "next_rf", "next_lr", "next_rr", "bias")


def test_patch_weights_normalised() -> None:
    n = round(F.ROUGHNESS_HALF_WIDTH / F.ROUGHNESS_SPACING)
    assert F.PATCH_WEIGHTS.shape == (2 * n + 1, 2 * n + 1)
    assert math.isclose(F.PATCH_WEIGHTS.sum(), 1.0, rel_tol=1e-12)
    assert F.PATCH_WEIGHTS.argmax() == F.PATCH_WEIGHTS.size // 2  # heaviest under the foot
    assert F.PATCH_OFFSETS.shape == ((2 * n + 3) ** 2, 2)
    assert np.abs(F.PATCH_OFFSETS).max() == pytest.approx(F.ROUGHNESS_HALF_WIDTH + F.ROUGHNESS_SPACING)


# ---------------------------------------------------------------------------------------------
# Geometry on flat ground


def test_flat_rectangle_by_hand() -> None:
    a, b = 0.15, 0.26  # rectangle length (x) and width (y)
    cx, cy = 0.04, -0.01
    feet = np.array(
        [[cx + a / 2, cy + b / 2, R_FOOT], [cx + a / 2, cy - b / 2, R_FOOT],
         [cx - a / 2, cy + b / 2, R_FOOT], [cx - a / 2, cy - b / 2, R_FOOT]]
    )  # fmt: skip
    om = omega(base=(cx, cy, 0.075))
    goal = 0.3
    diag = math.hypot(a, b)
    inradius = (a + b - diag) / 2.0  # right triangle: r = (leg1 + leg2 - hypotenuse) / 2
    for nf in range(4):
        v = feature_vector(KIN, FLAT, goal, om, nf, feet=feet)
        assert feat(v, "cg_to_goal") == pytest.approx(goal - KIN.center_of_gravity(om)[0], abs=1e-15)
        assert feat(v, "feet_to_goal_mean") == pytest.approx(goal - cx, abs=1e-15)
        np.testing.assert_array_equal(rough(v), 0.0)
        np.testing.assert_array_equal(curv(v), 0.0)
        assert feat(v, "foot_height_range") == 0.0
        assert feat(v, "support_area") == pytest.approx(a * b / 2, rel=1e-12)
        assert feat(v, "support_inradius") == pytest.approx(inradius, rel=1e-12)
        expect = {"lf_rf": b, "lf_lr": a, "lf_rr": diag, "rf_lr": diag, "rf_rr": a, "lr_rr": b}
        for pair, dist in expect.items():
            assert feat(v, f"dist_{pair}") == pytest.approx(dist, rel=1e-12)
        onehot = [feat(v, f"next_{n}") for n in LEG_NAMES]
        assert onehot == [1.0 if i == nf else 0.0 for i in range(4)]


def test_irregular_support_triangles_by_heron() -> None:
    feet = np.array([[0.08, 0.13, 0.0], [0.07, -0.12, 0.03], [-0.09, 0.14, 0.01], [-0.06, -0.13, 0.05]])
    for nf in range(4):
        p = [feet[i, :2] for i in range(4) if i != nf]
        la, lb, lc = (math.dist(p[0], p[1]), math.dist(p[1], p[2]), math.dist(p[2], p[0]))
        s = (la + lb + lc) / 2
        area = math.sqrt(s * (s - la) * (s - lb) * (s - lc))
        v = feature_vector(KIN, FLAT, 0.3, omega(), nf, feet=feet)
        assert feat(v, "support_area") == pytest.approx(area, rel=1e-9)
        assert feat(v, "support_inradius") == pytest.approx(area / s, rel=1e-9)
    # Heights do not enter the (xy) triangle, but do enter the 3-d pair distances and the range.
    assert feat(v, "foot_height_range") == pytest.approx(0.05)
    assert feat(v, "dist_rf_rr") == pytest.approx(math.sqrt(0.13**2 + 0.01**2 + 0.02**2))
    assert feat(v, "dist_lf_lr") == pytest.approx(math.sqrt(0.17**2 + 0.01**2 + 0.01**2))


def test_degenerate_triangle_gives_zero_inradius() -> None:
    feet = np.zeros((4, 3))
    v = feature_vector(KIN, FLAT, 0.3, omega(), 0, feet=feet)
    assert feat(v, "support_area") == 0.0 and feat(v, "support_inradius") == 0.0


def test_feet_from_kinematics_match_chosen_points() -> None:
    """Ω built by IK so the feet land at the nominal rectangle; no `feet=` passed."""
    base = np.array([0.1, 0.02, 0.075])
    om = omega(base=tuple(base))
    world = base + nominal_stance(ROBOT).feet_body
    v = feature_vector(KIN, FLAT, 0.3, om, 3)
    np.testing.assert_allclose(v, feature_vector(KIN, FLAT, 0.3, om, 3, feet=world), atol=1e-12)
    assert feat(v, "dist_lf_rf") == pytest.approx(2 * NOMINAL_FOOT_Y, abs=1e-9)
    assert feat(v, "dist_lf_lr") == pytest.approx(2 * NOMINAL_FOOT_X, abs=1e-9)
    assert feat(v, "support_area") == pytest.approx(2 * NOMINAL_FOOT_X * NOMINAL_FOOT_Y, abs=1e-9)
    assert feat(v, "feet_to_goal_mean") == pytest.approx(0.3 - base[0], abs=1e-9)
    # Shift the whole robot by dx: both goal distances drop by exactly dx, nothing else changes.
    dx = 0.05
    w = feature_vector(KIN, FLAT, 0.3, omega(base=tuple(base + [dx, 0.0, 0.0])), 3)
    assert feat(w, "cg_to_goal") == pytest.approx(feat(v, "cg_to_goal") - dx, abs=1e-12)
    assert feat(w, "feet_to_goal_mean") == pytest.approx(feat(v, "feet_to_goal_mean") - dx, abs=1e-12)
    np.testing.assert_allclose(w[2:], v[2:], atol=1e-12)


def test_cg_to_goal_is_signed_past_the_goal() -> None:
    om = omega(base=(0.2, 0.0, 0.075))
    v = feature_vector(KIN, FLAT, 0.1, om, 0)
    cg_x = KIN.center_of_gravity(om)[0]
    assert cg_x > 0.15
    assert feat(v, "cg_to_goal") == pytest.approx(0.1 - cg_x) and feat(v, "cg_to_goal") < 0.0


def test_orientation_and_max_knee() -> None:
    q = np.zeros(12)
    q[2::3] = [0.4, 1.1, 0.7, 0.2]  # knees (each leg's third joint)
    q[1], q[9] = 1.5, 2.0  # hip pitches above every knee: must not be picked up
    q[0] = 1.8  # a hip yaw, likewise
    roll, pitch, yaw = 0.1, -0.2, 0.3
    om = omega(rpy=(roll, pitch, yaw), q=q)
    feet = np.array([[0.1, 0.1, 0.0], [0.1, -0.1, 0.0], [-0.1, 0.1, 0.0], [-0.1, -0.1, 0.0]])
    v = feature_vector(KIN, FLAT, 0.3, om, 1, feet=feet)
    assert feat(v, "one_minus_cos_roll") == pytest.approx(1 - math.cos(roll), rel=1e-12)
    assert feat(v, "one_minus_cos_pitch") == pytest.approx(1 - math.cos(pitch), rel=1e-12)
    assert feat(v, "one_minus_cos_yaw") == pytest.approx(1 - math.cos(yaw), rel=1e-12)
    assert feat(v, "max_knee") == 1.1
    q[2::3] = [-0.3, -0.1, -0.2, -0.25]  # all bent up: the max is the least negative
    assert feat(feature_vector(KIN, FLAT, 0.3, omega(q=q), 1, feet=feet), "max_knee") == -0.1


# ---------------------------------------------------------------------------------------------
# Terrain patches (footnotes 6-7)

STEP_H = 0.04


def step_ahead(face_x: float, y_range=(0.0, 0.4)) -> dict:
    """A 4 cm step whose face is at x = face_x, covering y in y_range."""
    return {
        "center": [face_x + 0.2, (y_range[0] + y_range[1]) / 2, STEP_H / 2],
        "size": [0.4, y_range[1] - y_range[0], STEP_H],
    }


def square_feet(lf_xy, z_lf=R_FOOT) -> np.ndarray:
    """LF at lf_xy; the others on the ground far from any step (x = -0.15 or y < 0)."""
    return np.array([[*lf_xy, z_lf], [0.0, -0.1, R_FOOT], [-0.15, 0.1, R_FOOT], [-0.15, -0.1, R_FOOT]])


def test_step_edge_by_hand() -> None:
    """Face at x = 12.5 mm, LF foot at x = 0, 10 cm inside the step's y range: only the grid
    columns x = 10 and 15 mm see the edge (central differences reach ±5 mm), |h_x| = 0.04 / 0.01
    there, and h_xx = +0.04/d² at 10 mm (below the edge), -0.04/d² at 15 mm (on top)."""
    t = terrain(step_ahead(0.0125))
    v = feature_vector(KIN, t, 0.3, omega(), 0, feet=square_feet((0.0, 0.1)))
    d, sigma = 0.005, 0.01
    xs = np.arange(-4, 5) * d  # patch nodes along x
    w = np.exp(-(xs**2) / (2 * sigma**2))
    w /= w.sum()  # the 2-d Gaussian is separable: a column's weight is its 1-d weight
    w10, w15 = w[6], w[7]
    assert xs[6] == pytest.approx(0.010) and xs[7] == pytest.approx(0.015)
    assert feat(v, "roughness_lf") == pytest.approx((STEP_H / (2 * d)) ** 2 * (w10 + w15), rel=1e-12)
    assert feat(v, "curvature_lf") == pytest.approx(STEP_H / d**2 * (w10 - w15), rel=1e-12)
    np.testing.assert_array_equal(rough(v)[1:], 0.0)
    np.testing.assert_array_equal(curv(v)[1:], 0.0)
    # The same edge turned 90 degrees (face normal along -y, 12.5 mm to the foot's left): h_y and
    # h_yy now carry it, with the same values.
    side = {"center": [0.0, 0.0125 + 0.1, STEP_H / 2], "size": [0.4, 0.2, STEP_H]}
    feet = square_feet((0.0, 0.0))
    feet[1:, 0] = -0.3  # keep the other feet clear of the box
    u = feature_vector(KIN, terrain(side), 0.3, omega(), 0, feet=feet)
    assert feat(u, "roughness_lf") == pytest.approx(feat(v, "roughness_lf"), rel=1e-12)
    assert feat(u, "curvature_lf") == pytest.approx(feat(v, "curvature_lf"), rel=1e-12)


def test_roughness_falls_with_distance_from_edge() -> None:
    face = 0.2
    t = terrain(step_ahead(face))
    r, c = {}, {}
    for gap in (0.01, 0.018, 0.03):  # foot centre this far in front of the face, on the ground
        v = feature_vector(KIN, t, 0.3, omega(), 0, feet=square_feet((face - gap, 0.1)))
        r[gap], c[gap] = feat(v, "roughness_lf"), feat(v, "curvature_lf")
    assert r[0.01] > r[0.018] > r[0.03] == 0.0
    assert c[0.01] > 0.0 and c[0.03] == 0.0  # concave foot of the step
    # Mirror images 12.5 mm in front of the face and on top behind the rim: equally rough, the
    # curvature flips sign (concave foot, convex rim). Off-grid gap: an edge exactly on a grid
    # node counts as top (closed footprints), which breaks the mirror symmetry by one column.
    front = feature_vector(KIN, t, 0.3, omega(), 0, feet=square_feet((face - 0.0125, 0.1)))
    top = feature_vector(KIN, t, 0.3, omega(), 0, feet=square_feet((face + 0.0125, 0.1), STEP_H + R_FOOT))
    assert feat(front, "curvature_lf") > 0.0
    assert feat(top, "roughness_lf") == pytest.approx(feat(front, "roughness_lf"), rel=1e-12)
    assert feat(top, "curvature_lf") == pytest.approx(-feat(front, "curvature_lf"), rel=1e-12)
    # Well inside the top: flat again.
    v = feature_vector(KIN, t, 0.3, omega(), 0, feet=square_feet((face + 0.1, 0.1), STEP_H + R_FOOT))
    assert feat(v, "roughness_lf") == 0.0 and feat(v, "curvature_lf") == 0.0


def test_yawed_box_edges() -> None:
    box = {"center": [0.3, 0.0, 0.02], "size": [0.2, 0.2, 0.04], "yaw_deg": 30.0}
    t = terrain(box)
    on_top = square_feet((0.3, 0.0), 0.04 + R_FOOT)
    v = feature_vector(KIN, t, 0.5, omega(), 2, feet=on_top)
    assert feat(v, "roughness_lf") == 0.0 and feat(v, "curvature_lf") == 0.0
    # 1 cm outside the middle of the yawed -x face: the edge is oblique to the grid, both h_x
    # and h_y see it.
    n = np.array([-math.cos(math.radians(30)), -math.sin(math.radians(30))])  # face normal
    near = np.array([0.3, 0.0]) + n * (0.1 + 0.01)
    v = feature_vector(KIN, t, 0.5, omega(), 2, feet=square_feet(near))
    assert feat(v, "roughness_lf") > 1.0 and feat(v, "curvature_lf") > 0.0


def test_features_invariant_to_box_order() -> None:
    boxes = [
        {"name": "low", "center": [0.25, -0.2, 0.015], "size": [0.3, 0.4, 0.03]},
        {"name": "high", "center": [0.25, 0.2, 0.03], "size": [0.3, 0.4, 0.06]},
        {"name": "tilted", "center": [0.5, 0.0, 0.05], "size": [0.2, 0.3, 0.1], "yaw_deg": 20.0},
        {"name": "overlap", "center": [0.12, 0.0, 0.02], "size": [0.06, 0.2, 0.04]},
    ]
    # Feet near edges, corners and overlaps so every box shapes some patch.
    feet = np.array([[0.095, 0.005, 0.05], [0.105, -0.19, 0.04], [0.39, 0.01, 0.07], [0.41, -0.14, 0.1]])
    ref = feature_vector(KIN, terrain(*boxes), 0.6, omega(), 1, feet=feet)
    assert np.count_nonzero(rough(ref)) == 4
    rng = np.random.default_rng(0)
    for _ in range(4):
        perm = rng.permutation(len(boxes))
        v = feature_vector(KIN, terrain(*[boxes[i] for i in perm]), 0.6, omega(), 1, feet=feet)
        np.testing.assert_array_equal(v, ref)


# ---------------------------------------------------------------------------------------------
# Batch and input checks


def test_feature_matrix_rows_match_feature_vector() -> None:
    t = terrain(step_ahead(0.12, (-0.4, 0.4)))
    rng = np.random.default_rng(3)
    m = 7
    oms = np.array(
        [omega(base=(rng.uniform(-0.05, 0.1), rng.uniform(-0.02, 0.02), 0.075), rpy=rng.uniform(-0.2, 0.2, 3))
         for _ in range(m)]
    )  # fmt: skip
    nf = rng.integers(0, 4, m)
    goals = rng.uniform(0.2, 0.4, m)
    mat = feature_matrix(KIN, t, goals, oms, nf)
    assert mat.shape == (m, N_FEATURES)
    for i in range(m):
        one = feature_vector(KIN, t, goals[i], oms[i], int(nf[i]))
        np.testing.assert_allclose(mat[i], one, rtol=1e-12, atol=1e-15)
    feet = np.array([KIN.foot_positions(o) for o in oms])
    np.testing.assert_allclose(feature_matrix(KIN, t, 0.3, oms, nf, feet=feet)[:, 2:], mat[:, 2:], atol=1e-15)
    assert feature_matrix(KIN, t, 0.3, np.zeros((0, 18)), []).shape == (0, N_FEATURES)


@pytest.mark.parametrize("bad", [4, -1, True, 1.0, "lf"])
def test_bad_next_foot(bad) -> None:
    with pytest.raises(ValueError, match="next_foot"):
        feature_vector(KIN, FLAT, 0.3, omega(), bad)


def test_bad_shapes() -> None:
    with pytest.raises(ValueError, match="omega"):
        feature_vector(KIN, FLAT, 0.3, np.zeros(12), 0)
    with pytest.raises(ValueError, match="feet"):
        feature_vector(KIN, FLAT, 0.3, omega(), 0, feet=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="next_feet"):
        feature_matrix(KIN, FLAT, 0.3, np.stack([omega()] * 2), [0])
    with pytest.raises(ValueError, match="goal_x"):
        feature_matrix(KIN, FLAT, np.zeros(3), np.stack([omega()] * 2), [0, 1])
