"""Terrain geometry (quadclimb.terrain): heights, nearest points and distances.

Hand-computed values on flat, straight and yawed boxes, then random points (inside boxes too)
against two independent references: a per-point scalar loop and dense sampling of each box.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.terrain import Box, Terrain

STEP = Box("step", [0.25, 0.0, 0.02], [0.30, 0.80, 0.04])  # step4cm: x 0.10..0.40, y -0.4..0.4
DIAMOND = Box("diamond", [0.0, 0.0, 0.05], [0.2, 0.2, 0.1], 45.0)  # corners at +-0.1*sqrt(2)
S2 = 0.1 * math.sqrt(2.0)


def test_flat_ground() -> None:
    t = Terrain([])
    assert t.n_obstacles == 1 and t.box_top_heights.shape == (0,)
    p = np.array([[0.3, -0.2, 0.05], [1.0, 2.0, -0.01], [0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(t.height(p[:, :2]), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(t.nearest_points(p), [[[0.3, -0.2, 0.0], [1.0, 2.0, -0.01], [0.0, 0.0, 0.0]]])
    np.testing.assert_array_equal(t.distances(p), [[0.05, 0.0, 0.0]])  # below ground: inside
    np.testing.assert_array_equal(t.nearest_points_single(p[0]), [[0.3, -0.2, 0.0]])
    np.testing.assert_array_equal(t.distances_single(p[0]), [0.05])
    assert Terrain.from_config(load_terrain(resolve_obstacle("flat"))).n_obstacles == 1


def test_step_heights_by_hand() -> None:
    t = Terrain([STEP])
    xy = np.array([[0.0, 0.0], [0.0999, 0.1], [0.10, 0.0], [0.25, 0.39], [0.40, -0.40], [0.41, 0.0], [0.2, 0.41]])
    np.testing.assert_allclose(t.height(xy), [0.0, 0.0, 0.04, 0.04, 0.04, 0.0, 0.0])  # closed footprint
    np.testing.assert_allclose(t.box_top_heights, [0.04])
    assert t.n_obstacles == 2


def test_yawed_box_heights_by_hand() -> None:
    t = Terrain([DIAMOND])
    # Inside the diamond |x| + |y| <= 0.1*sqrt(2); the axis-aligned square's corner is outside.
    xy = np.array([[0.14, 0.0], [0.145, 0.0], [0.0, -0.14], [0.07, 0.07], [0.075, 0.075], [0.1, 0.1]])
    np.testing.assert_allclose(t.height(xy), [0.1, 0.0, 0.1, 0.1, 0.0, 0.0])
    # A 90 deg yaw swaps the footprint's extents.
    t90 = Terrain([Box("b", [0.0, 0.0, 0.01], [0.2, 0.1, 0.02], 90.0)])
    np.testing.assert_allclose(t90.height(np.array([[0.0, 0.09], [0.09, 0.0], [0.04, 0.0]])), [0.02, 0.0, 0.02])


def test_overlapping_boxes_take_the_highest_top() -> None:
    t = Terrain(
        [
            Box("low", [0.2, 0, 0.01], [0.4, 0.4, 0.02]),
            Box("high", [0.3, 0, 0.03], [0.1, 0.1, 0.06]),
            Box("floating", [0.0, 0.3, 0.10], [0.1, 0.1, 0.02]),
        ]
    )
    h = t.height(np.array([[0.1, 0.0], [0.3, 0.0], [0.0, 0.3], [0.0, -0.3]]))
    np.testing.assert_allclose(h, [0.02, 0.06, 0.11, 0.0])
    np.testing.assert_allclose(t.box_top_heights, [0.02, 0.06, 0.11])


def test_shipped_irregular_and_angled_heights() -> None:
    irr = Terrain.from_config(load_terrain(resolve_obstacle("irregular_6_3")))
    np.testing.assert_allclose(irr.height(np.array([[0.2, -0.1], [0.2, 0.1], [0.05, 0.1]])), [0.06, 0.03, 0.0])
    ang = Terrain.from_config(load_terrain(resolve_obstacle("angled_step4cm_20deg")))
    # Face through (0.10, 0) at 20 deg: at y = 0.1 it is at x = 0.10 - 0.1 tan(20 deg) = 0.0636.
    xy = np.array([[0.062, 0.1], [0.066, 0.1], [0.099, 0.0], [0.101, 0.0]])
    np.testing.assert_allclose(ang.height(xy), [0.0, 0.04, 0.0, 0.04])


def test_nearest_points_and_distances_by_hand() -> None:
    t = Terrain([STEP, DIAMOND])
    p = np.array(
        [
            [0.0, 0.5, 0.02],  # beside the diamond, before the step face
            [0.25, 0.0, 0.10],  # above the step top
            [0.05, 0.45, 0.06],  # off the step's front-left top edge corner
            [0.30, 0.0, 0.05],  # in front of the diamond's +x corner edge (and above the step)
            [0.20, 0.1, 0.01],  # inside the step
        ]
    )
    near = t.nearest_points(p)
    dist = t.distances(p)
    assert near.shape == (3, 5, 3) and dist.shape == (3, 5)
    # Ground.
    np.testing.assert_allclose(near[0], p * [1, 1, 0])
    np.testing.assert_allclose(dist[0], p[:, 2])
    # Step.
    np.testing.assert_allclose(
        near[1], [[0.10, 0.4, 0.02], [0.25, 0.0, 0.04], [0.10, 0.40, 0.04], [0.30, 0.0, 0.04], [0.20, 0.1, 0.01]],
        atol=1e-15,
    )
    np.testing.assert_allclose(dist[1], [math.hypot(0.1, 0.1), 0.06, math.sqrt(0.05**2 * 2 + 0.02**2), 0.01, 0.0])
    # Diamond: the +x corner edge is the vertical line (0.1*sqrt2, 0, z).
    np.testing.assert_allclose(near[2, 3], [S2, 0.0, 0.05], atol=1e-15)
    assert dist[2, 3] == pytest.approx(0.30 - S2, abs=1e-15)
    # (0, 0.5, 0.02) faces the diamond's +y corner at (0, 0.1*sqrt2).
    np.testing.assert_allclose(near[2, 0], [0.0, S2, 0.02], atol=1e-15)
    assert dist[2, 0] == pytest.approx(0.5 - S2, abs=1e-15)
    # Inside a box: distance 0 and the point itself.
    np.testing.assert_array_equal(near[1, 4], p[4])


# ---------------------------------------------------------------------------------------------
# Random points against independent references

RANDOM_BOXES = [
    Box("step", [0.25, 0.0, 0.02], [0.30, 0.80, 0.04]),
    Box("yaw20", [0.29, 0.07, 0.02], [0.40, 0.80, 0.04], 20.0),
    Box("yaw-35", [-0.1, -0.2, 0.03], [0.12, 0.05, 0.06], -35.0),
    Box("yaw90", [0.0, 0.3, 0.015], [0.2, 0.1, 0.03], 90.0),
    Box("floating", [-0.2, 0.2, 0.2], [0.05, 0.1, 0.02], 133.0),
]


def _reference_nearest(box: Box, p: np.ndarray) -> np.ndarray:
    """Scalar per-point reference: into the box frame, clamp each coordinate, back out."""
    c, s = math.cos(math.radians(box.yaw_deg)), math.sin(math.radians(box.yaw_deg))
    dx, dy, dz = (float(v) for v in p - box.center)
    local = (c * dx + s * dy, -s * dx + c * dy, dz)
    q = [min(max(v, -0.5 * size), 0.5 * size) for v, size in zip(local, box.size)]
    return box.center + np.array([c * q[0] - s * q[1], s * q[0] + c * q[1], q[2]])


def _random_points(rng: np.random.Generator, n: int) -> np.ndarray:
    around = rng.uniform([-0.4, -0.6, -0.05], [0.7, 0.6, 0.3], size=(n, 3))
    # A third of the points inside some box, so "0 inside" is exercised for every box.
    inside = []
    for box in RANDOM_BOXES:
        local = rng.uniform(-0.5, 0.5, size=(n // 15, 3)) * box.size * 0.999
        c, s = math.cos(math.radians(box.yaw_deg)), math.sin(math.radians(box.yaw_deg))
        rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        inside.append(local @ rot.T + box.center)
    return np.vstack([around, *inside])


def test_random_points_against_per_point_reference() -> None:
    rng = np.random.default_rng(12345)
    t = Terrain(RANDOM_BOXES)
    p = _random_points(rng, 450)
    near, dist = t.nearest_points(p), t.distances(p)
    for k, box in enumerate(RANDOM_BOXES, start=1):
        ref = np.array([_reference_nearest(box, q) for q in p])
        np.testing.assert_allclose(near[k], ref, atol=1e-14)
        np.testing.assert_allclose(dist[k], np.linalg.norm(p - ref, axis=1), atol=1e-14)
    # Ground reference.
    np.testing.assert_array_equal(near[0], np.column_stack([p[:, :2], np.minimum(p[:, 2], 0.0)]))
    np.testing.assert_array_equal(dist[0], np.maximum(p[:, 2], 0.0))
    # The points generated inside each box are at distance 0 from it and are their own nearest.
    start = 450
    for k, box in enumerate(RANDOM_BOXES, start=1):
        sl = slice(start, start + 30)
        assert np.all(dist[k, sl] < 1e-15)
        np.testing.assert_allclose(near[k, sl], p[sl], atol=1e-15)
        start += 30


def test_random_points_against_dense_sampling() -> None:
    # Every sampled point of a box is in the box, so the true distance is at most the smallest
    # sampled one; it is at least that minus half a grid-cell diagonal. Our nearest point must
    # also lie in the box. Together these pin the distance without sharing any code with it.
    rng = np.random.default_rng(99)
    t = Terrain(RANDOM_BOXES)
    p = _random_points(rng, 150)
    near, dist = t.nearest_points(p), t.distances(p)
    n_grid = 25
    u = np.linspace(-0.5, 0.5, n_grid)
    grid = np.stack(np.meshgrid(u, u, u, indexing="ij"), axis=-1).reshape(-1, 3)
    for k, box in enumerate(RANDOM_BOXES, start=1):
        c, s = math.cos(math.radians(box.yaw_deg)), math.sin(math.radians(box.yaw_deg))
        rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        samples = (grid * box.size) @ rot.T + box.center  # (M, 3) world points of the box
        d_samples = np.sqrt(((p[:, None, :] - samples[None, :, :]) ** 2).sum(-1)).min(axis=1)
        cell_half_diag = 0.5 * np.linalg.norm(box.size / (n_grid - 1))
        assert np.all(dist[k] <= d_samples + 1e-12)
        assert np.all(d_samples - dist[k] <= cell_half_diag + 1e-12)
        local = (near[k] - box.center) @ rot
        assert np.all(np.abs(local) <= 0.5 * box.size + 1e-12)
        np.testing.assert_allclose(np.linalg.norm(p - near[k], axis=1), dist[k], atol=1e-14)


def test_height_against_per_point_reference() -> None:
    rng = np.random.default_rng(3)
    t = Terrain(RANDOM_BOXES)
    xy = rng.uniform([-0.4, -0.6], [0.7, 0.6], size=(2000, 2))
    ref = np.zeros(len(xy))
    for i, q in enumerate(xy):
        for box in RANDOM_BOXES:
            local = _reference_nearest(box, np.array([q[0], q[1], box.center[2]]))
            if np.allclose(local[:2], q, rtol=0, atol=1e-15):  # clamping did not move it: covered
                ref[i] = max(ref[i], box.top)
    np.testing.assert_array_equal(t.height(xy), ref)
    assert ref.max() > 0.2 and (ref == 0).any()  # the sample hits the floating box and the ground


def test_single_point_paths_match_batched() -> None:
    rng = np.random.default_rng(5)
    t = Terrain(RANDOM_BOXES)
    p = _random_points(rng, 60)
    p_before = p.copy()
    near, dist = t.nearest_points_and_distances(p)
    np.testing.assert_array_equal(near, t.nearest_points(p))
    np.testing.assert_array_equal(dist, t.distances(p))
    for n, q in enumerate(p):
        np.testing.assert_allclose(t.nearest_points_single(q), near[:, n], atol=1e-15)
        np.testing.assert_allclose(t.distances_single(q), dist[:, n], atol=1e-15)
        pts1, d1 = t.nearest_points_and_distances_single(q)
        np.testing.assert_allclose(pts1, near[:, n], atol=1e-15)
        np.testing.assert_allclose(d1, dist[:, n], atol=1e-15)
    # The single-point calls left their arguments alone (q is a row view of p, so compare with
    # a copy taken before: comparing q with p[-1] would compare the array with itself).
    np.testing.assert_array_equal(p, p_before)


def test_shapes_and_read_only_state() -> None:
    t = Terrain(RANDOM_BOXES)
    assert t.n_obstacles == len(RANDOM_BOXES) + 1
    assert t.nearest_points(np.zeros((0, 3))).shape == (6, 0, 3)
    assert t.distances(np.zeros((7, 3))).shape == (6, 7)
    assert t.height(np.zeros((4, 2))).shape == (4,)
    with pytest.raises(ValueError):
        t.nearest_points(np.zeros(3))  # shapes are explicit: use nearest_points_single
    with pytest.raises(ValueError):
        t.height(np.zeros((4, 3)))
    for arr in (t.centers, t.half_sizes, t.rotations, t.box_top_heights):
        with pytest.raises(ValueError):
            arr[0] = 0.0
    # Results are fresh arrays the caller may change without touching the terrain.
    out = t.nearest_points_single(np.array([0.0, 0.0, 0.1]))
    out[:] = 7.0
    np.testing.assert_array_equal(t.nearest_points_single(np.array([0.0, 0.0, 0.1]))[0], [0.0, 0.0, 0.0])
    assert "step" in repr(t)
