"""Experiment suites: which obstacles, which methods (paper section V and IV-C's comparisons).

A suite file (`configs/suites/*.yaml`):

```yaml
schema_version: 1
kind: bench_suite
name: paper                       # results go to results/<name>/ by default
obstacles:                        # each entry: a family with parameter lists, or one terrain
  - {family: step, height_cm: [0, 2, 4, 6]}
  - {family: angled_step, height_cm: 4, angle_deg: [-20, 20]}
  - {family: irregular_step, split_cm: [[6, 3], [3, 6]]}     # [right half, left half]
  - {family: four_heights, heights_cm: [[1.5, 3, 4.5]]}      # [near left, near right, far]
  - {obstacle: four_heights, methods: [beam2]}               # shipped name or path; `methods`
                                                             # limits which methods run on it
methods:
  - {name: beam10, planner: beam, width: 10}                 # shipped value weights
  - {name: beam10w30, planner: beam, width: 10, fallback_width: 30}   # width 30 if 10 dead-ends
  - {name: robust, planner: beam, width: 10, clearance_m: 0.005, edge_clearance_m: 0.012}   # margins
  - {name: beam2_beta0, planner: beam, width: 2, value: {method: qp, beta: 0}}
  - {name: beam10_hard, planner: beam, params: lowlevel_hard}  # another low-level controller
  - {name: greedy, planner: greedy}
  - {name: rrt, planner: rrt, budget: {factor: 10, of: beam10}}   # wall budget = 10 x that cell's
replay_noise_seeds: 10            # open-loop replays under noise per successful plan
gifs: false                       # render climb.gif for each success
max_height: {low_cm: 6, high_cm: 12, tolerance_cm: 0.5, method: beam10}   # optional bisection
robustness:                       # optional (issue 12; experiments/robustness.py)
  method: beam10                  # whose cell is each obstacle's nominal plan, or one per
                                  # level: {mild: robust_mild, hard: robust_hard}
  noise: [mild, hard]             # noise levels (configs/noise/ names or files)
  seeds: 10                       # seeds 1..10, or a list
  modes: [open_loop, closed_loop]
  execute: {slip_tolerance_m: 0.015, touchdown_guard: false}   # optional: the closed loop's
                                  # ExecuteSettings fields that differ from the shipped ones
```

`value:` refits eq. 10 on the shipped labels (`configs/labels/step2_6cm.yaml`) with the shipped
value's alpha and gamma and the given method (`qp` with any beta, `bellman`, `td` with step size
`lr`); the weights are saved with the results. `params:` plans (and executes, in `robustness:`)
with another low-level parameter file: a path relative to the suite file, or the name of a file
in `configs/params/` (default: the suite run's, the shipped `lowlevel.yaml`). Every error is one
`ConfigError` line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from quadclimb.artifacts import ArtifactError
from quadclimb.config import load_terrain, resolve_noise_level, resolve_obstacle, resolve_shipped_file
from quadclimb.highlevel.execute import ExecuteSettings
from quadclimb.lowlevel.params import load_params
from quadclimb.resources import configs_dir
from quadclimb.scenarios import load_noise_level
from quadclimb.schema import ConfigError, check_mapping, check_number, read_yaml_file

SUITE_KIND = "bench_suite"
SCHEMA_VERSION = 1
PLANNERS = ("beam", "greedy", "rrt")
VALUE_METHODS = ("qp", "bellman", "td")
FAMILIES = ("step", "angled_step", "irregular_step", "four_heights")

# Family geometry. The face of every step crosses y = 0 at x = FACE_X, as in the shipped terrains.
FACE_X = 0.10  # m
STEP_DEPTH = 0.30  # m, as the shipped steps
ANGLED_DEPTH = 0.40  # m: deeper, so the whole robot fits on top beyond the (further) goal
STEP_WIDTH = 0.80  # m
HALF_SPAN_Y = 0.132  # m: |y| of the feet at the nominal stance (+ a little)
GOAL_HALF_WIDTH = 0.219  # m: the goal line is past the face for every |y| up to this
# Four heights (Fig. 3d, configs/obstacles/four_heights.yaml): two blocks side by side ahead of
# the robot, x NEAR_X..FAR_X, and a third across the path behind them, x FAR_X..FAR_X + FAR_DEPTH,
# whose top holds the goal, FAR_GOAL_MARGIN past its face.
NEAR_X, FAR_X, FAR_DEPTH, FAR_GOAL_MARGIN = 0.10, 0.25, 0.30, 0.02  # m


@dataclass(frozen=True)
class ObstacleSpec:
    """One obstacle of a suite: a generated terrain (`terrain` dict, DESIGN.md format) or a file."""

    name: str
    family: str  # one of FAMILIES, or "file"
    parameters: dict[str, float]  # e.g. {"height_cm": 4.0}; empty for a file
    terrain: dict[str, Any] | None = None  # generated terrains
    path: Path | None = None  # terrain files
    methods: tuple[str, ...] | None = None  # None: every method of the suite


@dataclass(frozen=True)
class ValueSpec:
    method: str  # qp, bellman, td
    beta: float = 1.0
    lr: float = 0.002  # td: step size; fit_td wants lr x 28 features well below 1 (0.01 diverged)

    def label(self) -> str:
        if self.method == "qp":
            return f"qp_beta{self.beta:g}"
        return f"td_lr{self.lr:g}" if self.method == "td" else self.method


@dataclass(frozen=True)
class MethodSpec:
    name: str
    planner: str  # beam, greedy, rrt
    width: int = 10
    value: ValueSpec | None = None  # None: the shipped value weights
    fallback_width: int | None = None  # beam: search again this wide when `width` dead-ends
    clearance_m: float | None = None  # beam, greedy: a robust plan's margins (`commands.with_margins`);
    edge_clearance_m: float | None = None  # None: the planner's defaults
    perturbed_worlds: int | None = None  # beam, greedy: moves must also succeed in perturbed worlds
    perturbed_noise: str | None = None  # drawn from this noise level (`PlannerSettings.perturbed_worlds`)
    slip_tolerance_m: float | None = None  # beam, greedy: a planned move's support-foot drift limit
    budget_factor: float = 10.0  # rrt: wall budget = factor x the reference cell's planning time
    budget_of: str | None = None  # rrt: the method whose cell on the same obstacle is the reference
    budget_s: float | None = None  # rrt: or a fixed budget
    params: str | None = None  # a low-level parameter file as the suite names it (`method_params_path`)


@dataclass(frozen=True)
class MaxHeightSpec:
    low_cm: float
    high_cm: float
    tolerance_cm: float
    method: str


@dataclass(frozen=True)
class RobustnessSpec:
    level_methods: tuple[str, ...]  # per level of `noise`, the method whose cell is the nominal plan
    noise: tuple[str, ...]  # noise level names or paths
    seeds: tuple[int, ...]
    modes: tuple[str, ...]  # of ROBUSTNESS_MODES
    execute: tuple[tuple[str, Any], ...] = ()  # (field, value) of ExecuteSettings the closed loop changes

    def execute_settings(self) -> ExecuteSettings:
        """The closed loop's settings: the shipped ones with the suite's `execute:` changes."""
        return ExecuteSettings(**dict(self.execute))

    def level_name(self, level: str) -> str:
        """A level's name in run file names: the file's stem."""
        return Path(level).stem

    def method_for(self, level: str) -> str:
        """The method whose plans the runs of `level` (as `noise` names it) start from."""
        return self.level_methods[self.noise.index(level)]

    @property
    def methods(self) -> tuple[str, ...]:
        """The distinct nominal methods, in the order of their levels."""
        return tuple(dict.fromkeys(self.level_methods))

    def method_record(self) -> str | dict[str, str]:
        """As results.json records it: the one method, or {level name: method}."""
        if len(self.methods) == 1:
            return self.methods[0]
        return {self.level_name(level): method for level, method in zip(self.noise, self.level_methods)}


ROBUSTNESS_MODES = ("open_loop", "closed_loop")


@dataclass(frozen=True)
class Suite:
    name: str
    path: Path
    obstacles: tuple[ObstacleSpec, ...]
    methods: tuple[MethodSpec, ...]
    replay_noise_seeds: int = 10
    gifs: bool = False
    max_height: MaxHeightSpec | None = None
    description: str = ""
    cells: tuple[tuple[str, str], ...] = field(default=())  # (obstacle, method) in run order
    robustness: RobustnessSpec | None = None

    def method(self, name: str) -> MethodSpec:
        return next(m for m in self.methods if m.name == name)

    def obstacle(self, name: str) -> ObstacleSpec:
        return next(o for o in self.obstacles if o.name == name)


# ---------------------------------------------------------------------------------------------
# Terrain families


def _cm(value: float) -> str:
    return f"{value:g}".replace(".", "_").replace("-", "m")


def _terrain(name: str, description: str, boxes: list[dict[str, Any]], start_x: float = 0.0, goal_x: float = 0.12) -> dict[str, Any]:
    return {"name": name, "description": description, "start": {"x": start_x, "y": 0.0, "yaw_deg": 0.0},
            "goal": {"x": goal_x}, "friction": 1.0, "boxes": boxes}


def step_terrain(height_cm: float) -> dict[str, Any]:
    """A straight step across the path (0 cm: flat ground with the same start and goal)."""
    h = height_cm / 100.0
    boxes = [] if h <= 0 else [{
        "name": "step", "center": [FACE_X + STEP_DEPTH / 2, 0.0, h / 2], "size": [STEP_DEPTH, STEP_WIDTH, h], "yaw_deg": 0.0,
    }]
    return _terrain(f"step{_cm(height_cm)}cm", f"A {height_cm:g} cm step across the path, face at x = {FACE_X} m (generated).", boxes)


def angled_step_terrain(height_cm: float, angle_deg: float) -> dict[str, Any]:
    """A step yawed by `angle_deg` (positive: the face is nearer on the left); its face crosses
    y = 0 at x = FACE_X. The robot starts far enough back that its nearer front foot is ~2.7 cm
    from the face, and the goal line lies past the face for every |y| <= 0.219 m."""
    h, a = height_cm / 100.0, math.radians(angle_deg)
    nearest_face_x = FACE_X - HALF_SPAN_Y * abs(math.tan(a))
    start_x = min(0.0, round(nearest_face_x - 0.102, 3))
    goal_x = round(FACE_X + GOAL_HALF_WIDTH * abs(math.tan(a)), 3)
    half = ANGLED_DEPTH / 2
    center = [FACE_X + half * math.cos(a), half * math.sin(a), h / 2]
    box = {"name": "step", "center": [round(v, 6) for v in center], "size": [ANGLED_DEPTH, STEP_WIDTH, h], "yaw_deg": float(angle_deg)}
    return _terrain(f"angled_step{_cm(height_cm)}cm_{_cm(angle_deg)}deg",
                    f"A {height_cm:g} cm step yawed {angle_deg:g} deg; face through (x = {FACE_X}, y = 0) (generated).", [box],
                    start_x=start_x, goal_x=max(goal_x, 0.12))


def irregular_step_terrain(right_cm: float, left_cm: float) -> dict[str, Any]:
    """A step whose right half (y < 0) and left half (y > 0) have different heights (Fig. 4)."""
    boxes = []
    for side, height_cm, sign in (("right", right_cm, -1.0), ("left", left_cm, 1.0)):
        h = height_cm / 100.0
        if h > 0:
            boxes.append({"name": f"{side}_{_cm(height_cm)}cm", "center": [FACE_X + STEP_DEPTH / 2, sign * STEP_WIDTH / 4, h / 2],
                          "size": [STEP_DEPTH, STEP_WIDTH / 2, h], "yaw_deg": 0.0})
    return _terrain(f"irregular_{_cm(right_cm)}_{_cm(left_cm)}",
                    f"An irregular step: {right_cm:g} cm on the right half, {left_cm:g} cm on the left (generated).", boxes)


def four_heights_terrain(left_cm: float, right_cm: float, far_cm: float) -> dict[str, Any]:
    """The four-height obstacle with other heights: ground, a block ahead-left and one
    ahead-right (x 0.10..0.25, each half the width), a block across the path behind them
    (x 0.25..0.55) with the goal 2 cm onto it. (1.5, 3, 4.5) is the shipped `four_heights`."""
    boxes = []
    for name, height_cm, sign in (("left", left_cm, 1.0), ("right", right_cm, -1.0)):
        h = height_cm / 100.0
        if h > 0:
            boxes.append({"name": f"{name}_{_cm(height_cm)}cm", "center": [(NEAR_X + FAR_X) / 2, sign * STEP_WIDTH / 4, h / 2],
                          "size": [FAR_X - NEAR_X, STEP_WIDTH / 2, h], "yaw_deg": 0.0})
    h = far_cm / 100.0
    boxes.append({"name": f"far_{_cm(far_cm)}cm", "center": [FAR_X + FAR_DEPTH / 2, 0.0, h / 2],
                  "size": [FAR_DEPTH, STEP_WIDTH, h], "yaw_deg": 0.0})
    return _terrain(f"four_heights_{_cm(left_cm)}_{_cm(right_cm)}_{_cm(far_cm)}",
                    f"Four heights: ground, {left_cm:g} cm ahead-left, {right_cm:g} cm ahead-right, {far_cm:g} cm behind them (generated).",
                    boxes, goal_x=FAR_X + FAR_GOAL_MARGIN)


# ---------------------------------------------------------------------------------------------
# Reading a suite file


def _number_list(value: Any, file: Path, key: str, low: float, high: float) -> list[float]:
    values = value if isinstance(value, list) else [value]
    if not values:
        raise ConfigError(file, key, "a number or a non-empty list of numbers")
    return [check_number(v, file, f"{key}[{i}]", low, high) for i, v in enumerate(values)]


def _height_lists(entry: dict, name: str, parts: tuple[str, ...], file: Path, key: str) -> list[tuple[float, ...]]:
    """`entry[name]`: a non-empty list of lists of len(parts) heights in cm, each 0-12."""
    value = entry.get(name)
    what = f"[{', '.join(parts)}] heights in cm"
    if not isinstance(value, list) or not value:
        raise ConfigError(file, f"{key}.{name}", f"a list of {what}")
    out = []
    for i, item in enumerate(value):
        if not isinstance(item, list) or len(item) != len(parts):
            raise ConfigError(file, f"{key}.{name}[{i}]", f"{len(parts)} {what}, got {item!r}")
        out.append(tuple(check_number(v, file, f"{key}.{name}[{i}]", 0.0, 12.0) for v in item))
    return out


def _obstacles(entry: Any, index: int, file: Path) -> list[ObstacleSpec]:
    key = f"obstacles[{index}]"
    entry = check_mapping(entry, file, key, {"family", "obstacle", "height_cm", "angle_deg", "split_cm", "heights_cm", "methods"})
    methods = None
    if "methods" in entry:
        if not isinstance(entry["methods"], list) or not all(isinstance(m, str) for m in entry["methods"]):
            raise ConfigError(file, f"{key}.methods", "a list of method names")
        methods = tuple(entry["methods"])
    if "obstacle" in entry:
        if "family" in entry:
            raise ConfigError(file, f"{key}.family", "either family or obstacle, not both")
        try:
            path = resolve_obstacle(str(entry["obstacle"])) if not (file.parent / str(entry["obstacle"])).is_file() \
                else (file.parent / str(entry["obstacle"])).resolve()
        except ConfigError as error:
            raise ConfigError(file, f"{key}.obstacle", error.expected) from None

        return [ObstacleSpec(load_terrain(path).name, "file", {}, path=path, methods=methods)]
    family = entry.get("family")
    if family not in FAMILIES:
        raise ConfigError(file, f"{key}.family", f"one of {list(FAMILIES)} (or an `obstacle:` entry), got {family!r}")
    specs = []
    if family == "step":
        for h in _number_list(entry.get("height_cm"), file, f"{key}.height_cm", 0.0, 12.0):
            specs.append(ObstacleSpec("", family, {"height_cm": h}, step_terrain(h), methods=methods))
    elif family == "angled_step":
        for h in _number_list(entry.get("height_cm"), file, f"{key}.height_cm", 0.5, 12.0):
            for a in _number_list(entry.get("angle_deg"), file, f"{key}.angle_deg", -45.0, 45.0):
                specs.append(ObstacleSpec("", family, {"height_cm": h, "angle_deg": a}, angled_step_terrain(h, a), methods=methods))
    elif family == "four_heights":
        for i, (left, right, far) in enumerate(_height_lists(entry, "heights_cm", ("near left", "near right", "far"), file, key)):
            if far <= 0:
                raise ConfigError(file, f"{key}.heights_cm[{i}]", "a far block higher than 0 cm (the goal is on it)")
            specs.append(ObstacleSpec("", family, {"left_cm": left, "right_cm": right, "far_cm": far},
                                      four_heights_terrain(left, right, far), methods=methods))
    else:
        for r, l_ in _height_lists(entry, "split_cm", ("right", "left"), file, key):
            specs.append(ObstacleSpec("", family, {"right_cm": r, "left_cm": l_}, irregular_step_terrain(r, l_), methods=methods))
    return [ObstacleSpec(s.terrain["name"], s.family, s.parameters, s.terrain, methods=s.methods) for s in specs]


def method_params_path(params: str, suite_file: Path) -> Path:
    """The low-level parameter file a method's `params:` names: a path relative to the suite
    file, else the name of a file in `configs/params/` (`lowlevel_hard` or `lowlevel_hard.yaml`).
    Raises ConfigError(params, "params", ...) listing the shipped files when neither exists."""
    beside = suite_file.parent / params
    if beside.is_file():
        return beside.resolve()
    return resolve_shipped_file(params, configs_dir() / "params", "params", "low-level parameter file",
                                "shipped parameter file name")


def _method(entry: Any, index: int, file: Path) -> MethodSpec:
    key = f"methods[{index}]"
    entry = check_mapping(entry, file, key, {"name", "planner", "width", "fallback_width", "value", "budget", "clearance_m",
                                             "edge_clearance_m", "perturbed_worlds", "perturbed_noise", "slip_tolerance_m",
                                             "params"})
    name = entry.get("name")
    if not isinstance(name, str) or not name or "/" in name:
        raise ConfigError(file, f"{key}.name", f"a method name (no '/'), got {name!r}")
    planner = entry.get("planner")
    if planner not in PLANNERS:
        raise ConfigError(file, f"{key}.planner", f"one of {list(PLANNERS)}, got {planner!r}")
    width = entry.get("width", 10)
    if isinstance(width, bool) or not isinstance(width, int) or width < 1:
        raise ConfigError(file, f"{key}.width", f"a positive integer, got {width!r}")
    value = None
    if "value" in entry:
        v = check_mapping(entry["value"], file, f"{key}.value", {"method", "beta", "lr"})
        if v.get("method") not in VALUE_METHODS:
            raise ConfigError(file, f"{key}.value.method", f"one of {list(VALUE_METHODS)}, got {v.get('method')!r}")
        value = ValueSpec(v["method"], check_number(v.get("beta", 1.0), file, f"{key}.value.beta", 0.0, 1e6),
                          check_number(v.get("lr", ValueSpec.lr), file, f"{key}.value.lr", 1e-9, 1.0))
    fallback = entry.get("fallback_width")
    if fallback is not None and (planner != "beam" or isinstance(fallback, bool) or not isinstance(fallback, int) or fallback <= width):
        raise ConfigError(file, f"{key}.fallback_width", f"with planner beam, an integer wider than width {width}, got {fallback!r}")
    margins = {}
    for margin in ("clearance_m", "edge_clearance_m", "perturbed_worlds", "perturbed_noise", "slip_tolerance_m"):
        if margin in entry and planner == "rrt":
            raise ConfigError(file, f"{key}.{margin}", "no value with planner rrt (a margin of the beam and greedy planners)")
    for margin in ("clearance_m", "edge_clearance_m"):
        if margin in entry:
            margins[margin] = check_number(entry[margin], file, f"{key}.{margin}", 0.0, 0.05)
    if "slip_tolerance_m" in entry:
        margins["slip_tolerance_m"] = check_number(entry["slip_tolerance_m"], file, f"{key}.slip_tolerance_m", 0.001, 0.05)
    if "perturbed_worlds" in entry:
        worlds = entry["perturbed_worlds"]
        if isinstance(worlds, bool) or not isinstance(worlds, int) or not 0 <= worlds <= 10:
            raise ConfigError(file, f"{key}.perturbed_worlds", f"an integer from 0 to 10, got {worlds!r}")
        margins["perturbed_worlds"] = worlds
    if "perturbed_noise" in entry:
        noise = entry["perturbed_noise"]
        if not isinstance(noise, str) or not noise:
            raise ConfigError(file, f"{key}.perturbed_noise", f"a noise level name or file, got {noise!r}")
        try:
            load_noise_level(noise)  # read in full now, not when a cell is planned hours later
        except ConfigError as error:
            raise ConfigError(file, f"{key}.perturbed_noise", error.expected) from None
        margins["perturbed_noise"] = noise
    params = None
    if "params" in entry:
        params = entry["params"]
        if not isinstance(params, str) or not params:
            raise ConfigError(file, f"{key}.params", f"a low-level parameter file or shipped name, got {params!r}")
        try:
            path = method_params_path(params, file)
        except ConfigError as error:
            raise ConfigError(file, f"{key}.params", error.expected) from None
        try:
            load_params(path)  # read in full now, not when a cell is planned hours later
        except (ConfigError, ArtifactError) as error:
            raise ConfigError(file, f"{key}.params", f"a parameter file that loads ({error})") from None
    spec = MethodSpec(name, planner, width if planner == "beam" else 1, value, fallback_width=fallback, params=params, **margins)
    if planner == "rrt":
        budget = check_mapping(entry.get("budget", {}), file, f"{key}.budget", {"factor", "of", "seconds"})
        if "seconds" in budget:
            spec = MethodSpec(name, planner, 1, value, params=params,
                              budget_s=check_number(budget["seconds"], file, f"{key}.budget.seconds", 1.0, 1e5))
        else:
            if not isinstance(budget.get("of"), str):
                raise ConfigError(file, f"{key}.budget.of", "the name of the method whose planning time sets the budget")
            factor = check_number(budget.get("factor", 10.0), file, f"{key}.budget.factor", 1.0, 1000.0)
            spec = MethodSpec(name, planner, 1, value, params=params, budget_factor=factor, budget_of=budget["of"])
    return spec


def _robustness(entry: Any, file: Path, method_names: list[str]) -> RobustnessSpec:
    key = "robustness"
    entry = check_mapping(entry, file, key, {"method", "noise", "seeds", "modes", "execute"})
    noise = entry.get("noise")
    if not isinstance(noise, list) or not noise or not all(isinstance(n, str) for n in noise):
        raise ConfigError(file, f"{key}.noise", f"a non-empty list of noise level names or files, got {noise!r}")
    for i, level in enumerate(noise):
        try:
            resolve_noise_level(level)
        except ConfigError as error:
            raise ConfigError(file, f"{key}.noise[{i}]", error.expected) from None
    names = [Path(n).stem for n in noise]
    if len(set(names)) != len(noise):
        raise ConfigError(file, f"{key}.noise", f"levels with different names, got {noise!r}")
    method = entry.get("method")
    if isinstance(method, dict):  # a plan per level, e.g. one checked in that level's perturbed worlds
        if set(method) != set(names):
            raise ConfigError(file, f"{key}.method", f"a method for each of the levels {names} and no other, got {sorted(map(str, method))}")
        level_methods = [method[n] for n in names]
        for n, m in zip(names, level_methods):
            if m not in method_names:
                raise ConfigError(file, f"{key}.method.{n}", f"one of {method_names}, got {m!r}")
    elif method in method_names:
        level_methods = [method] * len(noise)
    else:
        raise ConfigError(file, f"{key}.method", f"one of {method_names}, or a mapping from each level to one, got {method!r}")
    seeds = entry.get("seeds", 10)
    if isinstance(seeds, int) and not isinstance(seeds, bool) and 1 <= seeds <= 1000:
        seeds = list(range(1, seeds + 1))
    if not isinstance(seeds, list) or not seeds or not all(isinstance(k, int) and not isinstance(k, bool) and k >= 0 for k in seeds) \
            or len(set(seeds)) != len(seeds):
        raise ConfigError(file, f"{key}.seeds", f"a count 1-1000 or a list of distinct non-negative integers, got {seeds!r}")
    modes = entry.get("modes", list(ROBUSTNESS_MODES))
    if not isinstance(modes, list) or not modes or any(m not in ROBUSTNESS_MODES for m in modes) or len(set(modes)) != len(modes):
        raise ConfigError(file, f"{key}.modes", f"a list of distinct modes among {list(ROBUSTNESS_MODES)}, got {modes!r}")
    return RobustnessSpec(tuple(level_methods), tuple(noise), tuple(seeds), tuple(modes),
                          _execute_changes(entry.get("execute", {}), file, f"{key}.execute"))


def _execute_changes(entry: Any, file: Path, key: str) -> tuple[tuple[str, Any], ...]:
    """`robustness.execute`: fields of `ExecuteSettings` and the values the closed loop runs with
    instead of the shipped ones, checked by building the settings."""
    known = {f.name: f for f in fields(ExecuteSettings)}
    entry = check_mapping(entry, file, key, set(known))
    defaults = ExecuteSettings()
    for name, value in entry.items():
        default = getattr(defaults, name)
        nullable = "None" in str(known[name].type)
        if isinstance(default, (bool, str)):  # a switch or a name: exactly that type
            expected, ok = ("true or false" if isinstance(default, bool) else "a string"), type(value) is type(default)
        elif isinstance(default, int):  # a count
            expected, ok = "an integer", isinstance(value, int) and not isinstance(value, bool)
        else:  # a length, a time, a gain (or None by default)
            expected, ok = "a number", isinstance(value, (int, float)) and not isinstance(value, bool)
        if not (ok or (value is None and nullable)):
            raise ConfigError(file, f"{key}.{name}", f"{expected}{' or null' if nullable else ''}, got {value!r}")
        try:
            ExecuteSettings(**{name: value})
        except ValueError as error:
            raise ConfigError(file, f"{key}.{name}", str(error)) from None
    return tuple(sorted(entry.items()))


def load_suite(path: str | Path) -> Suite:
    """Read and validate a suite file; every error is one `ConfigError` line."""
    file = Path(path)
    document = check_mapping(read_yaml_file(file), file, "<top level>", {"schema_version", "kind", "name", "description", "obstacles",
                                                         "methods", "replay_noise_seeds", "gifs", "max_height", "robustness"})
    if document.get("kind") != SUITE_KIND:
        raise ConfigError(file, "kind", repr(SUITE_KIND))
    if document.get("schema_version") != SCHEMA_VERSION:
        raise ConfigError(file, "schema_version", str(SCHEMA_VERSION))
    name = document.get("name")
    if not isinstance(name, str) or not name or "/" in name:
        raise ConfigError(file, "name", f"a suite name (no '/'), got {name!r}")
    for required in ("obstacles", "methods"):
        if not isinstance(document.get(required), list) or not document[required]:
            raise ConfigError(file, required, f"a non-empty list of {required}")
    methods = tuple(_method(m, i, file) for i, m in enumerate(document["methods"]))
    names = [m.name for m in methods]
    for m in methods:
        if names.count(m.name) > 1:
            raise ConfigError(file, "methods", f"unique method names, {m.name!r} appears twice")
    obstacles = tuple(o for i, e in enumerate(document["obstacles"]) for o in _obstacles(e, i, file))
    seen: set[str] = set()
    for o in obstacles:
        if o.name in seen:
            raise ConfigError(file, "obstacles", f"unique obstacles, {o.name!r} appears twice")
        seen.add(o.name)
        for m in o.methods or ():
            if m not in names:
                raise ConfigError(file, "obstacles", f"methods of {o.name!r} among {names}, got unknown method {m!r}")
    for i, m in enumerate(methods):
        if m.budget_of is not None and (m.budget_of not in names or m.budget_of == m.name):
            raise ConfigError(file, f"methods[{i}].budget.of", f"another method of this suite, got {m.budget_of!r}")
    seeds = document.get("replay_noise_seeds", 10)
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 0:
        raise ConfigError(file, "replay_noise_seeds", f"a non-negative integer, got {seeds!r}")
    gifs = document.get("gifs", False)
    if not isinstance(gifs, bool):
        raise ConfigError(file, "gifs", f"true or false, got {gifs!r}")
    max_height = None
    if "max_height" in document:
        mh = check_mapping(document["max_height"], file, "max_height", {"low_cm", "high_cm", "tolerance_cm", "method"})
        low = check_number(mh.get("low_cm"), file, "max_height.low_cm", 0.0, 30.0)
        high = check_number(mh.get("high_cm"), file, "max_height.high_cm", low, 30.0)
        tol = check_number(mh.get("tolerance_cm", 0.5), file, "max_height.tolerance_cm", 0.05, 10.0)
        if mh.get("method") not in names:
            raise ConfigError(file, "max_height.method", f"one of {names}, got {mh.get('method')!r}")
        max_height = MaxHeightSpec(low, high, tol, mh["method"])
    cells = []
    # Reference methods (budget_of) run first on each obstacle so an RRT budget can be set.
    order = sorted(methods, key=lambda m: m.budget_of is not None)
    for o in obstacles:
        for m in order:
            if o.methods is None or m.name in o.methods:
                cells.append((o.name, m.name))
    for i, m in enumerate(methods):
        if m.budget_of is not None:
            for o in obstacles:
                if (o.name, m.name) in cells and (o.name, m.budget_of) not in cells:
                    raise ConfigError(file, f"methods[{i}].budget.of", f"{m.budget_of!r} to run on {o.name!r} too")
    robustness = _robustness(document["robustness"], file, names) if "robustness" in document else None
    if robustness is not None:
        covered = {method: {o for o, m in cells if m == method} for method in robustness.methods}
        for level, method in zip(robustness.noise, robustness.level_methods):
            key = "robustness.method" if len(robustness.methods) == 1 else f"robustness.method.{robustness.level_name(level)}"
            if not covered[method]:
                raise ConfigError(file, key, f"a method that runs on some obstacle, got {method!r}")
            # Each level's rates are over the same obstacles, so the levels compare.
            if covered[method] != covered[robustness.level_methods[0]]:
                raise ConfigError(file, key, f"a method that runs on the obstacles {robustness.level_methods[0]!r} runs on, "
                                             f"got {method!r} on {sorted(covered[method])}")
    return Suite(name, file, obstacles, methods, seeds, gifs, max_height, str(document.get("description", "")), tuple(cells),
                 robustness)
