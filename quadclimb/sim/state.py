"""Plain records of a World's state: contacts after a step, in-client snapshots, and the
compact plain-array state that travels between Worlds and processes."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from quadclimb.robot import N_JOINTS


@dataclass(frozen=True)
class Contacts:
    """Robot-terrain contacts after the last sim step (points within `contact_tolerance`).

    Attributes:
        feet: (4,) bool, foot i touches the ground or a box.
        non_foot_links: sorted names of the robot links other than feet touching terrain.
        foot_obstacles: per foot, the sorted obstacle indices it touches (0 ground, 1..K boxes
            in file order, as in `terrain.Terrain`).
        foot_forces: (4,) N, summed normal force on each foot.
    """

    feet: np.ndarray
    non_foot_links: tuple[str, ...]
    foot_obstacles: tuple[tuple[int, ...], ...]
    foot_forces: np.ndarray


@dataclass(frozen=True)
class Snapshot:
    """An in-memory saved state of one World (valid only in the client that made it)."""

    state_id: int
    client: int
    targets: np.ndarray  # (12,) rad, motor targets at the time (not part of PyBullet's state)
    steps: int  # sim steps elapsed since the last reset
    time: float  # s, the same as steps * timestep


_COMPACT_SHAPES = {
    "base_pos": (3,),
    "base_quat": (4,),
    "base_lin_vel": (3,),
    "base_ang_vel": (3,),
    "q": (N_JOINTS,),
    "qdot": (N_JOINTS,),
    "targets": (N_JOINTS,),
}


@dataclass(frozen=True, eq=False)
class CompactState:
    """The whole dynamic state of the robot as plain arrays, for another World or process.

    Attributes (read-only float64 arrays): base_pos (3,) m world COM of the body; base_quat (4,)
    xyzw; base_lin_vel (3,) m/s and base_ang_vel (3,) rad/s in the world frame; q, qdot (12,)
    rad, rad/s in `robot.joint_names` order; targets (12,) rad motor targets; time s since the
    last reset.
    """

    base_pos: np.ndarray
    base_quat: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    targets: np.ndarray
    time: float

    def __post_init__(self) -> None:
        for name, shape in _COMPACT_SHAPES.items():
            a = np.array(getattr(self, name), dtype=float)
            if a.shape != shape or not np.all(np.isfinite(a)):
                raise ValueError(f"CompactState.{name}: expected {shape} finite numbers, got {a.shape}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "time", float(self.time))

    def to_dict(self) -> dict[str, Any]:
        """Plain lists and floats (JSON/YAML-ready; Python floats round-trip bit-exactly)."""
        d: dict[str, Any] = {name: getattr(self, name).tolist() for name in _COMPACT_SHAPES}
        d["time"] = self.time
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> CompactState:
        expected = set(_COMPACT_SHAPES) | {"time"}
        if set(d) != expected:
            raise ValueError(f"CompactState: expected keys {sorted(expected)}, got {sorted(d)}")
        return cls(**{k: d[k] for k in expected})

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CompactState):
            return NotImplemented
        return self.time == other.time and all(
            np.array_equal(getattr(self, n), getattr(other, n)) for n in _COMPACT_SHAPES
        )
