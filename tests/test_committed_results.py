"""The committed plans, labels and value fit are what today's code makes from the shipped
artifacts, bit for bit: a refactor that changes a single servo target, a placement or a feature
fails here. Planning from scratch takes minutes, so each plan is re-simulated footstep by footstep
instead: from the plan's root, every recorded placement is run through the footstep MDP exactly
as the planner ran it (each move from the previous move's CompactState), and the recorded servo
targets, measured base positions, durations and rewards must come out identical. The search's
choices themselves (features and V̂ ranking the beam) are covered by the labels check: features of
real successor states must equal the labelled ones exactly.

Bit for bit holds on a machine whose BLAS kernels are those the artifact was made with (its
provenance's `blas_kernels`; `quadclimb.artifacts.blas_kernels`): OpenBLAS picks its kernels per
CPU, and their last-bit differences change a move's outcome. Elsewhere these checks are skipped,
saying why."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from quadclimb.artifacts import other_blas_kernels, read_artifact
from quadclimb.config import load_terrain
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.labels import load_labels
from quadclimb.highlevel.mdp import FootstepMDP, PlannerSettings
from quadclimb.highlevel.plan_io import default_terrain_path, load_plan
from quadclimb.highlevel.value import fit_qp, load_value
from quadclimb.lowlevel.params import ControllerParams, load_params
from quadclimb.resources import data_root
from quadclimb.schema import read_data_file

ROOT = data_root()
PLANS = sorted(p.parent for p in (ROOT / "results" / "plans").glob("*/plan.json"))
CRAWL_SOURCES = sorted(p.parent for p in (ROOT / "results" / "crawl_sources").glob("*/plan.json"))
SUITE_CELLS = sorted(p.parent for p in (ROOT / "results").glob("*/cells/*/plan.json"))


def planner_settings(recorded: dict) -> PlannerSettings:
    fields = {f.name for f in dataclasses.fields(PlannerSettings)}
    # plans from before the screened planner lack its three settings (PlannerSettings.from_dict)
    assert set(recorded) <= fields, "the plan's settings are not today's PlannerSettings fields"
    return PlannerSettings.from_dict(recorded)


def resimulate(plan_dir: Path) -> None:
    """Run the plan's footsteps again and compare everything recorded."""
    document = read_data_file(plan_dir / "plan.json")
    if why := other_blas_kernels(document["provenance"]):
        pytest.skip(why)
    settings = planner_settings(document["settings"])
    params = ControllerParams.from_record(document["params"], plan_dir / "plan.json")
    has_trajectory = (plan_dir / "trajectory.npz").is_file()
    if has_trajectory:
        plan = load_plan(plan_dir / "plan.json")
        terrain = load_terrain(default_terrain_path(plan))
    else:  # suite cells keep their terrain under the suite's terrains/ folder
        terrain = load_terrain(plan_dir.parent.parent / "terrains" / f"{document['obstacle']['name']}.yaml")
    assert terrain.sha256 == document["obstacle"]["sha256"]
    mdp = FootstepMDP(terrain, params, settings)
    try:
        state = mdp.root()
        if has_trajectory:
            assert state.compact == plan.initial_state, "the root state differs"
        for k, step in enumerate(document["footsteps"]):
            action = mdp.actions(state)[step["action_index"]]
            assert list(action.target) == step["target"], f"footstep {k}: placement {action.target} != {step['target']}"
            transition = mdp.step(state, action)
            record = transition.info["record"]
            assert record.status == step["status"], f"footstep {k}"
            assert record.duration == step["duration_s"] and transition.reward == step["reward"], f"footstep {k}"
            if has_trajectory:
                start, stop = step["control_rows"]
                np.testing.assert_array_equal(record.outcome.targets, plan.arrays["q_target"][start:stop], err_msg=f"footstep {k}")
                np.testing.assert_array_equal(record.outcome.base_positions, plan.arrays["base_pos"][start:stop], err_msg=f"footstep {k}")
            state = transition.state
        final = document["final_state"]
        np.testing.assert_array_equal(state.omega[:3], final["base_pos"])
        np.testing.assert_array_equal(state.feet, final["feet"])
    finally:
        mdp.close()


