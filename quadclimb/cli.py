"""The `quadclimb` command line. Each command parses its options, calls one library function, and
prints. Bad input (a config or artifact that does not validate) is one line on stderr naming the
file, the key and what was expected, and exit code 2 — never a traceback."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated, Iterator, Optional

import typer

from quadclimb.artifacts import ArtifactError
from quadclimb.schema import ConfigError
from quadclimb.robot import PACKAGE_ROOT

app = typer.Typer(
    help="Learned quadruped obstacle negotiation on PyBullet (Lee, Shen, Yu, Singh, Ng).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_BAD_INPUT = 2

ObstacleOption = Annotated[
    str,
    typer.Option(
        "--obstacle",
        "-o",
        help="Terrain YAML: a path, or the name of a shipped obstacle (`step4cm` or `step4cm.yaml`).",
    ),
]


@contextlib.contextmanager
def bad_input_exits() -> Iterator[None]:
    """Turn a validation error into its one line and exit code 2."""
    try:
        yield
    except (ConfigError, ArtifactError) as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(EXIT_BAD_INPUT) from None


@app.command()
def check(
    files: Annotated[list[Path], typer.Argument(help="Config or artifact files to validate.")],
) -> None:
    """Validate config files (terrains, parameter files, task lists, ...) and say which are bad."""
    from quadclimb.checks import check_file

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
    out: Annotated[Path, typer.Option(help="PNG file to write.")] = Path("obstacle.png"),
    width: Annotated[int, typer.Option(help="Image width in pixels.", min=64, max=4096)] = 640,
    height: Annotated[int, typer.Option(help="Image height in pixels.", min=64, max=4096)] = 480,
) -> None:
    """Render a terrain with the robot standing at its start pose (headless TinyRenderer)."""
    from quadclimb.media import render_start_pose

    with bad_input_exits():
        written = render_start_pose(obstacle, out, width=width, height=height)
    typer.echo(f"wrote {written}")


CONFIGS = PACKAGE_ROOT / "configs"
DEFAULT_TASKS = CONFIGS / "lowlevel" / "tasks.yaml"
DEFAULT_HELDOUT = CONFIGS / "lowlevel" / "heldout.yaml"
DEFAULT_INITIAL_PARAMS = CONFIGS / "params" / "lowlevel_initial.yaml"
DEFAULT_PARAMS = CONFIGS / "params" / "lowlevel.yaml"
EXIT_INTERRUPTED = 130


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Treat SIGTERM (a kill, a CI timeout) like Ctrl-C while a long command runs, so its
    `finally` blocks run: the checkpoint already on disk stays, and the worker processes are
    shut down instead of being left running without their parent."""
    import signal

    def raise_interrupt(signum, frame):  # noqa: ARG001 - signal handler signature
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, raise_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _command_line(ctx: typer.Context) -> str:
    """The running command with every option spelled out, defaults included, so an artifact
    records exactly what made it (sys.argv would hide the defaults)."""
    import shlex

    words = ["quadclimb", ctx.info_name or ""]
    for param in ctx.command.params:
        opts = getattr(param, "opts", None)
        if not opts or not opts[0].startswith("-") or param.name not in ctx.params:
            continue  # arguments and unset parameters
        value = ctx.params[param.name]
        flag = max(opts, key=len)
        if getattr(param, "is_flag", False):
            if value:
                words.append(flag)
        elif value is not None:
            values = value if isinstance(value, (tuple, list)) else (value,)
            words += [flag, *(str(v) for v in values)]
    return shlex.join(words)


def _default_params() -> Path:
    """The shipped trained parameters, or the hand-set initial ones before any training."""
    return DEFAULT_PARAMS if DEFAULT_PARAMS.exists() else DEFAULT_INITIAL_PARAMS


