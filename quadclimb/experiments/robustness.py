"""A suite's robustness runs (issue 12): each obstacle's nominal plan, replayed open-loop and
climbed closed-loop, in the noisy worlds of noise levels x seeds.

A suite file asks for them with a `robustness:` section (`suites.RobustnessSpec`):

```yaml
robustness:
  method: beam10              # the suite method whose cell is each obstacle's nominal plan,
                              # or one per level: {mild: robust_mild, hard: robust_hard}
  noise: [mild, hard]         # noise level names (configs/noise/) or files
  seeds: 10                   # seeds 1..10 (or an explicit list)
  modes: [open_loop, closed_loop]
```

One run is (obstacle, noise level, seed, mode). Both modes of one level and seed meet the same
world (`scenarios.draw_world_noise`: the moved boxes, friction, masses, torque caps, the servo
noise stream), so their rates compare seed by seed:
- `open_loop`: `replay.replay(world_noise=...)` of the nominal plan's servo targets (footnote 11's
  playback);
- `closed_loop`: `quadclimb execute` following the nominal plan (replanning when the robot
  drifts, a move fails or the plan ends short of the goal), with the shipped `ExecuteSettings`.
Where the planner found no climb in its own noise-free world, both modes count a failed run of
kind `no_plan` without simulating: the closed loop's replans search that same world with a
smaller beam and a 4-footstep horizon, and would only spend up to `max_moves` replans to fail.

Each run is written to `cells/<obstacle>__<method>/robustness/<level>__<mode>__seed<k>.json`
(atomically, by the worker that ran it; a closed-loop run's `execution.json` beside it in a
directory of that name, without its trajectory.npz, ~0.3 MB each, which
`quadclimb execute --obstacle <terrain> --noise <level> --seed <k> --plan <cell>/plan.json`
remakes bit for bit where `artifacts.blas_kernels` is the one recorded), with its `inputs` (the
nominal plan's hashes, the level file's, the seed, the mode, the execute settings, the
controller, the value, the BLAS kernels and numpy's SIMD code, the package version): a rerun
keeps every finished run whose inputs are today's and recomputes the rest, so the robustness
part of a suite resumes across sittings like its cells. Runs go through the
suite's executor one per worker (each with a serial executor for its replans): a run's record
does not depend on the number of workers (`execute`'s determinism).
"""

from __future__ import annotations

import json
import statistics
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from quadclimb import __version__
from quadclimb.artifacts import atomic_write_text, blas_kernels, provenance, sha256_file
from quadclimb.config import resolve_noise_level
from quadclimb.highlevel.execute import ExecuteSettings, execute, plan_settings
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.plan_io import check_terrain, load_plan
from quadclimb.highlevel.replay import replay
from quadclimb.highlevel.value import load_value
from quadclimb.lowlevel.params import load_params
from quadclimb.parallel import SerialExecutor
from quadclimb.scenarios import draw_world_noise, load_noise_level
from quadclimb.schema import read_data_file

MODES = ("open_loop", "closed_loop")
RUNS_DIR = "robustness"
EXECUTE_SETTINGS = ExecuteSettings()


@dataclass(frozen=True)
class RunJob:
    """One robustness run, as plain data a worker process can receive."""

    obstacle: str
    family: str
    level: str  # the level's name or path, as the suite names it
    seed: int
    mode: str  # one of MODES
    plan_json: str  # the nominal plan
    params_path: str
    value_path: str
    record_path: str  # where the run's record goes
    inputs: dict[str, Any]


def run_file(cell_directory: Path, level_name: str, mode: str, seed: int) -> Path:
    return cell_directory / RUNS_DIR / f"{level_name}__{mode}__seed{seed}.json"


def run_inputs(plan_json: Path, level: str, seed: int, mode: str, params_record: dict[str, Any],
               value_path: Path, execute_settings: ExecuteSettings = EXECUTE_SETTINGS) -> dict[str, Any]:
    """Everything that decides a run's result, as plain data (a closed-loop run runs with the
    `execute_settings` recorded here)."""
    plan = read_data_file(plan_json)
    return {
        "plan_sha256": sha256_file(plan_json),
        "trajectory_sha256": plan["trajectory_sha256"],
        "noise_level_sha256": sha256_file(resolve_noise_level(level)),
        "seed": int(seed),
        "mode": mode,
        "execute_settings": json.loads(json.dumps(asdict(execute_settings))) if mode == "closed_loop" else None,
        "params": params_record,
        "value_sha256": sha256_file(value_path) if mode == "closed_loop" else None,
        # The closed loop runs the controller, whose moves change with the BLAS kernels and numpy's
        # SIMD code in their last bits (`blas_kernels`); an open-loop replay sends recorded
        # targets to PyBullet only.
        "blas_kernels": blas_kernels() if mode == "closed_loop" else None,
        "package_version": __version__,
    }


