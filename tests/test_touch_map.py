"""The planner's map corrected by touch (`touch_map.TouchedMap`, `ExecuteSettings.touch_map_tolerance_m`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from quadclimb.artifacts import provenance
from quadclimb.config import dump_terrain, load_terrain
from quadclimb.highlevel import execute as ex
from quadclimb.highlevel.commands import planner_settings
from quadclimb.highlevel.mdp import FootAction
from quadclimb.highlevel.touch_map import TouchedMap
from quadclimb.lowlevel.params import load_params
from quadclimb.parallel import SerialExecutor
from quadclimb.resources import configs_dir
from quadclimb.scenarios import load_noise_level

RADIUS = 0.008  # m, the shipped robot's foot


@pytest.fixture()
def two_boxes(tmp_path: Path):
    """A 4 cm step on the ground (x 0.10-0.40) and a 2 cm plate lying on top of it (x 0.20-0.30)."""
    return dump_terrain({"name": "two_boxes", "start": {"x": 0.0}, "goal": {"x": 0.3}, "boxes": [
        {"name": "step", "center": [0.25, 0.0, 0.02], "size": [0.30, 0.80, 0.04]},
        {"name": "plate", "center": [0.25, 0.0, 0.05], "size": [0.10, 0.80, 0.02]},
    ]}, tmp_path / "two_boxes.yaml")


def touched(terrain, tmp_path: Path, tolerance: float = 0.002) -> TouchedMap:
    return TouchedMap(terrain, tmp_path, tolerance, inset_m=0.015, max_offset_m=0.010)


def test_a_touch_measures_the_highest_box_under_a_foot_well_inside_its_top(two_boxes, tmp_path: Path):
    tm = touched(two_boxes, tmp_path)
    assert tm.touch(np.array([0.15, 0.0, 0.04 + RADIUS + 0.003]), RADIUS) == 0
    assert tm.touch(np.array([0.25, 0.0, 0.06 + RADIUS - 0.002]), RADIUS) == 1  # the plate, above the step
    assert tm.touch(np.array([0.105, 0.0, 0.04 + RADIUS]), RADIUS) is None  # 5 mm from the step's rim
    assert tm.touch(np.array([0.15, 0.0, 0.04 + RADIUS + 0.02]), RADIUS) is None  # 2 cm above it: not the step
    assert tm.touch(np.array([0.05, 0.0, RADIUS]), RADIUS) is None  # the ground is where the file says
    assert tm.touches == {0: [pytest.approx(0.003)], 1: [pytest.approx(-0.002)]}


def test_a_box_moves_once_its_median_touch_leaves_the_map_by_more_than_the_tolerance(two_boxes, tmp_path: Path):
    tm = touched(two_boxes, tmp_path, tolerance=0.002)
    tm.touch(np.array([0.15, 0.0, 0.04 + RADIUS + 0.0015]), RADIUS)
    assert tm.corrected(0) is None  # 1.5 mm: within the tolerance
    for offset in (0.005, 0.006):
        tm.touch(np.array([0.35, 0.1, 0.04 + RADIUS + offset]), RADIUS)
    corrected = tm.corrected(2)
    assert corrected is not None and corrected.path.parent == tmp_path
    step, plate = corrected.boxes
    assert step.top == pytest.approx(0.045) and step.bottom == pytest.approx(0.0)  # on the ground, it grows
    assert plate.top == pytest.approx(0.06) and plate.bottom == pytest.approx(0.04)  # untouched: the file's
    assert tm.corrections == [{"after_footstep": 2, "box": "step", "top_offset_m": pytest.approx(0.005), "touches": 3}]
    # The next touch agrees with the corrected map: nothing more to correct.
    tm.touch(np.array([0.15, -0.1, 0.04 + RADIUS + 0.0055]), RADIUS)
    assert tm.corrected(3) is None
    assert load_terrain(corrected.path).boxes == corrected.boxes


def test_the_closed_loop_replans_on_the_map_its_feet_measured(tmp_path: Path):
    """A landed foot's estimate 5 mm above the step's top: the loop's planner world and the
    controller's terrain model become the corrected map, the stance limit is kept, the record
    lists the correction, and the map files go with the run."""
    terrain = load_terrain(configs_dir() / "obstacles" / "step4cm.yaml")
    params = load_params(configs_dir() / "params" / "lowlevel.yaml")
    settings = ex.ExecuteSettings(touch_map_tolerance_m=0.002)
    run = ex.ClosedLoopRun(terrain, params, lambda rows: np.zeros(len(rows)), load_noise_level("hard"), 1,
                           planner_settings(5), settings, SerialExecutor(), tmp_path / "run", provenance(command="test"))
    try:
        run.stance_limit_m = run.mdp.lookahead.max_stance_m = 0.3
        estimate = run.estimate_now()
        lf = run.kin.foot_positions(estimate)[0]
        estimate[:3] += [0.25 - lf[0], 0.0, 0.04 + RADIUS + 0.005 - lf[2]]  # the whole robot moved: lf on the step
        step = ex.PlannedStep(FootAction(0, 0, (0.0, 0.0), (0.25, 0.1, 0.04)), None, None, "plan")
        run.footsteps.append({"status": "reached"})  # the footstep recorded, as `run` records it first
        before = run.mdp
        assert run.touch(step, estimate)
        assert run.mdp is not before and run.mdp.world.terrain.box_top_heights[0] == pytest.approx(0.045)
        assert run.mdp.lookahead.max_stance_m == 0.3
        assert run.payload()["map_corrections"] == [
            {"after_footstep": 0, "box": "step", "top_offset_m": pytest.approx(0.005), "touches": 1}]
        directory = run.touched.directory
        assert directory.is_dir()
        assert not run.touch(step, estimate)  # the same touch again: the map already agrees
        assert len(run.payload()["map_corrections"]) == 1
    finally:
        run.close()
    assert not directory.exists()


def test_the_map_is_corrected_by_2mm_by_default_and_old_records_had_no_correction():
    # On by default since session 30; a record from before the setting ran on the file's map.
    assert ex.ExecuteSettings().touch_map_tolerance_m == 0.002
    assert ex.ExecuteSettings.from_record({}).touch_map_tolerance_m is None
    with pytest.raises(ValueError, match="touch_map_tolerance_m"):
        ex.ExecuteSettings(touch_map_tolerance_m=-0.001)
