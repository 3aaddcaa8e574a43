"""The `quadclimb` command line. Each command parses its options, calls one library function, and
prints. The conventions every command follows (issue 9):

- shared options are spelled once, in `quadclimb.cli_options` (`--out/-o`, `--obstacle`,
  `--params`, `--gif PATH`, `--noise-seed`, `--workers`, `--backend`, `--ray-address`,
  `--beam-width`, `--quiet`); every command with `--workers` builds its executor with `_executor`;
- results go to stdout; progress bars (`quadclimb.progress`) and messages to stderr;
- bad input (a config or artifact that does not validate) is one line on stderr naming the
  file, the key and what was expected, and exit code 2, never a traceback;
- a long command interrupted by Ctrl-C or SIGTERM shuts its workers down, keeps what it
  finished, says so in one line and exits 130 (`interruptible`);
- an artifact records the command that made it with every option spelled out and no absolute
  path of a shipped file (`_command_line`).
"""

from __future__ import annotations

import contextlib
import os
import shlex
import signal
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, Iterator, Optional

import typer

from quadclimb.artifacts import ArtifactError
from quadclimb.checks import check_file
from quadclimb.cli_options import (
    DEFAULT_WORKERS,
    Backend,
    BackendOption,
    BeamWidthOption,
    ClearanceOption,
    EdgeClearanceOption,
    Estimator,
    GifOption,
    NoiseSeedOption,
    ObstacleOption,
    OptionalObstacleOption,
    OutOption,
    ParamsOption,
    PerturbedNoiseOption,
    PerturbedWorldsOption,
    QuietOption,
    RayAddressOption,
    ScenarioNoiseOption,
    SlipToleranceOption,
    SurfaceDistanceOption,
    WorkersOption,
)
from quadclimb.experiments.report import write_report
from quadclimb.experiments.runner import SuiteRun
from quadclimb.experiments.suites import load_suite
from quadclimb.highlevel.commands import planner_settings, run_fit_value, run_label_footsteps, run_plan
from quadclimb.highlevel.execute import ExecuteSettings, run_execute
from quadclimb.highlevel.planner import DEFAULT_FALLBACK_WIDTH
from quadclimb.highlevel.replay import format_report, replay_plan_file
from quadclimb.highlevel.value import ValueFitError
from quadclimb.lowlevel.inspect import describe_outcome, run_single_move
from quadclimb.lowlevel.params import load_params
from quadclimb.lowlevel.policy_search import SearchSettings
from quadclimb.lowlevel.tasks import load_tasks
from quadclimb.lowlevel.training import TrainingRun, evaluate_params, train
from quadclimb.media import MediaDependencyError, render_start_pose
from quadclimb.parallel import Executor, SerialExecutor, make_executor
from quadclimb.progress import progress_bars
from quadclimb.resources import configs_dir, repo_relative
from quadclimb.scenarios import load_noise_level
from quadclimb.schema import ConfigError

