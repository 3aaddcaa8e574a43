"""Run a suite: every (obstacle, method) cell, resumable, into `results/<suite>/`.

Layout of the output directory:
- `terrains/<obstacle>.yaml`: every generated terrain, as run;
- `values/<label>.yaml`: value weights refitted for a method's `value:` entry;
- `cells/<obstacle>__<method>/`: the plan (plan.json, trajectory.npz, summary.md, climb.gif) and
  `cell.json`, the cell's metrics, written last and atomically: a cell with `cell.json` is
  finished and a rerun skips it; a killed cell has none and is recomputed;
- a finished cell records its `inputs`, everything that decides its result (`SuiteRun.inputs`:
  the terrain, the method, the low-level parameters, the value weights and the labels they were
  fitted from, the planner settings, the noisy replays asked for, the package version); a cell
  whose inputs differ from the run's is stale, and the run recomputes it and says which changed
  (`--fresh` recomputes every cell);
- `results.json` (`{"suite", "cells": [...], "max_height": ..., "robustness": ...}`), rewritten
  after every cell;
- with a `robustness:` section, each nominal cell's runs under noise in its `robustness/`
  directory (`experiments/robustness.py`), run after the cells, and their rates in results.json.
  A run interrupted there writes results.json from the runs finished on disk, with the number
  still to make (`runs_pending`), so a suite too long for one sitting has readable tables after
  each one; the same command continues it.

Cells run one after another; each plan expands its nodes in the suite's worker processes.
"""

from __future__ import annotations

import collections
import json
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

from quadclimb import __version__
from quadclimb.artifacts import atomic_write_text, provenance, sha256_file
from quadclimb.baselines.rrt import RRTSettings, rrt_plan
from quadclimb.config import dump_terrain, load_terrain
from quadclimb.experiments import robustness as rb
from quadclimb.experiments.suites import MethodSpec, ObstacleSpec, Suite, method_params_path, step_terrain
from quadclimb.highlevel.commands import run_fit_value, with_margins
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.mdp import PlannerSettings, failure_kinds
from quadclimb.highlevel.plan_io import check_terrain, load_plan, write_plan
from quadclimb.highlevel.planner import MARGIN_FALLBACK_ORDER, plan_footsteps
from quadclimb.highlevel.replay import render_plan_gif, replay
from quadclimb.highlevel.value import ValueFitError, load_value
from quadclimb.lowlevel.params import ControllerParams, load_params
from quadclimb.robot import PACKAGE_ROOT, load_robot, nominal_stance
from quadclimb.schema import ConfigError, read_data_file
from quadclimb.sim import SimSettings

CONFIGS = PACKAGE_ROOT / "configs"
SHIPPED_PARAMS = CONFIGS / "params" / "lowlevel.yaml"
SHIPPED_VALUE = CONFIGS / "params" / "value.yaml"
SHIPPED_LABELS = CONFIGS / "labels" / "step2_6cm.yaml"
CELL_FILE = "cell.json"


def cell_dir(out: Path, obstacle: str, method: str) -> Path:
    return out / "cells" / f"{obstacle}__{method}"


