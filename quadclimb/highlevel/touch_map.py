"""The planner's map corrected by touch: each box's top where the feet that landed on it say it is.

The closed loop replans in the planner's world, which is built from the terrain file. The robot's
world has every box a few mm off that file (`terrain_error`), and a box higher than the map is
the commonest way a run fails at `hard`: over the robustness suites' 160 `hard` runs (seeds 1-20,
session 28's loop), those whose first box stood more than 2 mm above the map climbed 26 of 72
(30 fell), those within 2 mm of it 16 of 32, those more than 2 mm below it 42 of 56 (9 fell).
A foot that lands on a box measures its top: the estimated foot, less the foot's radius.
`TouchedMap` keeps those measurements per box and, once their median is farther than a
tolerance from the top the map now gives the box, writes a terrain file with that box's top
moved there (a box on the ground keeps its bottom on it, as the robot's boxes are moved:
`scenarios.terrain_with_boxes_moved`). Only heights are corrected: a foot on the top of a box
says nothing about where its rim is.

A measurement is taken only where the map is sure which box the foot stands on: its estimated
position at least `inset_m` inside the top face of the highest box under it, and no farther from
that face than `max_offset_m` (else the foot stands on something else: a box moved under it, the
ground past a rim). Nothing here reads the robot's world: only the state estimate.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb.config import TerrainConfig, dump_terrain
from quadclimb.scenarios import terrain_with_boxes_moved
from quadclimb.terrain import Terrain


@dataclass
class TouchedMap:
    """Measurements of the boxes' tops and the corrected maps written from them.

    Args:
        terrain: the planner's terrain (the file's).
        directory: where the corrected terrain files go (workers load terrains by path).
        tolerance_m: a box's top is moved once the median of its measurements is this far from
            the top the current map gives it.
        inset_m: how far inside a box's top face a foot must be for its touch to count.
        max_offset_m: a touch farther than this above or below the mapped top is not of that box.
    """

    terrain: TerrainConfig
    directory: Path
    tolerance_m: float
    inset_m: float
    max_offset_m: float
    touches: dict[int, list[float]] = field(default_factory=dict)  # box index -> measured top - file's top (m)
    offsets: dict[int, float] = field(default_factory=dict)  # box index -> offset of the current map (m)
    corrections: list[dict[str, Any]] = field(default_factory=list)  # the record's `map_corrections`

    def __post_init__(self) -> None:
        self._file_terrain = Terrain.from_config(self.terrain)

    def box_under(self, foot: np.ndarray) -> int | None:
        """Index of the highest box whose top face has `foot` (x, y) at least `inset_m` inside it."""
        t = self._file_terrain
        (inside,) = np.nonzero(t.covering_mask(np.asarray(foot, dtype=float)[None, :2], self.inset_m)[:, 0])
        return int(inside[np.argmax(t.box_top_heights[inside])]) if len(inside) else None

    def touch(self, foot: np.ndarray, foot_radius: float) -> int | None:
        """Take the estimated centre `foot` (3,) of a foot standing after a move as a measurement
        of the box under it; the box's index, or None when it does not count."""
        k = self.box_under(foot)
        if k is None:
            return None
        offset = float(foot[2]) - foot_radius - float(self._file_terrain.box_top_heights[k])
        if abs(offset) > self.max_offset_m:
            return None
        self.touches.setdefault(k, []).append(offset)
        return k

    def corrected(self, after_footstep: int) -> TerrainConfig | None:
        """The map with every box whose measured top left the current map's by more than the
        tolerance moved to it, written to `directory`; None when no box moved."""
        medians = {k: float(np.median(v)) for k, v in self.touches.items()}
        moved = {k: m for k, m in medians.items() if abs(m - self.offsets.get(k, 0.0)) > self.tolerance_m}
        if not moved:
            return None
        for k, offset in sorted(moved.items()):
            self.offsets[k] = offset
            self.corrections.append({"after_footstep": after_footstep, "box": self.terrain.boxes[k].name,
                                     "top_offset_m": offset, "touches": len(self.touches[k])})
        offsets = [(0.0, 0.0, self.offsets.get(k, 0.0)) for k in range(len(self.terrain.boxes))]
        moved_map = terrain_with_boxes_moved(self.terrain, offsets, f"{self.terrain.name} corrected by touch")
        return dump_terrain(moved_map, self.directory / f"map_{len(self.corrections):02d}.yaml")
