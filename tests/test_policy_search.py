"""PEGASUS policy search: deterministic scenarios, worker-count independence, resume."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from quadclimb.artifacts import ArtifactError
from quadclimb.lowlevel.params import DEFAULT_INITIAL, read_params_artifact, save_params
from quadclimb.lowlevel.policy_search import Coordinates, SearchSettings, hill_climb
from quadclimb.lowlevel.rollout import WorldPool, run_task_move
from quadclimb.lowlevel.tasks import load_tasks
from quadclimb.lowlevel.training import TrainingRun, train
from quadclimb.parallel import ProcessExecutor, SerialExecutor
from quadclimb.scenarios import draw_world_noise, load_noise_level, make_scenarios

TINY_TASKS = """\
schema_version: 1
kind: lowlevel_tasks
tasks:
  - {name: lf_flat, obstacle: flat, foot: lf, goal: [0.03, 0.0]}
  - {name: rr_up, obstacle: step2_6cm, foot: rr, goal: [0.05, 0.0], body: {x: 0.145}}
"""
TINY = SearchSettings(iterations=2, coords_per_iteration=2)


@pytest.fixture()
def tiny_tasks(tmp_path: Path) -> Path:
    path = tmp_path / "tasks.yaml"
    path.write_text(TINY_TASKS)
    return path


@pytest.fixture()
def initial_file(tmp_path: Path) -> Path:
    return save_params(DEFAULT_INITIAL, tmp_path / "initial.yaml", {"command": "test"})


def test_scenarios_are_frozen_by_their_seed():
    a, b = make_scenarios(3, 4), make_scenarios(3, 4)
    assert a == b
    assert make_scenarios(4, 4) != a
    assert a[0].servo_noise_std == 0.0 and a[0].friction_scale == 1.0 and a[0].mass_scale == 1.0
    assert all(s.servo_noise_std > 0 for s in a[1:])
    assert len({s.seed for s in a}) == 4
    # the per-move noise stream is part of the scenario too
    assert np.array_equal(a[1].rng().normal(size=5), b[1].rng().normal(size=5))


def test_scenarios_of_a_noise_level_keep_the_seeds_and_postures_and_take_the_levels_servo_noise():
    hard = load_noise_level("hard")
    plain, level = make_scenarios(3, 4), make_scenarios(3, 4, level=hard)
    assert level == make_scenarios(3, 4, level=hard)
    assert level[0] == plain[0] and level[0].noise_level is None  # scenario 0 stays noise-free
    for p, s in zip(plain[1:], level[1:]):
        assert s.seed == p.seed and s.joint_perturbation == p.joint_perturbation
        assert s.noise_level == hard and s.servo_noise_std == hard.servo_noise_rad
        assert s.friction_scale == 1.0 and s.mass_scale == 1.0  # the level's draw sets the dynamics


def test_a_noise_level_scenario_runs_in_a_world_of_its_own_with_that_draw(tiny_tasks: Path):
    """The level's draw is in the rollout's world, and the plain world of the same terrain never
    carries it: a plain rollout is bit-identical before and after a level rollout in one pool."""
    hard = load_noise_level("hard")
    task = load_tasks(tiny_tasks)[0]
    plain = make_scenarios(1, 2)[1]
    in_hard = make_scenarios(1, 2, level=hard)[1]
    with WorldPool() as pool:
        before = run_task_move(pool, task, DEFAULT_INITIAL, plain)
        world = pool.start(task, in_hard)
        draw = draw_world_noise(hard, in_hard.seed, world.cfg, world.robot)
        assert np.allclose(world.foot_frictions, [world.settings.foot_friction * k for k in draw.foot_friction_scales])
        assert np.allclose(world.servo_forces, [world.settings.servo_force * k for k in draw.torque_cap_scales])
        assert world is not pool.world(task.obstacle)
        in_level = run_task_move(pool, task, DEFAULT_INITIAL, in_hard)
        after = run_task_move(pool, task, DEFAULT_INITIAL, plain)
        nominal_world = pool.world(task.obstacle)
        assert np.allclose(nominal_world.foot_frictions, nominal_world.settings.foot_friction)
        assert np.allclose(nominal_world.servo_forces, nominal_world.settings.servo_force)
    assert after.reward.total == before.reward.total and after.duration == before.duration
    assert in_level.reward.total != before.reward.total


def test_coordinates_round_trip_within_bounds():
    coords = Coordinates()
    x = coords.to_search(DEFAULT_INITIAL)
    back = coords.to_params(x, DEFAULT_INITIAL)
    assert np.allclose(back.to_vector(), np.clip(DEFAULT_INITIAL.to_vector(), coords.lower, coords.upper))
    far = coords.to_params(x + 100.0, DEFAULT_INITIAL).to_vector()
    assert np.all(far <= coords.upper + 1e-12)


def test_one_and_two_workers_find_identical_parameters(tiny_tasks: Path):
    tasks = load_tasks(tiny_tasks)
    scenarios = make_scenarios(1, 2)
    serial = hill_climb(DEFAULT_INITIAL, tasks, scenarios, SerialExecutor(), seed=5, settings=TINY)
    with ProcessExecutor(2) as pool:
        parallel = hill_climb(DEFAULT_INITIAL, tasks, scenarios, pool, seed=5, settings=TINY)
    assert serial.x == parallel.x
    assert serial.objective == parallel.objective
    assert [r["accepted"] for r in serial.history] == [r["accepted"] for r in parallel.history]
    assert serial.iteration == 2 and len(serial.history) == 3


def test_resume_after_a_kill_equals_the_uninterrupted_run(tiny_tasks: Path, initial_file: Path, tmp_path: Path):
    whole = tmp_path / "whole" / "params.yaml"
    train(tiny_tasks, initial_file, whole, scenarios=1, seed=2, workers=1, settings=TINY)

    class Killed(Exception):
        pass

    def kill_after_first(state):
        if state.iteration == 1:
            raise Killed  # the checkpoint of iteration 1 is already on disk, as after SIGKILL

    cut = tmp_path / "cut" / "params.yaml"
    with pytest.raises(Killed):
        train(tiny_tasks, initial_file, cut, scenarios=1, seed=2, workers=1, settings=TINY, on_iteration=kill_after_first)
    run = TrainingRun(cut)
    assert run.checkpoint.exists() and not cut.exists()  # no half-written final artifact
    assert json.loads(run.checkpoint.read_text())["state"]["iteration"] == 1
    assert not list(cut.parent.glob(".*.tmp"))

    resumed_iterations = []
    train(tiny_tasks, initial_file, cut, scenarios=1, seed=2, workers=1, settings=TINY, resume=True,
          on_iteration=lambda state: resumed_iterations.append(state.iteration))
    # It continued from the checkpoint: only iteration 2 was run. A "resume" that started over
    # would run 0, 1, 2 and, the search being deterministic, still reach the same parameters.
    assert resumed_iterations == [2]
    a, prov_a = read_params_artifact(whole)
    b, prov_b = read_params_artifact(cut)
    assert a == b
    assert prov_a["objective"] == prov_b["objective"]
    assert TrainingRun(whole).curve_csv.read_text().splitlines()[1:] and TrainingRun(whole).curve_png.exists()
    whole_rows = [r.split(",")[:4] for r in TrainingRun(whole).curve_csv.read_text().splitlines()]
    cut_rows = [r.split(",")[:4] for r in run.curve_csv.read_text().splitlines()]
    assert whole_rows == cut_rows  # identical learning curve, wall times aside


def test_resume_refuses_a_checkpoint_of_another_search(tiny_tasks: Path, initial_file: Path, tmp_path: Path):
    out = tmp_path / "p.yaml"
    one = SearchSettings(iterations=1, coords_per_iteration=1)
    train(tiny_tasks, initial_file, out, scenarios=1, seed=2, workers=1, settings=one)
    with pytest.raises(ArtifactError, match="fingerprint.seed"):
        train(tiny_tasks, initial_file, out, scenarios=1, seed=3, workers=1, settings=one, resume=True)
    with pytest.raises(ArtifactError, match="checkpoint"):
        train(tiny_tasks, initial_file, tmp_path / "none.yaml", scenarios=1, seed=2, workers=1, settings=one, resume=True)
    # A search in a noise level's worlds is another search, whichever way round.
    with pytest.raises(ArtifactError, match="fingerprint.scenario_noise_sha256"):
        train(tiny_tasks, initial_file, out, scenarios=1, seed=2, workers=1, settings=one, resume=True, scenario_noise="hard")
    in_hard = tmp_path / "hard.yaml"
    train(tiny_tasks, initial_file, in_hard, scenarios=2, seed=2, workers=1, settings=one, scenario_noise="hard")
    with pytest.raises(ArtifactError, match="fingerprint.scenario_noise_sha256"):
        train(tiny_tasks, initial_file, in_hard, scenarios=2, seed=2, workers=1, settings=one, resume=True, scenario_noise="mild")
    with pytest.raises(ArtifactError, match="fingerprint"):
        train(tiny_tasks, initial_file, in_hard, scenarios=2, seed=2, workers=1, settings=one, resume=True)
    resumed = train(tiny_tasks, initial_file, in_hard, scenarios=2, seed=2, workers=1, settings=one, resume=True, scenario_noise="hard")
    assert resumed.iteration == 1


def live_processes_in_group(pgid: int, wait_s: float = 10.0) -> list[str]:
    """Processes of the group that are still running (zombies awaiting their reaper excluded)."""
    import subprocess
    import time

    deadline = time.monotonic() + wait_s
    while True:
        listing = subprocess.run(["ps", "-o", "stat=,args=", "-g", str(pgid)], capture_output=True, text=True).stdout
        live = [line for line in listing.splitlines() if line.strip() and not line.strip().startswith("Z")]
        if not live or time.monotonic() > deadline:
            return live
        time.sleep(0.2)


def test_sigterm_keeps_the_checkpoint_stops_the_workers_and_resume_finishes(tiny_tasks: Path, initial_file: Path, tmp_path: Path):
    """A real kill of `quadclimb train-lowlevel` with two worker processes: exit 130 after the
    first checkpoint, no process of its group left, and --resume reaches the uninterrupted result."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "killed.yaml"
    args = [sys.executable, "-m", "quadclimb.cli", "train-lowlevel", "--tasks", str(tiny_tasks), "--initial", str(initial_file),
            "--scenarios", "1", "--iterations", "3", "--coords", "2", "--seed", "2", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    checkpoint = TrainingRun(out).checkpoint
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert checkpoint.exists(), proc.communicate()
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert b"--resume" in stderr and b"Traceback" not in stderr
    assert not out.exists()
    assert not live_processes_in_group(proc.pid)  # the workers went with it
    kept = json.loads(checkpoint.read_text())["state"]["history"]

    resumed = subprocess.run(args + ["--resume"], capture_output=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    # The resumed run carried the checkpointed iterations over (their measured wall times
    # included) instead of running them again: a restart would re-measure every wall_s.
    curve = TrainingRun(out).curve_csv.read_text().splitlines()[1:]
    assert len(curve) == 4 and 1 <= len(kept) < 4
    for row, old in zip(curve, kept):
        iteration, *_, wall_s = row.split(",")
        assert (int(iteration), float(wall_s)) == (old["iteration"], old["wall_s"])
    whole = tmp_path / "whole.yaml"
    train(tiny_tasks, initial_file, whole, scenarios=1, seed=2, workers=1, settings=SearchSettings(iterations=3, coords_per_iteration=2))
    assert read_params_artifact(out)[0] == read_params_artifact(whole)[0]
