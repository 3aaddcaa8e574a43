"""The library side of `label-footsteps`, `fit-value` and `plan`: one function per command, so
the CLI only parses and prints."""

from __future__ import annotations

import contextlib
from dataclasses import asdict, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from quadclimb.artifacts import provenance
from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.labels import (
    label_footsteps,
    load_hand_labels,
    load_labels,
    save_labels,
)
from quadclimb.highlevel.mdp import FootstepMDP, PlannerSettings
from quadclimb.highlevel.plan_io import write_plan
from quadclimb.highlevel.planner import PlanInterrupted, PlanResult, plan_footsteps
from quadclimb.highlevel.replay import replay_plan_file
from quadclimb.highlevel.search import Node
from quadclimb.highlevel.value import (
    Transitions,
    ValueFit,
    fit_bellman_only,
    fit_qp,
    fit_td,
    load_value,
    save_value,
)
from quadclimb.lowlevel.params import ControllerParams, load_params
from quadclimb.parallel import Executor, make_executor
from quadclimb.resources import configs_dir, data_root
from quadclimb.scenarios import load_noise_level
from quadclimb.schema import ConfigError
from quadclimb.sim import SimSettings

# --actions N: the placement grid (len(stride_dx) x len(stride_dy)) for N placements.
ACTION_GRIDS: dict[int, tuple[tuple[float, ...], tuple[float, ...]]] = {
    15: ((-0.01, 0.01, 0.03, 0.05, 0.07), (-0.015, 0.0, 0.015)),
    9: ((0.01, 0.04, 0.07), (-0.015, 0.0, 0.015)),
    5: ((-0.01, 0.01, 0.03, 0.05, 0.07), (0.0,)),
    25: ((-0.01, 0.01, 0.03, 0.05, 0.07), (-0.03, -0.015, 0.0, 0.015, 0.03)),
}


def planner_settings(
    actions: int = 15,
    max_steps: int | None = None,
    gamma: float | None = None,
    exhaustive: bool = False,
    clearance: float | None = None,
    edge_clearance: float | None = None,
    perturbed_worlds: int | None = None,
    perturbed_noise: str | None = None,
    slip_tolerance: float | None = None,
) -> PlannerSettings:
    """The planner's settings from the command line's options; `exhaustive` (`--no-screen`):
    no screens, no lazy expansion, no early ends: every placement simulated to its end.
    `clearance` (m, `--clearance`) and `edge_clearance` (m, `--edge-clearance`, a screen, so not
    with `exhaustive`), `perturbed_worlds` and `perturbed_noise` (`--perturbed-worlds`,
    `--perturbed-noise`), `slip_tolerance` (m, `--slip-tolerance`): see `with_margins`."""
    if actions not in ACTION_GRIDS:
        raise ConfigError("<command line>", "--actions", f"one of {sorted(ACTION_GRIDS)} placements")
    dx, dy = ACTION_GRIDS[actions]
    base = PlannerSettings.exhaustive() if exhaustive else PlannerSettings()
    settings = replace(base, stride_dx=dx, stride_dy=dy)
    if max_steps is not None:
        settings = replace(settings, max_steps=max_steps)
    if gamma is not None:
        settings = replace(settings, gamma=gamma)
    try:
        return with_margins(settings, clearance, edge_clearance, perturbed_worlds, perturbed_noise, slip_tolerance)
    except ValueError:
        raise ConfigError("<command line>", "--edge-clearance", "the screened planner (it is a screen), not with --no-screen") from None


def with_margins(settings: PlannerSettings, clearance: float | None, edge_clearance: float | None,
                 perturbed_worlds: int | None = None, perturbed_noise: str | None = None,
                 slip_tolerance: float | None = None) -> PlannerSettings:
    """`settings` with a robust plan's margins (issue 12), None keeping the setting as it is:
    `clearance` m that every non-foot link keeps from the terrain in a planned move
    (`PlannerSettings.clearance_m`), `edge_clearance` m that a foothold keeps from a box's rim
    (the `on_edge` screen's `LookaheadSettings.edge_clearance`; needs the screens), and the
    perturbed copies of the world every move must also succeed in (`perturbed_worlds`, drawn from
    the noise level `perturbed_noise`, a name or file, read here so that a bad one is one
    ConfigError before anything is simulated), and `slip_tolerance` m that a support foot may
    drift in a planned move (`PlannerSettings.slip_tolerance_m`)."""
    if perturbed_noise is not None:
        load_noise_level(perturbed_noise)
        settings = replace(settings, perturbed_noise=str(perturbed_noise))
    if perturbed_worlds is not None:
        settings = replace(settings, perturbed_worlds=int(perturbed_worlds))
    if clearance is not None:
        settings = replace(settings, clearance_m=float(clearance))
    if slip_tolerance is not None:
        settings = replace(settings, slip_tolerance_m=float(slip_tolerance))
    if edge_clearance is not None:
        if settings.lookahead is None:
            raise ValueError("an edge clearance needs the screened planner (lookahead settings)")
        settings = replace(settings, lookahead=replace(settings.lookahead, edge_clearance=float(edge_clearance)))
    return settings