@app.command("train-lowlevel")
def train_lowlevel(
    ctx: typer.Context,
    tasks: Annotated[Path, typer.Option(help="Single-foot training tasks (YAML).")] = DEFAULT_TASKS,
    initial: Annotated[Path, typer.Option(help="Parameters the search starts from.")] = DEFAULT_INITIAL_PARAMS,
    scenarios: Annotated[int, typer.Option(help="PEGASUS scenarios (frozen noise draws) per task.", min=1)] = 3,
    iterations: Annotated[int, typer.Option(help="Hill-climbing iterations.", min=0)] = 20,
    coords: Annotated[int, typer.Option(help="Parameters perturbed (+/-) per iteration.", min=1, max=20)] = 6,
    workers: Annotated[int, typer.Option(help="Worker processes for rollouts (results do not depend on it).", min=1)] = 1,
    seed: Annotated[int, typer.Option(help="Seeds the scenarios and the search's random choices.")] = 0,
    out: Annotated[Path, typer.Option(help="Final parameters; checkpoint and learning curve go beside it.")] = Path("runs/lowlevel.yaml"),
    resume: Annotated[bool, typer.Option(help="Continue from the checkpoint beside --out.")] = False,
    pitch_weight: Annotated[Optional[float], typer.Option(help="Override the initial file's pitch term (DESIGN.md deviation; 0 = paper).", min=0.0)] = None,
) -> None:
    """PEGASUS policy search over the 20 low-level parameters (paper section III-A)."""
    from quadclimb.lowlevel.policy_search import SearchSettings
    from quadclimb.lowlevel.training import TrainingRun, train

    settings = SearchSettings(iterations=iterations, coords_per_iteration=coords)
    run = TrainingRun(out)
    with bad_input_exits():
        with typer.progressbar(length=iterations, label="policy search", show_pos=True) as bar:

            def progress(state) -> None:
                bar.label = f"objective {state.objective:8.3f}  reached {100 * state.success_rate:5.1f}%"
                done = state.iteration - bar.pos
                if done > 0:
                    bar.update(done)

            try:
                with terminate_as_interrupt():
                    state = train(
                        tasks, initial, out, scenarios, seed, workers, settings, resume, pitch_weight, progress,
                        command=_command_line(ctx),
                    )
            except KeyboardInterrupt:
                typer.echo(f"\ninterrupted: finished iterations are kept in {run.checkpoint}; rerun with --resume", err=True)
                raise typer.Exit(EXIT_INTERRUPTED) from None
    typer.echo(f"objective {state.objective:.4f}, moves reached {100 * state.success_rate:.1f}% after {state.iteration} iterations")
    typer.echo(f"wrote {out}, {run.curve_csv}, {run.curve_png}")


@app.command("eval-lowlevel")
def eval_lowlevel(
    tasks: Annotated[Path, typer.Option(help="Single-foot tasks (YAML).")] = DEFAULT_HELDOUT,
    params: Annotated[Optional[Path], typer.Option(help="Parameter file (default: the shipped trained one).")] = None,
    scenarios: Annotated[int, typer.Option(help="Noise scenarios per task.", min=1)] = 5,
    seed: Annotated[int, typer.Option(help="Seeds the scenarios (use one the search did not).")] = 1000,
    workers: Annotated[int, typer.Option(help="Worker processes.", min=1)] = 1,
    pitch_weight: Annotated[Optional[float], typer.Option(help="Override the file's pitch term.", min=0.0)] = None,
) -> None:
    """Success rate and mean reward of a parameter file on a task set."""
    from quadclimb.lowlevel.params import ControllerParams, load_params
    from quadclimb.lowlevel.tasks import load_tasks
    from quadclimb.lowlevel.training import evaluate_params
    from quadclimb.parallel import make_executor

    with bad_input_exits():
        task_list = load_tasks(tasks)
        chosen = params or _default_params()
        p = load_params(chosen)
    if pitch_weight is not None:
        p = ControllerParams.from_vector(p.to_vector(), pitch_weight=pitch_weight)
    with make_executor(workers) as executor:
        summary = evaluate_params(p, task_list, scenarios, seed, executor)
    typer.echo(f"params {chosen} (pitch_weight {p.pitch_weight:g}) on {tasks}: {summary.tasks} tasks x {summary.scenarios} scenarios")
    typer.echo(f"reached {100 * summary.success_rate:.1f}%  mean reward {summary.mean_reward:.3f}  {summary.by_status}")
    for task, scenario, status in summary.failures:
        typer.echo(f"  failed: {task} (scenario {scenario}): {status}")


