"""The Ray backend (`--backend ray`): the same results as the local backends, contexts built once
per actor, and a missing Ray said in one line.

The tests that run Ray share one local instance, `ray.init(num_cpus=2)`, and skip where Ray is
not installed (it is the optional `cluster` extra, never needed by `make test`). Starting Ray
takes seconds, so they are marked slow."""

from __future__ import annotations

import json
import os
import pickle
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from quadclimb import __version__, cli, parallel
from quadclimb.artifacts import ArtifactError
from quadclimb.cli import app
from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.experiments.runner import SuiteRun
from quadclimb.experiments.suites import load_suite
from quadclimb.highlevel.commands import planner_settings
from quadclimb.highlevel.labels import progress_heuristic
from quadclimb.highlevel.planner import plan_footsteps
from quadclimb.lowlevel.params import DEFAULT_INITIAL
from quadclimb.lowlevel.rollout import evaluate
from quadclimb.lowlevel.tasks import load_tasks
from quadclimb.parallel import SerialExecutor, make_executor
from quadclimb.scenarios import make_scenarios
from quadclimb.schema import ConfigError

runner = CliRunner()
HERE = Path(__file__).resolve().parent

TWO_TASKS = """\
schema_version: 1
kind: lowlevel_tasks
tasks:
  - {name: lf_flat, obstacle: flat, foot: lf, goal: [0.03, 0.0]}
  - {name: rr_up, obstacle: step2_6cm, foot: rr, goal: [0.05, 0.0], body: {x: 0.145}}
"""

ONE_CELL = """\
schema_version: 1
kind: bench_suite
name: one_cell
obstacles:
  - {obstacle: flat}
methods:
  - {name: beam5, planner: beam, width: 5}   # the shipped controller walks flat ground from width 5 (3 dead-ends)
replay_noise_seeds: 1
"""


@pytest.fixture()
def two_tasks(tmp_path: Path) -> Path:
    path = tmp_path / "tasks.yaml"
    path.write_text(TWO_TASKS)
    return path


@pytest.fixture(scope="module")
def ray_local():
    """A local Ray instance with 2 CPUs for this module's tests. Its workers import this test
    module by name (the context factory below is pickled by reference, as quadclimb's are)."""
    ray = pytest.importorskip("ray")
    if ray.is_initialized():
        ray.shutdown()
    ray.init(
        address="local",  # a new instance, whatever cluster this machine may run
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])}},
    )
    yield ray
    ray.shutdown()


class CountingContext:
    """A context that counts how often it is built in its process."""

    built = 0

    def __init__(self) -> None:
        CountingContext.built += 1


def who_ran(ctx: CountingContext, item: int) -> tuple[int, int, int, int]:
    return item, os.getpid(), id(ctx), CountingContext.built


def test_importing_quadclimb_never_imports_ray():
    code = "import sys, quadclimb.cli, quadclimb.parallel; print('ray' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