@pytest.mark.parametrize("plan_dir", PLANS + CRAWL_SOURCES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_committed_plan_is_reproduced_bit_for_bit(plan_dir):
    resimulate(plan_dir)


@pytest.mark.slow
@pytest.mark.parametrize("plan_dir", SUITE_CELLS, ids=lambda p: f"{p.parent.parent.name}/{p.name}")
def test_committed_suite_cell_footsteps_are_reproduced(plan_dir):
    resimulate(plan_dir)


def test_there_are_committed_plans_to_check():
    assert len(PLANS) >= 5 and len(CRAWL_SOURCES) >= 3 and len(SUITE_CELLS) >= 18


def test_labels_are_reproduced_for_the_first_states():
    """The demonstration's first two states: every labelled move (the optimal one and each
    suboptimal alternative) run again gives the same reward and the same successor features."""
    path = ROOT / "configs" / "labels" / "step2_6cm.yaml"
    document = read_artifact(path, "footstep_labels")
    prov = document["provenance"]
    if why := other_blas_kernels(prov):
        pytest.skip(why)
    settings = planner_settings(prov["planner_settings"])
    params = load_params(ROOT / prov["configs"]["params"]["path"])
    terrain = load_terrain(ROOT / prov["configs"]["obstacle"]["path"])
    mdp = FootstepMDP(terrain, params, settings)
    try:
        state = mdp.root()
        for labelled in document["states"][:2]:
            np.testing.assert_array_equal(mdp.features(state), labelled["phi"])
            grid = {tuple(a.offset): a for a in mdp.actions(state)}
            for sub in labelled["suboptimal"]:
                action = grid.get(tuple(sub["offset"])) or mdp.placements(state, [tuple(sub["offset"])])[0]
                transition = mdp.step(state, action)
                assert transition.reward == sub["reward"], sub["rule"]
                np.testing.assert_array_equal(mdp.features(transition.state), sub["phi_next"])
            best = mdp.step(state, grid[tuple(labelled["optimal"]["offset"])])
            assert best.reward == labelled["optimal"]["reward"]
            np.testing.assert_array_equal(mdp.features(best.state), labelled["optimal"]["phi_next"])
            state = best.state
    finally:
        mdp.close()


def test_value_fit_is_reproduced_from_the_labels():
    data, _ = load_labels(ROOT / "configs" / "labels" / "step2_6cm.yaml")
    shipped = load_value(ROOT / "configs" / "params" / "value.yaml", FEATURE_NAMES)
    refit = fit_qp(data, alpha=shipped.alpha, beta=shipped.beta, gamma=shipped.gamma)
    # An interior-point solver's answer, to its tolerance (not bit for bit).
    np.testing.assert_allclose(refit.theta, shipped.theta, rtol=1e-6, atol=1e-9)
    assert refit.n_satisfied == shipped.n_satisfied


def test_the_readmes_count_of_stuck_runs_is_the_committed_records(monkeypatch: pytest.MonkeyPatch):
    """README "What the controller withstands, plainly": scripts/stuck_runs.py on the committed robustness
    runs (records only, nothing simulated; session 30's closed-loop runs, with the replans'
    stance limit, the partner back-step and the map corrected by touch) finds the runs out of
    moves stuck behind a foot: the 2 at `mild`, 10 of the 11 at `hard`."""
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location("stuck_runs", ROOT / "scripts" / "stuck_runs.py")
    stuck_runs = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "stuck_runs", stuck_runs)  # its dataclass looks its module up there
    spec.loader.exec_module(stuck_runs)
    mild, hard = (stuck_runs.count_stuck(ROOT / "results" / "robustness", level) for level in ("mild", "hard"))
    assert (len(mild.stuck), mild.out_of_moves) == (2, 2)
    assert (len(hard.stuck), hard.out_of_moves) == (10, 11)
    assert sum(1 for obstacle, _, _ in hard.stuck if obstacle.startswith("step")) == 1
    assert hard.root_failures.most_common(2) == [("clearance", 328), ("on_edge", 292)]