@app.command()
def move(
    obstacle: Annotated[Optional[str], typer.Option("--obstacle", "-o", help="Terrain: path or shipped name.")] = None,
    foot: Annotated[str, typer.Option(help="Moving foot: lf, rf, lr or rr.")] = "lf",
    goal: Annotated[tuple[float, float], typer.Option(help="Goal offset from the foot's start, dx dy (m).")] = (0.04, 0.0),
    body_x: Annotated[Optional[float], typer.Option(help="Body x at the start (m); default the terrain's start.")] = None,
    body_y: Annotated[Optional[float], typer.Option(help="Body y at the start (m).")] = None,
    tasks: Annotated[Optional[Path], typer.Option(help="Take the move from this task file instead...")] = None,
    task: Annotated[Optional[str], typer.Option(help="...the task of this name.")] = None,
    params: Annotated[Optional[Path], typer.Option(help="Parameter file (default: the shipped trained one).")] = None,
    noise_seed: Annotated[Optional[int], typer.Option(help="Run under this PEGASUS noise scenario's seed (default: no noise).")] = None,
    gif: Annotated[Optional[Path], typer.Option(help="Render the move to this GIF.")] = None,
) -> None:
    """Run one single-foot move and print its outcome and reward parts."""
    from quadclimb.lowlevel.inspect import describe_outcome, run_single_move

    with bad_input_exits():
        outcome, used_task = run_single_move(
            obstacle=obstacle, foot=foot, goal=goal, body_x=body_x, body_y=body_y, tasks=tasks, task=task,
            params=params or _default_params(), noise_seed=noise_seed, gif=gif,
        )
    typer.echo(describe_outcome(used_task, outcome))
    if gif is not None:
        typer.echo(f"wrote {gif}")
    if not outcome.reached:
        raise typer.Exit(1)


DEFAULT_LABELS = CONFIGS / "labels" / "step2_6cm.yaml"
DEFAULT_VALUE = CONFIGS / "params" / "value.yaml"


@app.command("label-footsteps")
def label_footsteps_command(
    ctx: typer.Context,
    obstacle: ObstacleOption = "step2_6cm",
    out: Annotated[Path, typer.Option(help="Labels file to write (YAML).")] = Path("labels.yaml"),
    params: Annotated[Optional[Path], typer.Option(help="Low-level parameters (default: the shipped ones).")] = None,
    hand_labels: Annotated[Optional[Path], typer.Option(help="Optimal placements given by hand (YAML) instead of searching.")] = None,
    width: Annotated[int, typer.Option(help="Beam width of the progress-only search for the demonstration.", min=1)] = 10,
    workers: Annotated[int, typer.Option(help="Worker processes for the simulated moves.", min=1)] = 1,
) -> None:
    """One successful footstep sequence plus simulated suboptimal alternatives (section IV-C)."""
    from quadclimb.highlevel.commands import run_label_footsteps

    with bad_input_exits():
        path, states, tuples = run_label_footsteps(
            obstacle, params or _default_params(), out, hand_labels, workers, width, _command_line(ctx), typer.echo
        )
    typer.echo(f"wrote {path}: {states} states, {tuples} (state, optimal, suboptimal) tuples")