app = typer.Typer(
    help="Learned quadruped obstacle negotiation on PyBullet (Lee, Shen, Yu, Singh, Ng).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_FAILED = 1  # the command ran and its result is a failure (no climb, a fit that failed, ...)
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130

CONFIGS = configs_dir()
DEFAULT_TASKS = CONFIGS / "lowlevel" / "tasks.yaml"
DEFAULT_HELDOUT = CONFIGS / "lowlevel" / "heldout.yaml"
DEFAULT_INITIAL_PARAMS = CONFIGS / "params" / "lowlevel_initial.yaml"
DEFAULT_PARAMS = CONFIGS / "params" / "lowlevel.yaml"
DEFAULT_LABELS = CONFIGS / "labels" / "step2_6cm.yaml"
DEFAULT_VALUE = CONFIGS / "params" / "value.yaml"


@contextlib.contextmanager
def bad_input_exits() -> Iterator[None]:
    """Turn a validation error into its one line and exit code 2."""
    try:
        yield
    except (ConfigError, ArtifactError) as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(EXIT_BAD_INPUT) from None


def _raise_interrupt(signum: int, frame: Any) -> None:  # noqa: ARG001 - signal handler signature
    raise KeyboardInterrupt


@contextlib.contextmanager
def interruptible(kept: str) -> Iterator[None]:
    """Run a long command's work: SIGTERM (a kill, a CI timeout) is treated like Ctrl-C, so the
    work's `finally` and `with` blocks shut the worker processes down; either one then ends the
    command with one line saying what was kept and exit code 130. An interrupt that carries a
    `kept` attribute (the planner's partial plan, say) says that instead of `kept`."""
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield
    except KeyboardInterrupt as stop:
        typer.echo(f"interrupted: {getattr(stop, 'kept', None) or kept}", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    finally:
        signal.signal(signal.SIGTERM, previous)


def _spelled(value: Any) -> str:
    """An option value as the recorded command spells it: paths relative to the repository (or
    the working directory), so no artifact names this machine's folders for a shipped file."""
    if isinstance(value, Enum):
        return str(value.value)
    if isinstance(value, Path) or (isinstance(value, str) and os.path.isabs(value)):
        return repo_relative(value)
    return str(value)


def _source(ctx: typer.Context, name: str) -> str:
    """Where an option's value came from: "COMMANDLINE", "ENVIRONMENT", "DEFAULT", ..."""
    # By the enum member's name: typer vendors its own click (`typer._click`), which the package
    # must not import (and `pip install .` has no separate click to import).
    source = ctx.get_parameter_source(name)
    return "" if source is None else source.name


def _executor(ctx: typer.Context, workers: int, backend: Backend, ray_address: str | None) -> Executor:
    """The executor of --workers, --backend and --ray-address (a context manager). With --backend
    ray and no --workers, one Ray actor per CPU of the cluster: this machine's core count, the
    local default, says nothing about a cluster. Without Ray installed, or with no cluster at
    --ray-address, a ConfigError (one line, exit 2)."""
    if backend is Backend.ray:
        given = _source(ctx, "workers") in ("COMMANDLINE", "ENVIRONMENT")
        return make_executor(workers if given else None, backend="ray", address=ray_address)
    if ray_address is not None and _source(ctx, "ray_address") == "COMMANDLINE":  # RAY_ADDRESS alone is no mistake
        raise ConfigError("<command line>", "--ray-address", "--backend ray with it (the local backend joins no cluster)")
    return make_executor(workers)


def _command_line(ctx: typer.Context, executor: Executor | None = None) -> str:
    """The running command with every option spelled out, defaults included, so an artifact
    records exactly what made it (sys.argv would hide the defaults). Given the run's executor,
    --workers is the number it has (a Ray cluster's CPUs when --workers was left out); a
    --ray-address taken from RAY_ADDRESS is recorded only when the workers were Ray's."""
    resolved = dict(ctx.params)
    if executor is not None and "workers" in resolved:
        resolved["workers"] = executor.workers
    if resolved.get("backend") is not Backend.ray:
        resolved.pop("ray_address", None)
    words = ["quadclimb", ctx.info_name or ""]
    for param in ctx.command.params:
        opts = getattr(param, "opts", None)
        if not opts or not opts[0].startswith("-") or param.name not in resolved:
            continue  # arguments and unset parameters
        value = resolved[param.name]
        flag = max(opts, key=len)
        if getattr(param, "is_flag", False):
            if value:
                words.append(flag)
        elif value is not None:
            values = value if isinstance(value, (tuple, list)) else (value,)
            words += [flag, *(_spelled(v) for v in values)]
    return shlex.join(words)


def _default_params() -> Path:
    """The shipped trained parameters, or the hand-set initial ones before any training."""
    return DEFAULT_PARAMS if DEFAULT_PARAMS.exists() else DEFAULT_INITIAL_PARAMS


def _shipped(path: Path) -> str:
    """How `--help` shows a shipped default file: repository-relative."""
    return repo_relative(path)


@app.command()
def check(
    files: Annotated[list[Path], typer.Argument(help="Config or artifact files to validate.")],
) -> None:
    """Validate config files (terrains, parameter files, task lists, ...) and say which are bad."""
    bad = 0
    for path in files:
        try:
            summary = check_file(path)
        except (ConfigError, ArtifactError) as error:
            typer.echo(f"error: {error}", err=True)
            bad += 1
        else:
            typer.echo(f"ok: {path}: {summary}")
    if bad:
        raise typer.Exit(EXIT_BAD_INPUT)


@app.command()
def show(
    obstacle: ObstacleOption,
    out: OutOption = Path("obstacle.png"),
    width: Annotated[int, typer.Option(help="Image width in pixels.", min=64, max=4096)] = 640,
    height: Annotated[int, typer.Option(help="Image height in pixels.", min=64, max=4096)] = 480,
) -> None:
    """Render a terrain with the robot standing at its start pose (headless TinyRenderer).

    --out is the PNG file to write."""
    with bad_input_exits():
        written = render_start_pose(obstacle, out, width=width, height=height)
    typer.echo(f"wrote {written}")


@app.command("train-lowlevel")
def train_lowlevel(
    ctx: typer.Context,
    tasks: Annotated[Path, typer.Option(help="Single-foot training tasks (YAML).", show_default=_shipped(DEFAULT_TASKS))] = DEFAULT_TASKS,
    initial: Annotated[
        Path, typer.Option(help="Parameters the search starts from.", show_default=_shipped(DEFAULT_INITIAL_PARAMS))
    ] = DEFAULT_INITIAL_PARAMS,
    scenarios: Annotated[int, typer.Option(help="PEGASUS scenarios (frozen noise draws) per task.", min=1)] = 3,
    iterations: Annotated[int, typer.Option(help="Hill-climbing iterations.", min=0)] = 20,
    coords: Annotated[int, typer.Option(help="Parameters perturbed (+/-) per iteration.", min=1, max=20)] = 6,
    workers: WorkersOption = DEFAULT_WORKERS,
    backend: BackendOption = Backend.local,
    ray_address: RayAddressOption = None,
    seed: Annotated[int, typer.Option(help="Seeds the scenarios and the search's random choices.")] = 0,
    out: OutOption = Path("runs/lowlevel.yaml"),
    resume: Annotated[bool, typer.Option(help="Continue from the checkpoint beside --out.")] = False,
    pitch_weight: Annotated[
        Optional[float], typer.Option(help="Override the initial file's pitch term (DESIGN.md deviation; 0 = paper).", min=0.0)
    ] = None,
    surface_distance: SurfaceDistanceOption = None,
    scenario_noise: ScenarioNoiseOption = None,
    quiet: QuietOption = False,
) -> None:
    """PEGASUS policy search over the 20 low-level parameters (paper section III-A).

    --out is the final parameter file; its checkpoint and learning curve go beside it. An
    interrupted run keeps every finished iteration in the checkpoint (continue with --resume)."""
    settings = SearchSettings(iterations=iterations, coords_per_iteration=coords)
    run = TrainingRun(out)
    with interruptible(f"finished iterations are kept in {run.checkpoint}; rerun with --resume"), bad_input_exits():
        with progress_bars(quiet) as bars, _executor(ctx, workers, backend, ray_address) as executor:
            search = bars.add("iterations", total=iterations)
            rollouts = bars.add("rollouts")

            def on_iteration(state) -> None:
                search.update(completed=state.iteration)
                search.note(objective=f"objective {state.objective:.3f}", reached=f"reached {100 * state.success_rate:.1f}%")

            state = train(
                tasks,
                initial,
                out,
                scenarios,
                seed,
                executor.workers,
                settings,
                resume,
                pitch_weight,
                None if surface_distance is None else surface_distance.value,
                on_iteration,
                executor=executor,
                command=_command_line(ctx, executor),
                on_rollouts=rollouts,
                scenario_noise=scenario_noise,
            )
    typer.echo(f"objective {state.objective:.4f}, moves reached {100 * state.success_rate:.1f}% after {state.iteration} iterations")
    typer.echo(f"wrote {out}, {run.curve_csv}, {run.curve_png}")


@app.command("eval-lowlevel")
def eval_lowlevel(
    ctx: typer.Context,
    tasks: Annotated[Path, typer.Option(help="Single-foot tasks (YAML).", show_default=_shipped(DEFAULT_HELDOUT))] = DEFAULT_HELDOUT,
    params: ParamsOption = None,
    scenarios: Annotated[int, typer.Option(help="Noise scenarios per task.", min=1)] = 5,
    seed: Annotated[int, typer.Option(help="Seeds the scenarios (use one the search did not).")] = 1000,
    workers: WorkersOption = DEFAULT_WORKERS,
    backend: BackendOption = Backend.local,
    ray_address: RayAddressOption = None,
    pitch_weight: Annotated[Optional[float], typer.Option(help="Override the file's pitch term.", min=0.0)] = None,
    surface_distance: SurfaceDistanceOption = None,
    min_success: Annotated[float, typer.Option(help="Exit 1 when the fraction of moves reached is below this.", min=0.0, max=1.0)] = 0.0,
    scenario_noise: ScenarioNoiseOption = None,
    quiet: QuietOption = False,
) -> None:
    """Success rate and mean reward of a parameter file on a task set; exit 1 below --min-success."""
    chosen = params or _default_params()
    with interruptible("nothing to keep (eval-lowlevel writes no file); rerun it"), bad_input_exits():
        task_list = load_tasks(tasks)
        level = None if scenario_noise is None else load_noise_level(scenario_noise)
        controller_params = (
            load_params(chosen)
            .with_pitch_weight(pitch_weight)
            .with_surface_distance(None if surface_distance is None else surface_distance.value)
        )
        with progress_bars(quiet) as bars, _executor(ctx, workers, backend, ray_address) as executor:
            rollouts = bars.add("rollouts", total=len(task_list) * scenarios)
            summary = evaluate_params(controller_params, task_list, scenarios, seed, executor, rollouts, level)
    in_worlds = "" if level is None else f" in the worlds of noise level {level.name}"
    typer.echo(
        f"params {chosen} (pitch_weight {controller_params.pitch_weight:g}, surface distance {controller_params.surface_distance}) on {tasks}: {summary.tasks} tasks x {summary.scenarios} scenarios{in_worlds}"
    )
    typer.echo(f"reached {100 * summary.success_rate:.1f}%  mean reward {summary.mean_reward:.3f}  {summary.by_status}")
    for name, (reached, total) in summary.by_obstacle.items():
        typer.echo(f"  {name}: reached {reached}/{total} ({100 * reached / total:.1f}%)")
    for task, scenario, status in summary.failures:
        typer.echo(f"  failed: {task} (scenario {scenario}): {status}")
    if summary.success_rate < min_success:
        typer.echo(f"below --min-success: reached {100 * summary.success_rate:.1f}% < {100 * min_success:.1f}%")
        raise typer.Exit(EXIT_FAILED)


@app.command()
def move(
    obstacle: OptionalObstacleOption = None,
    foot: Annotated[str, typer.Option(help="Moving foot: lf, rf, lr or rr.")] = "lf",
    goal: Annotated[tuple[float, float], typer.Option(help="Goal offset from the foot's start, dx dy (m).")] = (0.04, 0.0),
    body_x: Annotated[Optional[float], typer.Option(help="Body x at the start (m); default the terrain's start.")] = None,
    body_y: Annotated[Optional[float], typer.Option(help="Body y at the start (m).")] = None,
    tasks: Annotated[Optional[Path], typer.Option(help="Take the move from this task file instead...")] = None,
    task: Annotated[Optional[str], typer.Option(help="...the task of this name.")] = None,
    params: ParamsOption = None,
    noise_seed: NoiseSeedOption = None,
    gif: GifOption = None,
) -> None:
    """Run one single-foot move and print its outcome and reward parts."""
    with bad_input_exits():
        outcome, used_task = run_single_move(
            obstacle=obstacle,
            foot=foot,
            goal=goal,
            body_x=body_x,
            body_y=body_y,
            tasks=tasks,
            task=task,
            params=params or _default_params(),
            noise_seed=noise_seed,
            gif=gif,
        )
    typer.echo(describe_outcome(used_task, outcome))
    if gif is not None:
        typer.echo(f"wrote {gif}")
    if not outcome.reached:
        raise typer.Exit(EXIT_FAILED)


@app.command("label-footsteps")
def label_footsteps_command(
    ctx: typer.Context,
    obstacle: ObstacleOption = "step2_6cm",
    out: OutOption = Path("labels.yaml"),
    params: ParamsOption = None,
    hand_labels: Annotated[Optional[Path], typer.Option(help="Optimal placements given by hand (YAML) instead of searching.")] = None,
    beam_width: BeamWidthOption = 10,
    demo_max_stride: Annotated[
        Optional[float], typer.Option(help="m: the demonstration search uses strides up to this (default: every placement).")
    ] = None,
    workers: WorkersOption = DEFAULT_WORKERS,
    backend: BackendOption = Backend.local,
    ray_address: RayAddressOption = None,
    quiet: QuietOption = False,
) -> None:
    """One successful footstep sequence plus simulated suboptimal alternatives (section IV-C).

    --out is the labels file (YAML); --beam-width the width of the progress-only search that
    finds the demonstration."""
    with interruptible("no labels written (the file is written once every state is labelled)"), bad_input_exits():
        with progress_bars(quiet) as bars, _executor(ctx, workers, backend, ray_address) as executor:
            path, states, tuples = run_label_footsteps(
                obstacle,
                params or _default_params(),
                out,
                hand_labels,
                executor.workers,
                beam_width,
                _command_line(ctx, executor),
                bars.add("labelling").describe,
                executor=executor,
                demo_max_stride=demo_max_stride,
            )
    typer.echo(f"wrote {path}: {states} states, {tuples} (state, optimal, suboptimal) tuples")


@app.command("fit-value")
def fit_value_command(
    ctx: typer.Context,
    labels: Annotated[Path, typer.Option(help="Labels from label-footsteps.", show_default=_shipped(DEFAULT_LABELS))] = DEFAULT_LABELS,
    method: Annotated[str, typer.Option(help="qp (eq. 10), bellman (eq. 9 only) or td (TD(0) on its own experience).")] = "qp",
    alpha: Annotated[float, typer.Option(help="Ridge weight on ||theta||^2 (standardised features).", min=0.0)] = 0.001,
    beta: Annotated[float, typer.Option(help="Weight of the squared Bellman error (0 = supervised only).", min=0.0)] = 1.0,
    gamma: Annotated[float, typer.Option(help="Discount factor.", min=0.0, max=0.9999)] = 0.9,
    out: OutOption = Path("value.yaml"),
    td_episodes: Annotated[int, typer.Option(help="TD: episodes of random placements to learn from.", min=1)] = 20,
    td_epochs: Annotated[int, typer.Option(help="TD: passes over the experience.", min=1)] = 200,
    td_lr: Annotated[float, typer.Option(help="TD: step size (standardised features).", min=0.0)] = 0.01,
    seed: Annotated[int, typer.Option(help="TD: seeds the experience and the update order.")] = 0,
) -> None:
    """Learn the linear value function V(s) = theta . phi(s) (eq. 10, or a baseline).

    --out is the value weights file (YAML). A fit the solver cannot make exits 1."""
    with interruptible("no value weights written"), bad_input_exits():
        try:
            fit = run_fit_value(labels, method, alpha, beta, gamma, out, _command_line(ctx), td_episodes, td_epochs, td_lr, seed)
        except ValueFitError as error:
            reason = " ".join(str(error).split())
            typer.echo(f"error: fit-value --method {method} on {labels}: the fit failed: {reason}", err=True)
            raise typer.Exit(EXIT_FAILED) from None
    delta = "n/a" if fit.delta is None else f"{fit.delta:.4g}"
    held = "n/a" if fit.n_satisfied is None else f"{fit.n_satisfied}/{fit.n_tuples}"
    rmse = "n/a" if fit.bellman_rmse is None else f"{fit.bellman_rmse:.4g}"
    typer.echo(f"method {fit.method}: margin delta {delta}, margin constraints holding {held}, Bellman RMSE {rmse}")
    typer.echo(f"wrote {out}")


@app.command()
def plan(
    ctx: typer.Context,
    obstacle: ObstacleOption,
    params: ParamsOption = None,
    value: Annotated[Path, typer.Option(help="Value weights from fit-value.", show_default=_shipped(DEFAULT_VALUE))] = DEFAULT_VALUE,
    beam_width: BeamWidthOption = 10,
    fallback_width: Annotated[
        int,
        typer.Option(help="If the beam search dead-ends (its beam empties without a plan to the goal), search again with this wider beam, reusing every "
                     "move simulated (0: never; the paper's planner).", min=0),
    ] = DEFAULT_FALLBACK_WIDTH,
    actions: Annotated[int, typer.Option(help="Placements per footstep (paper: 15).")] = 15,
    workers: WorkersOption = DEFAULT_WORKERS,
    backend: BackendOption = Backend.local,
    ray_address: RayAddressOption = None,
    max_steps: Annotated[Optional[int], typer.Option(help="Footsteps before giving up.", min=1)] = None,
    greedy: Annotated[bool, typer.Option(help="One-step lookahead (eq. 7) instead of beam search.")] = False,
    no_screen: Annotated[
        bool, typer.Option("--no-screen", help="Simulate every placement to its end (the paper's exhaustive planner).")
    ] = False,
    gamma: Annotated[
        Optional[float], typer.Option(help="Discount factor; the value's own (default) is the only one accepted.", min=0.0, max=1.0)
    ] = None,
    clearance: ClearanceOption = None,
    edge_clearance: EdgeClearanceOption = None,
    perturbed_worlds: PerturbedWorldsOption = None,
    perturbed_noise: PerturbedNoiseOption = None,
    slip_tolerance: SlipToleranceOption = None,
    out: OutOption = None,
    gif: GifOption = None,
    quiet: QuietOption = False,
) -> None:
    """Plan footsteps over an obstacle by beam search with the learned value function.

    By default placements the kinematics rule out are not simulated, the rest only while they
    can still enter the beam, and moves that cannot succeed end early; --no-screen simulates
    everything. --out is the plan directory (default runs/plan-<obstacle>-<time>/); --gif renders
    the plan's open-loop replay. Exit 1 when the goal is not reached. An interrupted search
    still writes its best plan so far, marked stop_reason "interrupted"."""
    with interruptible("no plan written (the search had not started)"), bad_input_exits():
        depths = planner_settings(actions, max_steps).max_steps
        with progress_bars(quiet) as bars, _executor(ctx, workers, backend, ray_address) as executor:
            search = bars.add("depth", total=depths)

            def on_depth(depth, beam, best) -> None:
                search.update(completed=depth)
                search.note(best=f"best CG x {best.state.cg[0]:+.3f} m")

            result, plan_json = run_plan(
                obstacle,
                params or _default_params(),
                value,
                beam_width,
                actions,
                executor.workers,
                max_steps,
                greedy,
                out,
                gif,
                _command_line(ctx, executor),
                on_depth=on_depth,
                on_moves=lambda moves: search.note(moves=f"{moves} moves simulated"),
                executor=executor,
                exhaustive=no_screen,
                gamma=gamma,
                fallback_width=fallback_width or None,
                clearance=clearance,
                edge_clearance=edge_clearance,
                perturbed_worlds=perturbed_worlds,
                perturbed_noise=perturbed_noise,
                slip_tolerance=slip_tolerance,
            )
    best = result.best
    verdict = "reached the goal" if result.success else f"did not reach the goal ({result.search.stop_reason})"
    if len(result.widths_searched) > 1:
        verdict += f" at beam width {result.width} (width {result.widths_searched[0]} dead-ended)"
    typer.echo(
        f"{verdict}: {len(best.path)} footsteps, {best.state.sim_time:.1f} s simulated, return {best.g:.2f}, "
        f"{result.moves_simulated} moves simulated in {result.wall_s:.1f} s"
    )
    typer.echo(f"wrote {plan_json.parent}" + ("" if gif is None else f" and {gif}"))
    if not result.success:
        raise typer.Exit(EXIT_FAILED)


@app.command("bench-suite")
def bench_suite(
    ctx: typer.Context,
    suite: Annotated[Path, typer.Option(help="Suite file (configs/suites/*.yaml).")],
    workers: WorkersOption = DEFAULT_WORKERS,
    backend: BackendOption = Backend.local,
    ray_address: RayAddressOption = None,
    params: ParamsOption = None,
    no_screen: Annotated[
        bool, typer.Option("--no-screen", help="Plan with the exhaustive planner (every placement simulated to its end).")
    ] = False,
    fresh: Annotated[bool, typer.Option("--fresh", help="Recompute every cell, whatever is finished on disk.")] = False,
    report_only: Annotated[
        bool, typer.Option("--report-only", help="Compute nothing: write results.json, results.md and plots from the "
                                                 "finished cells and runs on disk, counting those still to make.")
    ] = False,
    out: OutOption = None,
    quiet: QuietOption = False,
) -> None:
    """Run an experiment suite (obstacles x methods); finished cells are kept and skipped on rerun.

    A finished cell is kept only if everything that decides its result is as in this run
    (terrain, method, low-level parameters, value and labels, planner settings, noisy replays,
    package version); a stale one is recomputed and the run says what changed. --out is the
    results directory (default results/<suite name>/)."""
    with bad_input_exits():
        spec = load_suite(suite)
    out_dir = out or Path("results") / spec.name
    if report_only:
        with bad_input_exits():
            document = SuiteRun(spec, out_dir, SerialExecutor(), say=lambda line: typer.echo(line, err=True),
                                params_path=params or _default_params()).report_only()
        write_report(out_dir)
        runs = document.get("robustness", {})
        typer.echo(f"{len(document['cells'])} cells made, {document['cells_pending']} to make"
                   + (f"; {len(runs['runs'])} robustness runs made, {runs['runs_pending']} to make" if runs else "")
                   + f"; wrote {out_dir / 'results.json'}, results.md and plots")
        return
    with interruptible(f"finished cells are kept in {out_dir}; rerun to continue"), bad_input_exits():
        try:
            with progress_bars(quiet) as bars, _executor(ctx, workers, backend, ray_address) as executor:
                cells = bars.add("cells", total=len(spec.cells))
                document = SuiteRun(spec, out_dir, executor, say=lambda line: typer.echo(line, err=True), on_cell=cells,
                                    exhaustive=no_screen, params_path=params or _default_params(), fresh=fresh).run()
        except KeyboardInterrupt:
            if (out_dir / "results.json").is_file():  # the tables of what finished (`SuiteRun.run`)
                write_report(out_dir)
            raise
        write_report(out_dir)
    cells_done = document["cells"]
    typer.echo(
        f"{sum(c['success'] for c in cells_done)} of {len(cells_done)} cells climb; wrote {out_dir / 'results.json'}, results.md and plots"
    )


@app.command()
def replay(
    plan_json: Annotated[Path, typer.Argument(help="plan.json written by `quadclimb plan`.")],
    obstacle: OptionalObstacleOption = None,
    noise_seed: NoiseSeedOption = None,
    gif: GifOption = None,
    mp4: Annotated[Optional[Path], typer.Option(help="Render the replay to this MP4.")] = None,
    fps: Annotated[Optional[float], typer.Option(help="Frames per second of the video (default: real time).", min=1.0)] = None,
    frame_every: Annotated[Optional[int], typer.Option(help="Control rows per video frame.", min=1)] = None,
    width: Annotated[int, typer.Option(help="Video width in pixels.", min=64, max=1920)] = 400,
    height: Annotated[int, typer.Option(help="Video height in pixels.", min=64, max=1080)] = 300,
) -> None:
    """Execute a plan's servo trajectory open-loop in a fresh simulator (paper footnote 11).

    --obstacle replays on another copy of the plan's terrain (its sha256 must match); the
    default is the plan's own."""
    with bad_input_exits():
        try:
            result = replay_plan_file(plan_json, obstacle, noise_seed, gif, mp4, fps, frame_every, width, height)
        except MediaDependencyError as error:
            raise ConfigError("<command line>", "--mp4", str(error)) from None
    typer.echo(format_report(result))
    if not result.success:
        raise typer.Exit(EXIT_FAILED)


@app.command("execute")
def execute_command(
    ctx: typer.Context,
    obstacle: ObstacleOption,
    noise: Annotated[str, typer.Option(help="Noise level: a name (none, mild, hard) or a noise file (configs/noise/*.yaml).")],
    seed: Annotated[int, typer.Option(help="Seed of every draw of the noisy world.", min=0)],
    params: ParamsOption = None,
    value: Annotated[Path, typer.Option(help="Value weights from fit-value.", show_default=_shipped(DEFAULT_VALUE))] = DEFAULT_VALUE,
    plan: Annotated[
        Optional[Path], typer.Option("--plan", help="A nominal plan.json of this obstacle to follow (default: plan first).")
    ] = None,
    beam_width: BeamWidthOption = ExecuteSettings.plan_width,
    replan_width: Annotated[int, typer.Option(help="Beam width of a replan.", min=1)] = ExecuteSettings.replan_width,
    replan_horizon: Annotated[int, typer.Option(help="Footsteps a replan searches ahead.", min=1)] = ExecuteSettings.replan_horizon,
    replan_fallback_width: Annotated[
        int, typer.Option(help="A replan's wider beam, searched again when its first beam dies after a footstep (0: none).", min=0)
    ] = ExecuteSettings.replan_fallback_width or 0,
    replay_targets: Annotated[
        bool,
        typer.Option("--replay-targets/--controller-moves",
                     help="Make a planned footstep by sending the planner's servo targets (checked by the safety monitor and "
                     "the drift check after it), or by running the controller on the state estimate."),
    ] = ExecuteSettings.replay_targets,
    estimator: Annotated[
        Estimator,
        typer.Option(case_sensitive=False,
                     help="What the controller works from every control step: the leg odometry, its frame pulled toward the "
                     "sensors' readings, or each reading as it comes (at none the true state: a simulator check)."),
    ] = Estimator(ExecuteSettings.estimator),
    replan_stance_slack: Annotated[
        float,
        typer.Option(help="m: a replan may stretch the stance (foremost foot ahead of rearmost) at most this far past the "
                     "nominal plan's longest (1 m is in effect no limit; none with a --plan made without the screens).", min=0.0),
    ] = ExecuteSettings.replan_stance_slack_m,
    replan_rise_clearance: Annotated[
        Optional[float],
        typer.Option(help="m: how far a replan's foothold keeps from the foot of a riser (terrain higher than the "
                     "foothold), apart from a box's rim (default: the plan's --edge-clearance on both).", min=0.0),
    ] = ExecuteSettings.replan_rise_clearance_m,
    stuck_partner_back: Annotated[
        Optional[list[float]],
        typer.Option(help="m behind its nominal place (repeat for more): when a replan's foot can be placed nowhere, "
                     "mostly for want of support, the other foot at its end steps back this far first, if the foot "
                     "then moves (default: " + ", ".join(f"{-dx:g}" for dx in ExecuteSettings.stuck_partner_back_dx)
                     + "; --no-partner-back: never).", min=0.0),
    ] = None,
    no_partner_back: Annotated[
        bool, typer.Option("--no-partner-back", help="A stuck foot's partner never steps back (the loop before session 28).")
    ] = False,
    touch_map: Annotated[
        Optional[float],
        typer.Option(help="m: correct the planner's map by touch, moving a box's top to where the feet that landed on it "
                     f"measured it once they disagree with the map by more than this (default: {ExecuteSettings.touch_map_tolerance_m:g}; "
                     "--no-touch-map: the file's map throughout).", min=0.0),
    ] = None,
    no_touch_map: Annotated[
        bool, typer.Option("--no-touch-map", help="The planner's map stays the terrain file's (the loop before session 30).")
    ] = False,
    clearance: ClearanceOption = None,
    edge_clearance: EdgeClearanceOption = None,
    perturbed_worlds: PerturbedWorldsOption = None,
    perturbed_noise: PerturbedNoiseOption = None,
    slip_tolerance: SlipToleranceOption = None,
    workers: WorkersOption = DEFAULT_WORKERS,
    backend: BackendOption = Backend.local,
    ray_address: RayAddressOption = None,
    out: OutOption = None,
    gif: GifOption = None,
    quiet: QuietOption = False,
) -> None:
    """Climb closed-loop in a noisy world: the controller on the state estimate every control
    step (with --replay-targets, a planned footstep sends the planner's own servo targets
    instead), the next footstep from the estimated state reached (follow the plan, replan on
    drift or a failed move).

    --out is the run directory (default runs/execute-<obstacle>-<noise>-seed<seed>/), with
    execution.json, trajectory.npz and summary.md rewritten after every footstep; --gif renders
    the run with the planned footholds drawn (green: the nominal plan, orange: a replan). Exit 1
    when the robot does not climb (a fall, with its kind), 130 when interrupted (the footsteps
    done are kept). Replans search with the planner settings of the plan followed (--plan's
    file's, else those --clearance, --edge-clearance, --perturbed-worlds and --slip-tolerance give
    the nominal plan), each move judged by one simulation, not in the perturbed worlds, and with
    the planner's default 10 mm of support slip."""
    with interruptible("no execution record written (the run had not started)"), bad_input_exits():
        if any(not m > 0.0 for m in stuck_partner_back or ()):
            raise ConfigError("<command line>", "--stuck-partner-back", f"m > 0 behind the nominal place, got {stuck_partner_back}")
        if no_partner_back and stuck_partner_back:
            raise ConfigError("<command line>", "--no-partner-back", "no --stuck-partner-back with it")
        if no_partner_back:
            partner_back: tuple[float, ...] = ()
        elif stuck_partner_back:
            partner_back = tuple(-m for m in stuck_partner_back)
        else:
            partner_back = ExecuteSettings.stuck_partner_back_dx
        if no_touch_map and touch_map is not None:
            raise ConfigError("<command line>", "--no-touch-map", "no --touch-map with it")
        touch_map_tolerance = None if no_touch_map else ExecuteSettings.touch_map_tolerance_m if touch_map is None else touch_map
        settings = ExecuteSettings(plan_width=beam_width, replan_width=replan_width, replan_horizon=replan_horizon,
                                   replan_fallback_width=replan_fallback_width or None, replay_targets=replay_targets,
                                   estimator=estimator.value, replan_stance_slack_m=replan_stance_slack,
                                   replan_rise_clearance_m=replan_rise_clearance,
                                   stuck_partner_back_dx=partner_back, touch_map_tolerance_m=touch_map_tolerance)
        with progress_bars(quiet) as bars, _executor(ctx, workers, backend, ray_address) as executor:
            steps = bars.add("footsteps", total=settings.max_moves)
            result = run_execute(
                obstacle,
                noise,
                seed,
                params or _default_params(),
                value,
                _command_line(ctx, executor),
                executor,
                out=out,
                gif=gif,
                plan_json=plan,
                settings=settings,
                clearance=clearance,
                edge_clearance=edge_clearance,
                perturbed_worlds=perturbed_worlds,
                perturbed_noise=perturbed_noise,
                slip_tolerance=slip_tolerance,
                on_depth=lambda depth, beam, best: steps.note(plan=f"nominal plan depth {depth}"),
                on_footstep=lambda run: steps.update(completed=len(run.footsteps)),
            )
    t = result.record["totals"]
    verdict = "climbed" if result.success else f"did not climb ({result.failure_kind})"
    typer.echo(
        f"{verdict}: {t['footsteps']} footsteps ({t['footsteps_reached']} reached), {t['replans']} replans, "
        f"{t['sim_time_s']:.1f} s simulated, {result.wall_s:.1f} s wall of which {t['planning_wall_s']:.1f} s planning"
    )
    for reason in result.reasons:
        typer.echo(f"  - {reason}")
    typer.echo(f"wrote {result.out_dir}" + ("" if gif is None else f" and {gif}"))
    if not result.success:
        raise typer.Exit(EXIT_FAILED)


def main() -> None:  # pragma: no cover - console entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