class SuiteRun:
    """One run of a suite into `out` with `executor` (from `quadclimb.parallel.make_executor`)."""

    def __init__(
        self,
        suite: Suite,
        out: Path,
        executor,
        say: Callable[[str], None] = lambda s: None,
        on_cell: Callable[[int, int], None] | None = None,
        exhaustive: bool = False,
        params_path: Path = SHIPPED_PARAMS,
        fresh: bool = False,
    ):
        """`exhaustive`: plan with `PlannerSettings.exhaustive()` (every placement simulated to
        its end, `bench-suite --no-screen`) instead of the default screened planner.
        `params_path`: the low-level parameters (default the shipped ones). `fresh`: recompute
        every cell and refit every value, whatever is on disk."""
        self.suite = suite
        self.exhaustive = exhaustive
        self.planner_kind = "exhaustive" if exhaustive else "screened"
        self.settings = PlannerSettings.exhaustive() if exhaustive else PlannerSettings()
        self.fresh = fresh
        self._refitted: set[Path] = set()  # values refitted by this run (--fresh refits each once)
        self.out = Path(out)
        self.executor = executor
        self.say = say
        self.on_cell = on_cell  # on_cell(cells done, cells in the suite), after each cell (progress bars)
        self.params_path = Path(params_path)
        self.params = load_params(self.params_path)
        self._method_params: dict[str, tuple[Path, ControllerParams]] = {}
        self.recomputed: list[tuple[str, str]] = []  # cells this run computed (not loaded)
        self.robustness_runs: list[dict[str, Any]] = []  # after `run`, with a robustness section
        self.robustness_pending = 0  # robustness runs still to make (an interrupted run, `report_only`)
        self.cells_pending = 0  # cells not finished (`report_only`)
        self.stale: dict[tuple[str, str], str] = {}  # cells found stale, and why

    # -- inputs ---------------------------------------------------------------------------
    def terrain_path(self, spec: ObstacleSpec) -> Path:
        if spec.path is not None:
            return spec.path
        path = self.out / "terrains" / f"{spec.name}.yaml"
        if not path.is_file():
            dump_terrain(spec.terrain, path)
        return path

    def value_path(self, method: MethodSpec) -> Path:
        if method.value is None:
            return SHIPPED_VALUE
        path = self.out / "values" / f"{method.value.label()}.yaml"
        if self._refit_needed(path):
            self._refitted.add(path)
            shipped = load_value(SHIPPED_VALUE, FEATURE_NAMES)
            path.parent.mkdir(parents=True, exist_ok=True)

            spec = method.value
            command = (f"quadclimb fit-value --labels {SHIPPED_LABELS.relative_to(PACKAGE_ROOT)} --method {spec.method} "
                       f"--alpha {shipped.alpha:g} --beta {spec.beta:g} --gamma {shipped.gamma:g}"
                       + (f" --td-lr {spec.lr:g}" if spec.method == "td" else "") + f" --out {path}")
            self.say(f"fitting value weights {spec.label()}")
            try:
                run_fit_value(SHIPPED_LABELS, spec.method, shipped.alpha, spec.beta, shipped.gamma, path, command, td_lr=spec.lr)
            except ValueFitError as error:
                index = [m.name for m in self.suite.methods].index(method.name)
                raise ConfigError(self.suite.path, f"methods[{index}].value", f"a value fit that succeeds ({error})") from None
        return path

    def _refit_needed(self, path: Path) -> bool:
        """A refitted value is redone when missing, fitted from labels other than today's, or
        (with `fresh`) not yet refitted by this run."""
        if not path.is_file() or (self.fresh and path not in self._refitted):
            return True
        labels = read_data_file(path).get("provenance", {}).get("configs", {}).get("labels", {})
        return labels.get("sha256") != sha256_file(SHIPPED_LABELS)

    def params_for(self, method: MethodSpec) -> tuple[Path, ControllerParams]:
        """The low-level parameter file `method` plans and executes with, and its parameters:
        the method's own `params:`, else the suite run's."""
        if method.params is None:
            return self.params_path, self.params
        if method.name not in self._method_params:
            path = method_params_path(method.params, self.suite.path)
            self._method_params[method.name] = (path, load_params(path))
        return self._method_params[method.name]

    # -- cells ----------------------------------------------------------------------------
    def inputs(self, obstacle: str, method_name: str) -> dict[str, Any]:
        """Everything that decides a cell's result, as plain data (compared with a finished
        cell's record). The value is keyed by its file (weights and feature scaling) and, for a
        method that refits one, by the labels too."""
        spec = self.suite.obstacle(obstacle)
        method = self.suite.method(method_name)
        inputs: dict[str, Any] = {
            "terrain_sha256": sha256_file(self.terrain_path(spec)),
            "method": _method_dict(method),
            "params": self.params_for(method)[1].to_record(),
            "planner_settings": json.loads(json.dumps(asdict(self.settings_for(method)))),
            "replay_noise_seeds": self.suite.replay_noise_seeds,
            "package_version": __version__,
        }
        if method.planner != "rrt":  # RRT grows its tree without a value
            value = SHIPPED_VALUE if method.value is None else self.out / "values" / f"{method.value.label()}.yaml"
            inputs["value_sha256"] = sha256_file(value) if value.is_file() else None
        if method.value is not None:
            inputs["labels_sha256"] = sha256_file(SHIPPED_LABELS)
        return inputs

    def load_cell(self, obstacle: str, method: str) -> dict[str, Any] | None:
        """The finished cell, or None if there is none or it is stale (`self.stale` says why)."""
        path = cell_dir(self.out, obstacle, method) / CELL_FILE
        if not path.is_file():
            return None
        if self.fresh:
            self.stale[(obstacle, method)] = "--fresh"
            return None
        cell = read_data_file(path)
        recorded = cell.get("inputs")
        if recorded is None:
            self.stale[(obstacle, method)] = "made before cells recorded their inputs"
            return None
        if self.suite.method(method).value is not None:
            self.value_path(self.suite.method(method))  # refit first if the labels changed
        changed = [key for key, value in self.inputs(obstacle, method).items()
                   if recorded.get(key) != value
                   and not (key == "planner_settings" and self._same_settings(recorded.get(key), self.suite.method(method)))]
        if changed == ["method"] and _same_but_fallback(recorded["method"], self.inputs(obstacle, method)["method"], cell):
            changed = []
        if changed:
            self.stale[(obstacle, method)] = ", ".join(changed) + " changed"
            return None
        if _gave_up_both_margins(cell) and cell.get("margin_fallback_order", 1) != MARGIN_FALLBACK_ORDER:
            self.stale[(obstacle, method)] = "planned when both robust margins were given up at once (before session 22)"
            return None
        return cell

    def settings_for(self, method: MethodSpec) -> PlannerSettings:
        """The planner settings of `method`'s cells: the suite run's, with the method's margins."""
        try:
            return with_margins(self.settings, method.clearance_m, method.edge_clearance_m, method.perturbed_worlds,
                                method.perturbed_noise, method.slip_tolerance_m)
        except ValueError:  # an edge clearance is a screen: not with the exhaustive planner
            index = [m.name for m in self.suite.methods].index(method.name)
            raise ConfigError(self.suite.path, f"methods[{index}].edge_clearance_m", "the screened planner (not --no-screen)") from None

    def _same_settings(self, recorded: Any, method: MethodSpec) -> bool:
        """Planner settings recorded before a field was added (so at its default) are today's."""
        try:
            return isinstance(recorded, dict) and PlannerSettings.from_dict(recorded) == self.settings_for(method)
        except (KeyError, TypeError):  # a field today's settings do not have
            return False

    def run_cell(self, obstacle: str, method_name: str, done: dict[tuple[str, str], dict]) -> dict[str, Any]:
        spec = self.suite.obstacle(obstacle)
        method = self.suite.method(method_name)
        terrain_path = self.terrain_path(spec)
        terrain = load_terrain(terrain_path)
        value_path = self.value_path(method)
        directory = cell_dir(self.out, obstacle, method_name)
        settings = self.settings_for(method)
        params_path, params = self.params_for(method)
        extra: dict[str, Any] = {}
        start = time.perf_counter()
        if method.planner == "rrt":
            budget = method.budget_s
            if budget is None:
                reference = done[(obstacle, method.budget_of)]
                budget = method.budget_factor * reference["planning_wall_s"]
            rrt = rrt_plan(terrain, params, self.executor, RRTSettings(budget_s=budget, max_expansions=10**9), settings)
            result = rrt.plan
            extra = {"budget_s": budget, "time_to_goal_s": rrt.time_to_goal_s, "rrt_tree_size": rrt.tree_size,
                     "rrt_expansions": rrt.expansions, "best_cg_x": rrt.best_cg_x, "stop_reason": rrt.stop_reason}
            moves = rrt.moves_simulated
        else:
            fit = load_value(value_path, FEATURE_NAMES)
            settings = replace(settings, gamma=fit.gamma)  # search with the value's own discount
            result = plan_footsteps(terrain, params, fit.value, self.executor, width=method.width, settings=settings,
                                    greedy=method.planner == "greedy", fallback_width=method.fallback_width)
            moves = result.moves_simulated
            extra = {"stop_reason": result.search.stop_reason, "widths_searched": list(result.widths_searched),
                     # a robust margin the planner gave up because no plan kept it (`plan_footsteps`)
                     "slip_fallback_from": result.slip_fallback_from, "perturbed_fallback_from": result.perturbed_fallback_from,
                     "margin_fallback_order": MARGIN_FALLBACK_ORDER,
                     # moves a search with a margin given up took over from the one before it
                     "moves_carried": result.moves_carried,
                     # reached moves the beam search never ran in the perturbed worlds (it could not take them)
                     "perturbed_unjudged": result.perturbed_unjudged}
        wall = time.perf_counter() - start
        command = f"quadclimb bench-suite --suite {self.suite.path} (cell {obstacle} x {method_name})"
        prov = provenance(command=command, seed=None, configs={"obstacle": terrain_path, "params": params_path, "value": value_path})
        plan_json = write_plan(result, directory, terrain, params, prov, SimSettings())
        cell = {
            "obstacle": obstacle,
            "family": spec.family,
            **spec.parameters,
            "method": method_name,
            "planner": method.planner,
            "width": method.width,
            "value": method.value.label() if method.value else "shipped",
            "success": bool(result.success),
            "planning_wall_s": round(wall, 2),
            "workers": getattr(self.executor, "workers", 1),
            "rollouts": int(moves),
            **extra,
            **self.plan_metrics(plan_json, result),
            "screening": self.planner_kind,
            "inputs": self.inputs(obstacle, method_name),
            "plan": str(plan_json.relative_to(self.out)),
        }
        if self.suite.gifs and cell["success"]:
            render_plan_gif(directory, plan_json)
            cell["gif"] = str((directory / "climb.gif").relative_to(self.out))
        cell["cell_wall_s"] = round(time.perf_counter() - start, 2)  # planning, replays and GIF
        atomic_write_text(directory / CELL_FILE, json.dumps(cell, indent=1) + "\n")
        self.recomputed.append((obstacle, method_name))
        return cell

    def plan_metrics(self, plan_json: Path, result) -> dict[str, Any]:
        """What the issue asks of every cell, from the plan and its open-loop replays."""
        plan = read_data_file(plan_json)
        steps = plan["footsteps"]
        margins = [s["min_support_margin_m"] for s in steps if s["min_support_margin_m"] is not None]
        metrics: dict[str, Any] = {
            "footsteps": len(steps),
            "sim_time_s": round(plan["totals"]["sim_time_s"], 3),
            "min_cg_margin_m": round(min(margins), 4) if margins else None,
            "failure_kind": None if result.success else failure_kind(result),
        }
        loaded = load_plan(plan_json)
        cfg = check_terrain(loaded)
        nominal = replay(loaded, cfg)
        metrics["max_torque_fraction"] = round(float(nominal.torque_fraction.max(initial=0.0)), 3)
        tilt = np.degrees(np.abs(nominal.rpy[:, :2])).max(initial=0.0) if len(nominal.rpy) else 0.0
        metrics["max_body_tilt_deg"] = round(float(tilt), 2)
        metrics["replay_success"] = bool(nominal.success) if result.success else False
        n = self.suite.replay_noise_seeds
        if result.success and n:
            ok = sum(replay(loaded, cfg, noise_seed=seed).success for seed in range(1, n + 1))
        else:
            ok = 0
        metrics["noisy_replays"] = n
        metrics["noisy_replay_successes"] = int(ok)
        return metrics

    # -- the whole suite ------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        self.out.mkdir(parents=True, exist_ok=True)
        done: dict[tuple[str, str], dict] = {}
        cells = list(self.suite.cells)
        for k, (obstacle, method) in enumerate(cells, 1):
            cell = self.load_cell(obstacle, method)
            if cell is not None:
                self.say(f"[{k}/{len(cells)}] {obstacle} x {method}: kept ({'climbs' if cell['success'] else 'no climb'})")
            else:
                why = self.stale.get((obstacle, method))
                self.say(f"[{k}/{len(cells)}] {obstacle} x {method}: " + (f"stale ({why}), " if why else "") + "planning ...")
                cell = self.run_cell(obstacle, method, done)
                self.say(f"[{k}/{len(cells)}] {obstacle} x {method}: {describe(cell)}")
            done[(obstacle, method)] = cell
            self.write_results(done)
            if self.on_cell is not None:
                self.on_cell(k, len(cells))
        max_height = self.max_height(done) if self.suite.max_height else None
        if self.suite.robustness is not None:
            try:
                self.robustness_runs = self.run_robustness(done)
            except KeyboardInterrupt:
                self.write_results(done, max_height)  # the runs finished so far (`run_robustness`)
                raise
        return self.write_results(done, max_height)

    def robustness_jobs(self, done: dict[tuple[str, str], dict]) -> tuple[list[dict[str, Any] | None], list[tuple[int, rb.RunJob]], int]:
        """The suite's robustness runs of the finished cells in `done`, in order: each run's kept
        record or None, the jobs that make the missing ones (index into the records, job), and
        how many runs belong to cells not in `done` (nothing to run them from yet)."""
        spec = self.suite.robustness
        runs: list[dict[str, Any] | None] = []
        jobs: list[tuple[int, rb.RunJob]] = []
        without_cell = 0
        stale: collections.Counter[str] = collections.Counter()
        for obstacle, method in self.suite.cells:
            if method not in spec.methods:
                continue
            levels = [level for level in spec.noise if spec.method_for(level) == method]
            if (obstacle, method) not in done:
                without_cell += len(levels) * len(spec.modes) * len(spec.seeds)
                continue
            directory = cell_dir(self.out, obstacle, method)
            plan_json = directory / "plan.json"
            value_path = self.value_path(self.suite.method(method))
            params_path, params = self.params_for(self.suite.method(method))
            for level in levels:
                for mode in spec.modes:
                    for seed in spec.seeds:
                        path = rb.run_file(directory, spec.level_name(level), mode, seed)
                        inputs = rb.run_inputs(plan_json, level, seed, mode, params.to_record(), value_path,
                                               spec.execute_settings())
                        record, why = (None, "--fresh") if self.fresh else rb.load_run(path, inputs)
                        if why:
                            stale[why] += 1
                        runs.append(record)
                        if record is None:
                            jobs.append((len(runs) - 1, rb.RunJob(obstacle, done[(obstacle, method)]["family"], level, seed, mode,
                                                                  str(plan_json), str(params_path), str(value_path),
                                                                  str(path), inputs)))
        # A level's runs before the next level's (the order changes no record): a sitting that is
        # interrupted leaves whole levels done, which the tables can be read by.
        jobs.sort(key=lambda job: list(spec.noise).index(job[1].level))
        for why, count in stale.items():
            self.say(f"robustness: {count} runs stale ({why})")
        return runs, jobs, without_cell

    def run_robustness(self, done: dict[tuple[str, str], dict]) -> list[dict[str, Any]]:
        """Every (obstacle, level, seed, mode) run of the suite's `robustness:` section, finished
        ones kept (`robustness.load_run`), the rest one per worker."""
        runs, jobs, _ = self.robustness_jobs(done)
        self.say(f"robustness: {len(runs) - len(jobs)} of {len(runs)} runs kept, running {len(jobs)} ...")
        if jobs:
            try:
                results = self.executor.map(rb.run_one, [job for _, job in jobs], chunksize=1,
                                            progress=lambda n: self.say(f"robustness: {n}/{len(jobs)} runs done") if n % 10 == 0 else None)
            except KeyboardInterrupt:
                # Each run wrote its record when it finished; those on disk are this sitting's work.
                for index, job in jobs:
                    runs[index] = rb.load_run(Path(job.record_path), job.inputs)[0]
                self._keep_runs_made(runs)
                raise
            for (index, _), record in zip(jobs, results):
                runs[index] = record
        return [r for r in runs if r is not None]

    def report_only(self) -> dict[str, Any]:
        """results.json from what is on disk, computing nothing (`bench-suite --report-only`):
        the finished cells, and the robustness runs finished from them; the cells and runs still
        to make are counted (`cells_pending`, `runs_pending`), so the tables of a suite made over
        several sittings can be read between them."""
        done = {}
        for obstacle, method in self.suite.cells:
            cell = self.load_cell(obstacle, method)
            if cell is not None:
                done[(obstacle, method)] = cell
        self.cells_pending = len(self.suite.cells) - len(done)
        if self.suite.robustness is not None:
            runs, _, without_cell = self.robustness_jobs(done)
            self._keep_runs_made(runs, without_cell)
        return self.write_results(done)

    def _keep_runs_made(self, runs: list[dict[str, Any] | None], without_cell: int = 0) -> None:
        """The records made (None: still to make) as the robustness section results.json gets."""
        self.robustness_runs = [r for r in runs if r is not None]
        self.robustness_pending = len(runs) - len(self.robustness_runs) + without_cell

    def max_height(self, done: dict[tuple[str, str], dict]) -> dict[str, Any]:
        """Bisection on the step height: the tallest step the shipped controller climbs with
        the given method, to within the tolerance. Each probe is a cell (kept on resume)."""
        mh = self.suite.max_height
        probes = []

        def climbs(height_cm: float) -> bool:
            terrain = step_terrain(height_cm)
            spec = ObstacleSpec(terrain["name"], "step", {"height_cm": height_cm}, terrain)
            if spec.name not in {o.name for o in self.suite.obstacles}:
                self.suite = _with_obstacle(self.suite, spec)
            cell = done.get((spec.name, mh.method)) or self.load_cell(spec.name, mh.method)
            if cell is None:
                why = self.stale.get((spec.name, mh.method))
                self.say(f"max height: probing {height_cm:g} cm" + (f" (stale: {why})" if why else "") + " ...")
                cell = self.run_cell(spec.name, mh.method, done)
            done[(spec.name, mh.method)] = cell
            probes.append({"height_cm": height_cm, "success": cell["success"]})
            return bool(cell["success"])

        low, high = mh.low_cm, mh.high_cm
        if not climbs(low):
            result = {"max_height_cm": None, "note": f"the {low:g} cm step is not climbed"}
        elif climbs(high):
            result = {"max_height_cm": high, "note": f"the {high:g} cm upper end is climbed too"}
        else:
            while high - low > mh.tolerance_cm + 1e-9:
                mid = round((low + high) / 2, 3)
                low, high = (mid, high) if climbs(mid) else (low, mid)
            result = {"max_height_cm": low, "first_failing_cm": high}
        stance = nominal_stance(load_robot())
        result.update({"method": mh.method, "tolerance_cm": mh.tolerance_cm, "probes": probes,
                       "standing_body_height_cm": round(100 * stance.body_height, 2)})
        return result

    def write_results(self, done: dict[tuple[str, str], dict], max_height: dict | None = None) -> dict[str, Any]:
        order = {c: i for i, c in enumerate(self.suite.cells)}
        cells = [done[c] for c in self.suite.cells if c in done]
        probes = [cell for key, cell in done.items() if key not in order]  # the max-height bisection's
        document = {"suite": self.suite.name, "suite_file": str(self.suite.path), "cells": cells,
                    # Wall time of the whole suite on this run's workers: the sum over its cells
                    # and probes, each measured when it was computed (a resumed run adds up the
                    # same way).
                    "wall_s": round(sum(c.get("cell_wall_s", 0.0) for c in cells + probes), 1),
                    # the worker counts the cells were computed with (a rerun may use others)
                    "workers": sorted({c.get("workers", getattr(self.executor, "workers", 1)) for c in cells + probes}),
                    "cells_pending": self.cells_pending}
        if max_height is not None:
            document["max_height"] = {**max_height, "cells": probes}
        if self.robustness_runs:
            spec = self.suite.robustness
            document["robustness"] = {"method": spec.method_record(), "noise": list(spec.noise), "seeds": list(spec.seeds),
                                      "modes": list(spec.modes), "execute": dict(spec.execute),
                                      "rates": rb.rates(self.robustness_runs),
                                      "wall_s": round(sum(r["wall_s"] for r in self.robustness_runs), 1),
                                      "runs_pending": self.robustness_pending,
                                      "runs": [{k: v for k, v in r.items() if k not in ("inputs", "reasons", "world")} for r in self.robustness_runs]}
        atomic_write_text(self.out / "results.json", json.dumps(document, indent=1) + "\n")
        return document