@app.command("fit-value")
def fit_value_command(
    ctx: typer.Context,
    labels: Annotated[Path, typer.Option(help="Labels from label-footsteps.")] = DEFAULT_LABELS,
    method: Annotated[str, typer.Option(help="qp (eq. 10), bellman (eq. 9 only) or td (TD(0) on its own experience).")] = "qp",
    alpha: Annotated[float, typer.Option(help="Ridge weight on ||theta||^2 (standardised features).", min=0.0)] = 0.001,
    beta: Annotated[float, typer.Option(help="Weight of the squared Bellman error (0 = supervised only).", min=0.0)] = 1.0,
    gamma: Annotated[float, typer.Option(help="Discount factor.", min=0.0, max=0.9999)] = 0.9,
    out: Annotated[Path, typer.Option(help="Value weights to write (YAML).")] = Path("value.yaml"),
    td_episodes: Annotated[int, typer.Option(help="TD: episodes of random placements to learn from.", min=1)] = 20,
    td_epochs: Annotated[int, typer.Option(help="TD: passes over the experience.", min=1)] = 200,
    td_lr: Annotated[float, typer.Option(help="TD: step size (standardised features).", min=0.0)] = 0.01,
    seed: Annotated[int, typer.Option(help="TD: seeds the experience and the update order.")] = 0,
) -> None:
    """Learn the linear value function V(s) = theta . phi(s) (eq. 10, or a baseline)."""
    from quadclimb.highlevel.commands import run_fit_value
    from quadclimb.highlevel.value import ValueFitError

    with bad_input_exits():
        try:
            fit = run_fit_value(labels, method, alpha, beta, gamma, out, _command_line(ctx), td_episodes, td_epochs, td_lr, seed)
        except ValueFitError as error:
            raise ConfigError(labels, f"--method {method}", str(error)) from None
    delta = "n/a" if fit.delta is None else f"{fit.delta:.4g}"
    held = "n/a" if fit.n_satisfied is None else f"{fit.n_satisfied}/{fit.n_tuples}"
    rmse = "n/a" if fit.bellman_rmse is None else f"{fit.bellman_rmse:.4g}"
    typer.echo(f"method {fit.method}: margin delta {delta}, margin constraints holding {held}, Bellman RMSE {rmse}")
    typer.echo(f"wrote {out}")


@app.command()
def plan(
    ctx: typer.Context,
    obstacle: ObstacleOption,
    params: Annotated[Optional[Path], typer.Option(help="Low-level parameters (default: the shipped ones).")] = None,
    value: Annotated[Path, typer.Option(help="Value weights from fit-value.")] = DEFAULT_VALUE,
    beam_width: Annotated[int, typer.Option(help="Beam width (paper: 10).", min=1)] = 10,
    actions: Annotated[int, typer.Option(help="Placements per footstep (paper: 15).")] = 15,
    workers: Annotated[int, typer.Option(help="Worker processes expanding nodes.", min=1)] = 2,
    max_steps: Annotated[Optional[int], typer.Option(help="Footsteps before giving up.", min=1)] = None,
    greedy: Annotated[bool, typer.Option(help="One-step lookahead (eq. 7) instead of beam search.")] = False,
    out: Annotated[Optional[Path], typer.Option(help="Plan directory (default runs/plan-<obstacle>-<time>/).")] = None,
    gif: Annotated[bool, typer.Option(help="Also render climb.gif (an open-loop replay).")] = False,
) -> None:
    """Plan footsteps over an obstacle by beam search with the learned value function."""
    from quadclimb.highlevel.commands import run_plan

    def progress(depth, beam, best) -> None:
        typer.echo(f"depth {depth:2d}  beam {len(beam):2d}  best score {best.score:8.3f}  CG x {best.state.cg[0]:+.3f} m", err=True)

    with bad_input_exits():
        try:
            with terminate_as_interrupt():
                result, plan_json = run_plan(
                    obstacle, params or _default_params(), value, beam_width, actions, workers, max_steps, greedy, out, gif,
                    _command_line(ctx), on_depth=progress,
                )
        except KeyboardInterrupt:
            typer.echo("\ninterrupted: no plan written", err=True)
            raise typer.Exit(EXIT_INTERRUPTED) from None
    best = result.best
    sim_time = best.state.sim_time
    verdict = "reached the goal" if result.success else f"did not reach the goal ({result.search.stop_reason})"
    typer.echo(
        f"{verdict}: {len(best.path)} footsteps, {sim_time:.1f} s simulated, return {best.g:.2f}, "
        f"{result.moves_simulated} moves simulated in {result.wall_s:.1f} s"
    )
    typer.echo(f"wrote {plan_json.parent}")
    if not result.success:
        raise typer.Exit(1)