def open_loop_failure_kind(reasons: list[str]) -> str:
    """The kind of an open-loop replay's failure from `success.climb_failures`' reasons, the
    gravest first: a non-foot touch (a fall, as the closed loop counts it), a tilt past the
    upright limit, a foot in the air, short of the goal."""
    text = " ".join(reasons)
    for marker, kind in (("non-foot link", "fall:non_foot_contact"), ("not below", "fall:tip_over"),
                         ("non-finite", "fall:numerical"), ("not touching", "not_standing"),
                         ("not beyond goal", "short_of_goal")):
        if marker in text:
            return kind
    return "not_climbed"


def run_one(job: RunJob) -> dict[str, Any]:
    """Run one robustness run in this process and write its record; returns the record."""
    start = time.perf_counter()
    plan = load_plan(job.plan_json)
    terrain = check_terrain(plan)
    level = load_noise_level(job.level)
    world_noise = draw_world_noise(level, job.seed, terrain)
    record: dict[str, Any] = {"obstacle": job.obstacle, "family": job.family, "noise": level.name, "seed": job.seed,
                              "mode": job.mode, "nominal_plan_success": plan.planned_success,
                              "world": world_noise.to_dict()}  # the same for both modes of a seed
    if not plan.planned_success:
        record.update(success=False, failure_kind="no_plan", reasons=["the nominal plan did not reach the goal"],
                      footsteps=0, replans=0, sim_time_s=0.0)
    elif job.mode == "open_loop":
        result = replay(plan, terrain, world_noise=world_noise)
        record.update(success=bool(result.success), failure_kind=None if result.success else open_loop_failure_kind(result.reasons),
                      reasons=result.reasons, footsteps=len(plan.document["footsteps"]), replans=0,
                      sim_time_s=round(result.sim_time_s, 3))
    else:
        params = load_params(Path(job.params_path))
        fit = load_value(Path(job.value_path), FEATURE_NAMES)
        out = Path(job.record_path).with_suffix("")
        with SerialExecutor() as executor:
            result = execute(terrain, params, fit.value, level, job.seed, out,
                             provenance(command=f"bench-suite robustness run {out.name}", seed=job.seed),
                             plan_settings(plan, fit.gamma), ExecuteSettings(**job.inputs["execute_settings"]), executor, plan)
        # The trajectory is remade by the same execute command (module docstring); the record stays.
        (out / "trajectory.npz").unlink(missing_ok=True)
        totals = result.record["totals"]
        record.update(success=bool(result.success), failure_kind=result.failure_kind, reasons=result.reasons,
                      footsteps=int(totals["footsteps_reached"]), replans=int(totals["replans"]),
                      replans_by_reason=totals["replans_by_reason"], sim_time_s=round(totals["sim_time_s"], 3),
                      execution=str(Path(RUNS_DIR) / out.name / "execution.json"))
    record["wall_s"] = round(time.perf_counter() - start, 2)
    record["inputs"] = job.inputs
    atomic_write_text(Path(job.record_path), json.dumps(record, indent=1) + "\n")
    return record


def load_run(path: Path, inputs: dict[str, Any]) -> tuple[dict[str, Any] | None, str | None]:
    """A finished run whose inputs are `inputs`, else (None, why it is recomputed or None)."""
    if not path.is_file():
        return None, None
    record = read_data_file(path)
    recorded = record.get("inputs", {})
    changed = [key for key, value in inputs.items() if recorded.get(key) != value and not _same_settings(key, recorded.get(key), value)]
    if changed:
        return None, ", ".join(changed) + " changed"
    return record, None


def _same_settings(key: str, recorded: Any, current: Any) -> bool:
    """Execute settings recorded before a field was added are read as the loop ran then
    (`ExecuteSettings.from_record`), so a new field whose value changes the runs stales them."""
    if key != "execute_settings" or not isinstance(recorded, dict) or not isinstance(current, dict):
        return False
    try:
        return ExecuteSettings.from_record(recorded) == ExecuteSettings(**current)
    except TypeError:  # a field today's settings do not have
        return False


def rates(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (family, mode, noise level): runs, climbs, failure kinds, medians of footsteps,
    replans and wall time of the climbs."""
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for r in runs:
        groups.setdefault((r["family"], r["mode"], r["noise"]), []).append(r)
    table = []
    for (family, mode, noise), group in groups.items():
        climbs = [r for r in group if r["success"]]
        kinds: dict[str, int] = {}
        for r in group:
            if not r["success"]:
                kinds[r["failure_kind"]] = kinds.get(r["failure_kind"], 0) + 1
        table.append({
            "family": family, "mode": mode, "noise": noise, "runs": len(group), "climbs": len(climbs),
            "obstacles": sorted({r["obstacle"] for r in group}),
            "failure_kinds": dict(sorted(kinds.items(), key=lambda kv: -kv[1])),
            "median_footsteps": _median([r["footsteps"] for r in climbs]),
            "median_replans": _median([r["replans"] for r in climbs]),
            "median_wall_s": _median([r["wall_s"] for r in climbs]),
        })
    return table


def _median(values: list[float]) -> float | None:
    return float(statistics.median(values)) if values else None


__all__ = ["MODES", "RunJob", "load_run", "open_loop_failure_kind", "rates", "run_file", "run_inputs", "run_one"]