def run_label_footsteps(
    obstacle: str,
    params_path: Path,
    out: Path,
    hand_labels: Path | None,
    workers: int,
    beam_width: int,
    command: str,
    say: Callable[[str], None],
    executor: Executor | None = None,
    demo_max_stride: float | None = None,
) -> tuple[Path, int, int]:
    """Returns (labels file, distinct states, tuples). `beam_width`: the progress-only search
    that finds the demonstration, over strides up to `demo_max_stride` m (None: all);
    `say(text)` reports what is being done (a progress bar). `executor`: the caller's (kept
    open), else `make_executor(workers)` for this call."""
    path = resolve_obstacle(obstacle)
    terrain = load_terrain(path)
    params = load_params(params_path)
    hand = load_hand_labels(hand_labels) if hand_labels is not None else None
    settings = planner_settings()
    with _own_or(executor, workers) as running:
        labelled = label_footsteps(terrain, params, settings, running, width=beam_width, hand_steps=hand, on_progress=say,
                                   demo_max_stride=demo_max_stride)
    configs = {"obstacle": path, "params": params_path}
    if hand_labels is not None:
        configs["hand_labels"] = hand_labels
    prov = provenance(command=command, seed=None, configs=configs, planner_settings=_plain(settings),
                      demo_max_stride=demo_max_stride)
    save_labels(out, labelled, prov)
    return out, len(labelled), sum(len(s.suboptimal) for s in labelled)


@contextlib.contextmanager
def _own_or(executor: Executor | None, workers: int) -> Iterator[Executor]:
    """The caller's executor, left open; else one of `workers` processes, closed on the way out."""
    if executor is not None:
        yield executor
        return
    with make_executor(workers) as own:
        yield own


def _plain(settings: PlannerSettings) -> dict:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(settings).items()}


