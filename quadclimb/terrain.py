"""Terrain geometry in pure numpy: heights, nearest points and distances (no PyBullet).

Obstacle 0 is the ground, the half-space z <= 0; obstacles 1..K are the boxes in file order,
each yawed about world z by its `yaw_deg` (tops stay horizontal). Distances are Euclidean, in m,
and 0 for a point inside an obstacle (whose nearest point is then the point itself).

The controller asks for nearest points and distances of one foot every control step, so the box
data are precomputed as stacked (K, ...) arrays and every query broadcasts over points and boxes
at once; `*_single` methods skip the (N, 3) bookkeeping for one point.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

# m: footprints are closed and grown by this much, so a point exactly on a box edge counts as on
# the box even when the edge coordinate does not survive floating-point rounding (0.40 - 0.25).
FOOTPRINT_TOLERANCE = 1e-12


def _frozen_vector(value: Any, n: int = 3) -> np.ndarray:
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (n,):
        raise ValueError(f"expected {n} numbers, got shape {np.shape(value)}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Box:
    """One rectangular terrain box.

    `center` (3,) m in the world frame; `size` (3,) m full extents along the box's own x, y, z;
    `yaw_deg` its rotation about world z (its top stays horizontal). Arrays are read-only copies.
    """

    name: str
    center: np.ndarray  # (3,) m
    size: np.ndarray  # (3,) m
    yaw_deg: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _frozen_vector(self.center))
        object.__setattr__(self, "size", _frozen_vector(self.size))
        object.__setattr__(self, "yaw_deg", float(self.yaw_deg))

    @property
    def yaw_rad(self) -> float:
        return math.radians(self.yaw_deg)

    @property
    def top(self) -> float:
        """Height of the top face, m."""
        return float(self.center[2] + 0.5 * self.size[2])

    @property
    def bottom(self) -> float:
        """Height of the bottom face, m."""
        return float(self.center[2] - 0.5 * self.size[2])

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "center": [float(v) for v in self.center],
            "size": [float(v) for v in self.size],
            "yaw_deg": self.yaw_deg,
        }

    def _key(self) -> tuple:
        return (self.name, tuple(self.center.tolist()), tuple(self.size.tolist()), self.yaw_deg)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Box):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())


class HasBoxes(Protocol):
    """Anything with a `boxes` sequence (a `config.TerrainConfig`), so this module needs no
    import from the config layer above it."""

    boxes: Sequence[Box]


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


class Terrain:
    """The ground plane z = 0 plus K yawed boxes.

    Attributes (read-only arrays, m): `centers` (K, 3), `half_sizes` (K, 3), `rotations` (K, 3, 3)
    box-to-world rotations Rz(yaw), `box_top_heights` (K,), `names` (K,), `n_obstacles` = K + 1.
    """

    def __init__(self, boxes: Sequence[Box]) -> None:
        self.boxes: tuple[Box, ...] = tuple(boxes)
        k = len(self.boxes)
        self.names: tuple[str, ...] = tuple(b.name for b in self.boxes)
        centers = np.array([b.center for b in self.boxes], dtype=float).reshape(k, 3)
        half = 0.5 * np.array([b.size for b in self.boxes], dtype=float).reshape(k, 3)
        yaw = np.array([math.radians(b.yaw_deg) for b in self.boxes], dtype=float)
        c, s = np.cos(yaw), np.sin(yaw)
        rot = np.zeros((k, 3, 3))
        rot[:, 0, 0], rot[:, 0, 1] = c, -s
        rot[:, 1, 0], rot[:, 1, 1] = s, c
        rot[:, 2, 2] = 1.0
        self.centers = _readonly(centers)
        self.half_sizes = _readonly(half)
        self.rotations = _readonly(rot)
        self.box_top_heights = _readonly(centers[:, 2] + half[:, 2])
        self.n_obstacles = k + 1
        # Footprint tests (heights) work on xy only.
        self._cx, self._cy = centers[:, 0].copy(), centers[:, 1].copy()
        self._cos, self._sin = c, s
        self._hx_tol = half[:, 0] + FOOTPRINT_TOLERANCE
        self._hy_tol = half[:, 1] + FOOTPRINT_TOLERANCE
        # Stacked form for nearest points (see below): local = A p - b, world offset = B off.
        rot_t = np.transpose(rot, (0, 2, 1))  # world-to-box
        self._a = rot_t.reshape(3 * k, 3)
        self._a_t = np.ascontiguousarray(self._a.T)
        self._b = np.einsum("kij,kj->ki", rot_t, centers).reshape(3 * k)
        self._h = half.reshape(3 * k).copy()
        self._neg_h = -self._h
        block = np.zeros((3 * k, 3 * k))
        for i in range(k):  # built once per terrain, not per query
            block[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = rot[i]
        self._block = block
        self._block_t = np.ascontiguousarray(block.T)
        # Unyawed boxes (most terrains) have identity rotations, so the single-point queries skip
        # both products: for a finite point, A p and B off are p and off exactly (the other terms
        # are exact zeros), so the results are the same bits.
        self._axis_aligned = bool(np.all(yaw == 0.0))
        self._b_rows = self._b.reshape(k, 3)

    @classmethod
    def from_config(cls, cfg: HasBoxes) -> Terrain:
        return cls(cfg.boxes)

    def __repr__(self) -> str:
        return f"Terrain({self.n_obstacles - 1} boxes: {', '.join(self.names) or 'flat'})"

    # ---------------------------------------------------------------------------------------
    # Heights

    def covering_mask(self, xy: np.ndarray, inset: float = 0.0) -> np.ndarray:
        """(K, N) bool: box k's footprint (closed rectangle) covers point n. `xy` (N, 2) m.
        `inset` m shrinks every footprint by that much on each side (a point at least that far
        inside it)."""
        xy = np.asarray(xy, dtype=float)
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise ValueError(f"xy must have shape (N, 2), got {xy.shape}")
        dx = xy[None, :, 0] - self._cx[:, None]
        dy = xy[None, :, 1] - self._cy[:, None]
        c, s = self._cos[:, None], self._sin[:, None]
        lx = c * dx + s * dy
        ly = c * dy - s * dx
        return (np.abs(lx) <= self._hx_tol[:, None] - inset) & (np.abs(ly) <= self._hy_tol[:, None] - inset)

    def height(self, xy: np.ndarray) -> np.ndarray:
        """(N,) m: top of the highest box whose footprint covers each (N, 2) point, else 0.

        Footprints are closed (within FOOTPRINT_TOLERANCE): a point on a box's edge gets its top.
        """
        mask = self.covering_mask(xy)
        if mask.shape[0] == 0:
            return np.zeros(mask.shape[1])
        tops = np.where(mask, self.box_top_heights[:, None], 0.0)
        return np.maximum(tops.max(axis=0), 0.0)

    # ---------------------------------------------------------------------------------------
    # Nearest points and distances. All boxes at once: with the world-to-box rotations stacked
    # into A (3K, 3), every box-frame coordinate of a point is one matrix product, local = A p - b;
    # the clamp onto the boxes is elementwise against the stacked half sizes, and the box-frame
    # offsets go back to the world through the block-diagonal of the rotations (3K, 3K; K is a
    # handful, and one small matmul beats K separate ones).

    @staticmethod
    def _points(p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"points must have shape (N, 3), got {p.shape}")
        return p

    def _offsets(self, p: np.ndarray) -> np.ndarray:
        """(N, 3K) box-frame offsets from each point to its nearest point of each box."""
        local = p @ self._a_t
        local -= self._b
        off = np.minimum(np.maximum(local, self._neg_h), self._h)
        off -= local
        return off

    def nearest_points(self, p: np.ndarray) -> np.ndarray:
        """(K+1, N, 3) m: the point of each obstacle nearest to each of the (N, 3) points."""
        p = self._points(p)
        n, k = p.shape[0], self.n_obstacles - 1
        out = np.empty((k + 1, n, 3))
        out[0] = p
        np.minimum(p[:, 2], 0.0, out=out[0, :, 2])
        if k:
            world = (self._offsets(p) @ self._block_t).reshape(n, k, 3)
            out[1:] = np.swapaxes(world, 0, 1)
            out[1:] += p
        return out

    def distances(self, p: np.ndarray) -> np.ndarray:
        """(K+1, N) m: distance from each (N, 3) point to each obstacle (0 inside)."""
        p = self._points(p)
        n, k = p.shape[0], self.n_obstacles - 1
        out = np.empty((k + 1, n))
        np.maximum(p[:, 2], 0.0, out=out[0])
        if k:
            # Rotations preserve length, so the distance is the box-frame offset's length.
            off = self._offsets(p)
            off *= off
            out[1:] = np.sqrt(off.reshape(n, k, 3).sum(axis=2)).T
        return out

    def nearest_points_and_distances(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both of the above from one pass: ((K+1, N, 3), (K+1, N))."""
        p = self._points(p)
        n, k = p.shape[0], self.n_obstacles - 1
        pts = np.empty((k + 1, n, 3))
        dist = np.empty((k + 1, n))
        pts[0] = p
        np.minimum(p[:, 2], 0.0, out=pts[0, :, 2])
        np.maximum(p[:, 2], 0.0, out=dist[0])
        if k:
            off = self._offsets(p)
            pts[1:] = np.swapaxes((off @ self._block_t).reshape(n, k, 3), 0, 1)
            pts[1:] += p
            dist[1:] = np.sqrt((off * off).reshape(n, k, 3).sum(axis=2)).T
        return pts, dist

    # ---------------------------------------------------------------------------------------
    # One point (the controller's moving foot): the same algebra on (3K,) vectors

    def _offsets_single(self, p: np.ndarray) -> np.ndarray:
        if self._axis_aligned:
            local = (p - self._b_rows).reshape(-1)
        else:
            local = self._a @ p
            local -= self._b
        off = np.minimum(np.maximum(local, self._neg_h), self._h)
        off -= local
        return off

    def nearest_points_single(self, p: np.ndarray) -> np.ndarray:
        """(K+1, 3) m: nearest point of each obstacle to one point `p` (3,)."""
        out = np.empty((self.n_obstacles, 3))
        out[:] = p
        if out[0, 2] > 0.0:
            out[0, 2] = 0.0
        if self.n_obstacles > 1:
            off = self._offsets_single(p)
            out[1:] += (off if self._axis_aligned else self._block @ off).reshape(-1, 3)
        return out

    def distances_single(self, p: np.ndarray) -> np.ndarray:
        """(K+1,) m: distance from one point `p` (3,) to each obstacle (0 inside)."""
        out = np.empty(self.n_obstacles)
        z = float(p[2])
        out[0] = z if z > 0.0 else 0.0
        if self.n_obstacles > 1:
            off = self._offsets_single(p)
            off *= off
            out[1:] = np.sqrt(off.reshape(-1, 3).sum(axis=1))
        return out

    def nearest_points_and_distances_single(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """((K+1, 3), (K+1,)): nearest points and distances for one point `p` (3,) in one pass."""
        pts = np.empty((self.n_obstacles, 3))
        pts[:] = p
        dist = np.empty(self.n_obstacles)
        z = float(pts[0, 2])
        dist[0] = z if z > 0.0 else 0.0
        if z > 0.0:
            pts[0, 2] = 0.0
        if self.n_obstacles > 1:
            off = self._offsets_single(p)
            pts[1:] += (off if self._axis_aligned else self._block @ off).reshape(-1, 3)
            dist[1:] = np.sqrt((off * off).reshape(-1, 3).sum(axis=1))
        return pts, dist