def failure_kind(result) -> str:
    """Why a search found no climb: how it stopped, and the commonest failure kind among the
    moves of the deepest depth where moves failed."""
    search = getattr(result, "search", None)
    if search is None:
        return "no plan"
    failures = search.failures
    if not failures:
        return search.stop_reason
    deepest = max(n.depth for n in failures)
    kinds = failure_kinds(failures, deepest)
    kind, count = kinds.most_common(1)[0]
    return f"{search.stop_reason}; at depth {deepest} {count} of {sum(kinds.values())} failed moves: {kind}"


def describe(cell: dict[str, Any]) -> str:
    if cell["success"]:
        return (f"climbs: {cell['footsteps']} footsteps, {cell['sim_time_s']:.1f} s simulated, planned in "
                f"{cell['planning_wall_s']:.0f} s; open-loop replays {cell['noisy_replay_successes']}/{cell['noisy_replays']} under noise")
    return f"no climb ({cell['failure_kind']}), {cell['planning_wall_s']:.0f} s"


def _method_dict(method: MethodSpec) -> dict[str, Any]:
    plain = json.loads(json.dumps(asdict(method)))
    for later in ("fallback_width", "clearance_m", "edge_clearance_m", "perturbed_worlds", "perturbed_noise", "slip_tolerance_m",
                  "params"):
        if plain[later] is None:
            del plain[later]  # as cells recorded methods before the option existed
    return plain


def _gave_up_both_margins(cell: dict[str, Any]) -> bool:
    """The cell's plan was found only without its slip tolerance and its perturbed worlds: the one
    plan `MARGIN_FALLBACK_ORDER` changes."""
    return cell.get("slip_fallback_from") is not None and cell.get("perturbed_fallback_from") is not None


def _same_but_fallback(recorded: dict[str, Any], now: dict[str, Any], cell: dict[str, Any]) -> bool:
    """A cell that reached the goal in its first search stays valid when only the method's
    fallback width changed: the fallback search runs only after a first search without a plan."""
    first_width = cell.get("widths_searched", [cell.get("width")])
    climbed_first = bool(cell.get("success")) and len(first_width) == 1

    def without_fallback(method: dict[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in method.items() if k != "fallback_width"}

    return climbed_first and without_fallback(recorded) == without_fallback(now)


def _with_obstacle(suite: Suite, spec: ObstacleSpec) -> Suite:
    return replace(suite, obstacles=suite.obstacles + (spec,))


__all__ = ["SuiteRun", "cell_dir", "describe", "failure_kind"]