def gather_td_experience(
    obstacle: Path,
    params: ControllerParams,
    episodes: int,
    seed: int,
    settings: PlannerSettings,
    max_steps: int,
) -> Transitions:
    """Experience for the TD baseline without labels: episodes of uniformly random placements
    on the training terrain until a move fails, the goal is reached, or `max_steps`."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 31]))
    mdp = FootstepMDP(load_terrain(obstacle), params, settings)
    phi_s, rewards, phi_next, done = [], [], [], []
    try:
        for _ in range(episodes):
            state = mdp.root()
            for _step in range(max_steps):
                actions = mdp.actions(state)
                t = mdp.step(state, actions[int(rng.integers(len(actions)))])
                phi_s.append(mdp.features(state))
                rewards.append(t.reward)
                phi_next.append(mdp.features(t.state))
                done.append(bool(t.terminal))
                if t.terminal:
                    break
                state = t.state
    finally:
        mdp.close()
    return Transitions(np.array(phi_s), np.array(rewards), np.array(phi_next), np.array(done))


def run_fit_value(
    labels: Path,
    method: str,
    alpha: float,
    beta: float,
    gamma: float,
    out: Path,
    command: str,
    td_episodes: int = 20,
    td_epochs: int = 200,
    td_lr: float = 0.01,
    seed: int = 0,
) -> ValueFit:
    data, document = load_labels(labels)
    if method == "qp":
        fit = fit_qp(data, alpha=alpha, beta=beta, gamma=gamma)
    elif method == "bellman":
        fit = fit_bellman_only(data, alpha=alpha, gamma=gamma)
    elif method == "td":
        configs = document["provenance"].get("configs", {})
        obstacle = data_root() / configs["obstacle"]["path"] if "obstacle" in configs else resolve_obstacle("step2_6cm")
        params_path = data_root() / configs["params"]["path"] if "params" in configs else None
        params = load_params(params_path) if params_path and params_path.exists() else load_params(_shipped_params())
        experience = gather_td_experience(obstacle, params, td_episodes, seed, planner_settings(), 32)
        fit = fit_td(experience, gamma=gamma, alpha_lr=td_lr, epochs=td_epochs, rng=np.random.default_rng(seed), data=data)
    else:
        raise ConfigError("<command line>", "--method", "one of qp, bellman, td")
    prov = provenance(command=command, seed=seed, configs={"labels": labels})
    save_value(out, fit, FEATURE_NAMES, prov)
    return fit


def _shipped_params() -> Path:
    trained = configs_dir() / "params" / "lowlevel.yaml"
    return trained if trained.exists() else configs_dir() / "params" / "lowlevel_initial.yaml"


def default_plan_dir(obstacle: Path) -> Path:
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"plan-{obstacle.stem}-{stamp}"


def run_plan(
    obstacle: str,
    params_path: Path,
    value_path: Path,
    width: int,
    actions: int,
    workers: int,
    max_steps: int | None,
    greedy: bool,
    out: Path | None,
    gif: Path | None,
    command: str,
    on_depth: Callable[[int, tuple[Node, ...], Node], None] | None = None,
    on_moves: Callable[[int], None] | None = None,
    executor: Executor | None = None,
    exhaustive: bool = False,
    gamma: float | None = None,
    fallback_width: int | None = None,
    clearance: float | None = None,
    edge_clearance: float | None = None,
    perturbed_worlds: int | None = None,
    perturbed_noise: str | None = None,
    slip_tolerance: float | None = None,
) -> tuple[PlanResult, Path]:
    """Plan, write the plan directory (`out`, default `default_plan_dir`) and, with `gif`, render
    the plan's open-loop replay to that file. `on_depth` and `on_moves` as in `plan_footsteps`;
    `executor` the caller's (kept open), else `make_executor(workers)` for the search;
    `fallback_width` as in `plan_footsteps`; `clearance`, `edge_clearance`, `perturbed_worlds`,
    `perturbed_noise`, `slip_tolerance` as in `planner_settings`.

    Interrupted (KeyboardInterrupt, or SIGTERM made one by the CLI) once the search has started,
    it still writes the best plan so far, its `totals.stop_reason` "interrupted", then re-raises
    the `PlanInterrupted` with `kept` saying what it wrote (the line the CLI prints)."""
    path = resolve_obstacle(obstacle)
    terrain = load_terrain(path)
    params = load_params(params_path)
    fit = load_value(value_path, FEATURE_NAMES)
    # V̂ estimates a return discounted by the gamma it was fitted with: searching with another
    # mixes two horizons in every score, so an explicit --gamma must agree with it.
    if gamma is not None and gamma != fit.gamma:
        raise ConfigError("<command line>", "--gamma", f"the value's own gamma {fit.gamma:g} ({value_path}), or no --gamma")
    settings = planner_settings(actions, max_steps, gamma=fit.gamma, exhaustive=exhaustive, clearance=clearance,
                                edge_clearance=edge_clearance, perturbed_worlds=perturbed_worlds,
                                perturbed_noise=perturbed_noise, slip_tolerance=slip_tolerance)
    out_dir = out or default_plan_dir(path)

    def save(result: PlanResult) -> Path:
        prov = provenance(
            command=command,
            seed=None,
            configs={"obstacle": path, "params": params_path, "value": value_path},
            workers=workers,
        )
        return write_plan(result, out_dir, terrain, params, prov, SimSettings())

    try:
        with _own_or(executor, workers) as running:
            result = plan_footsteps(
                terrain, params, fit.value, running, width=width, settings=settings, greedy=greedy, on_depth=on_depth, on_moves=on_moves,
                fallback_width=fallback_width,
            )
    except PlanInterrupted as stop:
        partial = stop.result
        plan_json = save(partial)
        verdict = "reaches the goal" if partial.success else "does not reach the goal"
        stop.kept = (
            f"wrote the best plan so far to {plan_json} (footsteps: {len(partial.best.path)}, depths searched: "
            f"{partial.search.depth_reached}; it {verdict}; stop_reason interrupted)"
        )
        raise
    plan_json = save(result)
    if gif:
        replay_plan_file(plan_json, gif=gif, frame_every=8)
    return result, plan_json