def test_the_stance_counts_are_the_committed_records():
    """scripts/stance_lengths.py on the committed robustness runs (records only; session 30's,
    whose replans hold the stance to the plan's longest plus 1 cm, step a stuck foot's partner
    back and search the map corrected by touch): at `hard` the longest stance went more than 1
    cm past the plan's in 4 of the 11 runs out of moves and in 8 of the 49 climbs; at `mild` on
    seeds 11-20 in the 1 run out of moves and 3 of the 76 climbs. (Session 28's runs: 7 of 14
    and 6 of 41, 2 of 3 and 3 of 75; session 26's, README "What the controller withstands,
    plainly": 5 of 22 and 3 of 37, and 1 of 6 and 1 of 71.)"""
    import importlib.util

    spec = importlib.util.spec_from_file_location("stance_lengths", ROOT / "scripts" / "stance_lengths.py")
    stance_lengths = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stance_lengths)

    def past_1cm(results: str, level: str) -> dict[str, tuple[int, int]]:
        excess = stance_lengths.stance_excess(ROOT / "results" / results, level)
        return {name: (sum(e > 0.01 for e in values), len(values)) for name, values in excess.items()}

    hard = past_1cm("robustness", "hard")
    assert hard["out of moves"] == (4, 11) and hard["climbed"] == (8, 49)
    later = past_1cm("robustness_seeds11_20", "mild")
    assert later["out of moves"] == (1, 1) and later["climbed"] == (3, 76)


def closed_loop_climbs(results: str) -> dict[tuple[str, str, int], bool]:
    """(obstacle, level, seed) -> climbed, of the closed-loop runs a suite's results.json counts."""
    runs = read_data_file(ROOT / "results" / results / "results.json")["robustness"]["runs"]
    return {(r["obstacle"], r["noise"], int(r["seed"])): bool(r["success"]) for r in runs if r["mode"] == "closed_loop"}


def test_the_rise_clearances_measurement_is_the_committed_records():
    """`ExecuteSettings.replan_rise_clearance_m` and README, "Footholds closer to the foot of a
    riser": the closed-loop climbs of results/robustness_rise/ (20 mm, with session 30's loop)
    per level and ten seeds, made with the touch map, against the suites' runs of the same loop
    without the setting (49, 52, 76 and 76: `test_the_touch_maps_measurement_is_the_committed_records`).
    Records only."""
    rise = closed_loop_climbs("robustness_rise")

    def climbs(level: str, seeds: range) -> tuple[int, int]:
        keys = [k for k in rise if k[1] == level and k[2] in seeds]
        return sum(rise[k] for k in keys), len(keys)

    assert climbs("hard", range(1, 11)) == (54, 80)
    assert climbs("mild", range(1, 11)) == (77, 80)
    assert climbs("hard", range(11, 21)) == (51, 80)
    assert climbs("mild", range(11, 21)) == (77, 80)


def test_the_touch_maps_measurement_is_the_committed_records():
    """docs/execution_format.md, "Session 30": the suites' closed-loop runs, made with the map
    corrected by touch (2 mm), climb `hard` 49 of 80 (seeds 1-10) and 52 of 80 (seeds 11-20),
    `mild` 76 and 76 (the loop before it: 41, 43, 77, 75, in git at f39d356). Their corrections
    moved a box's top to within a median 0.51 mm of the robot's (at most 3.7 mm), 350 of them in
    243 of the 320 runs. Records only."""
    climbs = closed_loop_climbs("robustness") | closed_loop_climbs("robustness_seeds11_20")

    def count(level: str, seeds: range) -> tuple[int, int]:
        keys = [k for k in climbs if k[1] == level and k[2] in seeds]
        return sum(climbs[k] for k in keys), len(keys)

    assert count("hard", range(1, 11)) == (49, 80) and count("hard", range(11, 21)) == (52, 80)
    assert count("mild", range(1, 11)) == (76, 80) and count("mild", range(11, 21)) == (76, 80)

    def top(box: dict) -> float:
        return box["center"][2] + 0.5 * box["size"][2]

    errors, runs_corrected = [], 0
    for results in ("robustness", "robustness_seeds11_20"):
        for execution in sorted((ROOT / "results" / results / "cells").glob("*__robust10/robustness/*closed_loop*/execution.json")):
            document = read_data_file(execution)
            assert document["settings"]["touch_map_tolerance_m"] == 0.002
            terrain = load_terrain(ROOT / "results" / results / "terrains" / f"{document['obstacle']['name']}.yaml")
            file_tops = {box.name: box.top for box in terrain.boxes}
            robot_tops = {box["name"]: top(box) for box in document["robot_terrain"]["boxes"]}
            runs_corrected += bool(document["map_corrections"])
            errors += [c["top_offset_m"] - (robot_tops[c["box"]] - file_tops[c["box"]]) for c in document["map_corrections"]]
    assert (len(errors), runs_corrected) == (350, 243)
    assert np.median(np.abs(errors)) == pytest.approx(0.00051, abs=0.00001) and np.max(np.abs(errors)) < 0.0037