@pytest.mark.parametrize("command", ["eval-lowlevel", "train-lowlevel", "label-footsteps", "plan", "bench-suite"])
def test_backend_ray_without_ray_is_one_line_and_exit_2(command: str, two_tasks: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now raises ImportError
    suite = tmp_path / "suite.yaml"
    suite.write_text(ONE_CELL)
    out = tmp_path / "out"
    args = {
        "eval-lowlevel": ["--tasks", str(two_tasks), "--scenarios", "1"],
        "train-lowlevel": ["--tasks", str(two_tasks), "--iterations", "0", "--out", str(out / "params.yaml")],
        "label-footsteps": ["--out", str(out / "labels.yaml")],
        "plan": ["--obstacle", "flat", "--out", str(out)],
        "bench-suite": ["--suite", str(suite), "--out", str(out)],
    }[command]
    result = runner.invoke(app, [command, *args, "--backend", "ray"])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert lines == ["error: <command line>: --backend: expected Ray installed for --backend ray: pip install 'quadclimb[cluster]'"]
    assert not out.exists()


@pytest.mark.parametrize("error", [ConfigError("a.yaml", "boxes[0]", "a box"), ArtifactError("p.json", "kind", "a plan")])
def test_one_line_errors_survive_pickling(error: Exception):
    """How a worker's error reaches the parent, from a pool process or a Ray actor."""
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is type(error) and str(again) == str(error) and again.key == error.key


def test_ray_address_without_the_ray_backend_is_refused(two_tasks: Path):
    result = runner.invoke(app, ["eval-lowlevel", "--tasks", str(two_tasks), "--ray-address", "auto"])
    assert result.exit_code == 2, result.output
    assert result.stderr.strip() == "error: <command line>: --ray-address: expected --backend ray with it (the local backend joins no cluster)"


def test_the_cli_passes_workers_backend_and_address_through(two_tasks: Path, monkeypatch: pytest.MonkeyPatch):
    asked: list[tuple] = []

    def recording(workers, backend="local", address=None):
        asked.append((workers, backend, address))
        return SerialExecutor()

    monkeypatch.setattr(cli, "make_executor", recording)
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    args = ["eval-lowlevel", "--tasks", str(two_tasks), "--scenarios", "1"]
    for extra in (["--backend", "ray"], ["--backend", "ray", "--workers", "1"], ["--backend", "RAY", "--ray-address", "auto"], ["--workers", "1"]):
        assert runner.invoke(app, [*args, *extra]).exit_code == 0
    monkeypatch.setenv("RAY_ADDRESS", "10.0.0.1:6379")
    assert runner.invoke(app, [*args, "--backend", "ray"]).exit_code == 0
    assert runner.invoke(app, [*args, "--workers", "1"]).exit_code == 0  # the local backend ignores RAY_ADDRESS
    assert asked == [
        (None, "ray", None),  # no --workers: one actor per CPU of the cluster
        (1, "ray", None),
        (None, "ray", "auto"),
        (1, "local", None),
        (None, "ray", "10.0.0.1:6379"),
        (1, "local", None),
    ]


@pytest.mark.slow  # starts Ray (seconds)
def test_contexts_are_built_once_per_actor_and_results_come_in_item_order(ray_local):
    seen: list[int] = []
    with make_executor(2, backend="ray") as executor:
        assert executor.workers == 2
        first = executor.map(who_ran, range(40), context=CountingContext, progress=seen.append)
        second = executor.map(who_ran, range(7), context=CountingContext)
        assert executor.map(abs, [-3, 4, -5]) == [3, 4, 5]  # no context: fn(item)
    assert [r[0] for r in first] == list(range(40)) and [r[0] for r in second] == list(range(7))
    contexts_by_pid: dict[int, set[int]] = {}
    for _, pid, ctx, built in first + second:
        contexts_by_pid.setdefault(pid, set()).add(ctx)
        assert built == 1  # one context per actor, kept between maps
    assert 1 <= len(contexts_by_pid) <= 2 and all(len(c) == 1 for c in contexts_by_pid.values())
    assert os.getpid() not in contexts_by_pid
    assert seen == sorted(seen) and seen[-1] == 40  # progress(done) in this process


@pytest.mark.slow  # starts Ray (seconds)
def test_the_ray_executor_sizes_itself_to_the_cluster_and_refuses_more(ray_local):
    with make_executor(None, backend="ray") as executor:
        assert executor.workers == 2  # the fixture's num_cpus
    with pytest.raises(ConfigError, match="at most the Ray cluster's 2 CPUs"):
        make_executor(3, backend="ray")


@pytest.mark.slow  # starts Ray (seconds)
def test_workers_running_another_quadclimb_are_refused(ray_local, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setattr(parallel, "__version__", "9.9.9")  # this driver; the actors import the real one
    with pytest.raises(ConfigError, match=rf"quadclimb 9\.9\.9 on every Ray node, as here; found {re.escape(__version__)} on "):
        make_executor(2, backend="ray")


@pytest.mark.slow  # starts Ray (seconds)
def test_a_workers_config_error_arrives_as_itself(ray_local, tmp_path: Path):
    missing = tmp_path / "nosuch.yaml"
    with make_executor(2, backend="ray") as executor, pytest.raises(ConfigError) as caught:
        executor.map(load_terrain, [missing])
    assert str(caught.value).startswith(f"{missing}: ") and "\n" not in str(caught.value)


@pytest.mark.slow  # starts Ray, then 4 single-foot moves
def test_ray_rollouts_equal_serial(ray_local, two_tasks: Path):
    tasks = load_tasks(two_tasks)
    scenarios = make_scenarios(3, 2)  # the noise-free scenario and one noisy draw
    serial = evaluate(DEFAULT_INITIAL, tasks, scenarios, SerialExecutor())
    with make_executor(2, backend="ray") as executor:
        on_ray = evaluate(DEFAULT_INITIAL, tasks, scenarios, executor)
    assert on_ray == serial  # every field: rewards and their parts, status, duration
    assert [(r.task, r.scenario_seed) for r in on_ray] == [(t.name, s.seed) for t in tasks for s in scenarios]


@pytest.mark.slow  # starts Ray, then 27 moves
def test_ray_plan_equals_serial(ray_local):
    cfg = load_terrain(resolve_obstacle("flat"))
    settings = planner_settings(9, max_steps=2)
    serial = plan_footsteps(cfg, DEFAULT_INITIAL, progress_heuristic, SerialExecutor(), width=2, settings=settings)
    with make_executor(2, backend="ray") as executor:
        on_ray = plan_footsteps(cfg, DEFAULT_INITIAL, progress_heuristic, executor, width=2, settings=settings)
    assert [a.index for a in on_ray.best.path] == [a.index for a in serial.best.path]
    assert on_ray.best.g == serial.best.g
    assert np.array_equal(on_ray.best.state.omega, serial.best.state.omega)
    assert on_ray.moves_simulated == serial.moves_simulated == 9 + 2 * 9


@pytest.mark.slow  # starts Ray, then 8 single-foot moves twice
def test_eval_lowlevel_on_ray_prints_what_the_local_backend_prints(ray_local, two_tasks: Path):
    args = ["eval-lowlevel", "--tasks", str(two_tasks), "--scenarios", "2"]
    local = runner.invoke(app, [*args, "--workers", "1"])
    on_ray = runner.invoke(app, [*args, "--backend", "ray"])  # --workers left out: the cluster's 2 CPUs
    assert local.exit_code == on_ray.exit_code == 0, on_ray.output
    assert on_ray.stdout == local.stdout and on_ray.stderr == ""


@pytest.mark.slow  # starts Ray, then one suite cell (a width-5 walk over flat ground and its replays) twice
def test_a_suite_on_ray_gives_the_local_results(ray_local, tmp_path: Path):
    suite = tmp_path / "one_cell.yaml"
    suite.write_text(ONE_CELL)
    local = SuiteRun(load_suite(suite), tmp_path / "local", SerialExecutor()).run()
    result = runner.invoke(app, ["bench-suite", "--suite", str(suite), "--backend", "ray", "--workers", "1", "--out", str(tmp_path / "ray")])
    assert result.exit_code == 0, result.output
    on_ray = json.loads((tmp_path / "ray" / "results.json").read_text())
    assert [timing_free(c) for c in on_ray["cells"]] == [timing_free(c) for c in local["cells"]]
    assert on_ray["cells"][0]["success"]


def timing_free(cell: dict) -> dict:
    return {k: v for k, v in cell.items() if k not in ("planning_wall_s", "cell_wall_s")}