@app.command("bench-suite")
def bench_suite(
    suite: Annotated[Path, typer.Option(help="Suite file (configs/suites/*.yaml).")],
    workers: Annotated[int, typer.Option(help="Worker processes expanding the planners' nodes.", min=1)] = 2,
    out: Annotated[Optional[Path], typer.Option(help="Results directory (default results/<suite name>/).")] = None,
) -> None:
    """Run an experiment suite (obstacles x methods); finished cells are kept and skipped on rerun."""
    from quadclimb.experiments.report import write_report
    from quadclimb.experiments.runner import SuiteRun
    from quadclimb.experiments.suites import load_suite
    from quadclimb.parallel import make_executor

    with bad_input_exits():
        spec = load_suite(suite)
        out_dir = out or Path("results") / spec.name
        try:
            with terminate_as_interrupt(), make_executor(workers) as executor:
                run = SuiteRun(spec, out_dir, executor, say=lambda line: typer.echo(line, err=True))
                document = run.run()
        except KeyboardInterrupt:
            typer.echo(f"\ninterrupted: finished cells are kept in {out_dir}; rerun to continue", err=True)
            raise typer.Exit(EXIT_INTERRUPTED) from None
        write_report(out_dir)
    cells = document["cells"]
    typer.echo(f"{sum(c['success'] for c in cells)} of {len(cells)} cells climb; wrote {out_dir / 'results.json'}, results.md and plots")


@app.command()
def replay(
    plan_json: Annotated[Path, typer.Argument(help="plan.json written by `quadclimb plan`.")],
    obstacle: Annotated[Optional[str], typer.Option("--obstacle", "-o", help="Terrain to replay on (default: the plan's; must match its hash).")] = None,
    noise: Annotated[Optional[int], typer.Option("--noise", help="Replay under perturbed friction and servo noise drawn from this seed.")] = None,
    gif: Annotated[Optional[Path], typer.Option(help="Render the replay to this GIF.")] = None,
    mp4: Annotated[Optional[Path], typer.Option(help="Render the replay to this MP4.")] = None,
    fps: Annotated[Optional[float], typer.Option(help="Frames per second of the video (default: real time).", min=1.0)] = None,
    frame_every: Annotated[Optional[int], typer.Option(help="Control rows per video frame.", min=1)] = None,
    width: Annotated[int, typer.Option(help="Video width in pixels.", min=64, max=1920)] = 400,
    height: Annotated[int, typer.Option(help="Video height in pixels.", min=64, max=1080)] = 300,
) -> None:
    """Execute a plan's servo trajectory open-loop in a fresh simulator (paper footnote 11)."""
    from quadclimb.highlevel.replay import format_report, replay_plan_file
    from quadclimb.media import MediaDependencyError

    with bad_input_exits():
        try:
            result = replay_plan_file(plan_json, obstacle, noise, gif, mp4, fps, frame_every, width, height)
        except MediaDependencyError as error:
            raise ConfigError("<command line>", "--mp4", str(error)) from None
    typer.echo(format_report(result))
    if not result.success:
        raise typer.Exit(1)


def main() -> None:  # pragma: no cover - console entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
