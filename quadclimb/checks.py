"""`quadclimb check`: validate any config or artifact file by what it is.

A YAML or JSON file that names its `kind` at the top level (parameter files, task lists, value
weights, labels, hand labels, plans, suites, policy-search checkpoints, noise levels) is checked by that kind's
own loader; one without a `kind` is a terrain. A `.csv` is a policy-search learning curve and a
`.png` an image the toolkit wrote (both live beside the parameters in `configs/params/`).
Every problem is one `ConfigError` / `ArtifactError` line; `check_file` returns a one-line
summary of a good file.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable
from pathlib import Path

from PIL import Image, UnidentifiedImageError

from quadclimb.config import load_terrain
from quadclimb.experiments.suites import SUITE_KIND, load_suite
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.labels import (
    HAND_KIND,
    LABELS_KIND,
    load_hand_labels,
    load_labels,
)
from quadclimb.highlevel.plan_io import PLAN_KIND, check_plan_file
from quadclimb.highlevel.value import ARTIFACT_KIND as VALUE_KIND
from quadclimb.highlevel.value import load_value
from quadclimb.lowlevel.params import ARTIFACT_KIND as PARAMS_KIND
from quadclimb.lowlevel.params import load_params
from quadclimb.lowlevel.tasks import TASKS_KIND, load_tasks
from quadclimb.lowlevel.training import CHECKPOINT_KIND, LEARNING_CURVE_COLUMNS
from quadclimb.scenarios import NOISE_LEVEL_KIND, load_noise_level
from quadclimb.schema import ConfigError, read_data_file, read_text_file


def _check_terrain(path: Path) -> str:
    cfg = load_terrain(path)
    return f"terrain {cfg.name!r} with {len(cfg.boxes)} box(es), goal x = {cfg.goal_x:g} m"


def _check_lowlevel_params(path: Path) -> str:
    params = load_params(path)
    return f"low-level controller parameters (20, pitch_weight {params.pitch_weight:g}, surface distance {params.surface_distance})"


def _check_noise_level(path: Path) -> str:
    level = load_noise_level(path)
    return f"noise level {level.name!r}"


def _check_tasks(path: Path) -> str:
    return f"{len(load_tasks(path))} single-foot tasks"


def _check_value(path: Path) -> str:
    fit = load_value(path, FEATURE_NAMES)
    return f"value weights ({fit.method}, {len(fit.theta)} features)"


def _check_labels(path: Path) -> str:
    data, document = load_labels(path)
    return f"footstep labels: {len(document['states'])} states, {len(data.r_opt)} tuples"


def _check_hand_labels(path: Path) -> str:
    return f"{len(load_hand_labels(path))} hand-labelled footsteps"


def _check_suite(path: Path) -> str:
    suite = load_suite(path)
    return f"bench suite {suite.name!r}: {len(suite.obstacles)} obstacles, {len(suite.methods)} methods"


def _check_checkpoint(path: Path) -> str:
    document = read_data_file(path)
    state = document.get("state")
    if not isinstance(state, dict) or not isinstance(state.get("iteration"), int):
        raise ConfigError(path, "state.iteration", "the number of completed iterations (an integer)")
    if not isinstance(document.get("fingerprint"), dict):
        raise ConfigError(path, "fingerprint", "a mapping describing the search (tasks, seed, settings)")
    return f"policy-search checkpoint after {state['iteration']} iterations"


# kind -> checker
CHECKERS: dict[str, Callable[[Path], str]] = {
    PARAMS_KIND: _check_lowlevel_params,
    TASKS_KIND: _check_tasks,
    VALUE_KIND: _check_value,
    LABELS_KIND: _check_labels,
    HAND_KIND: _check_hand_labels,
    PLAN_KIND: check_plan_file,
    SUITE_KIND: _check_suite,
    CHECKPOINT_KIND: _check_checkpoint,
    NOISE_LEVEL_KIND: _check_noise_level,
}


def check_learning_curve(path: Path) -> str:
    """A learning curve CSV (`lowlevel.training.learning_curve_csv`): its header, and finite
    numbers in its numeric columns, row by row."""
    rows = list(csv.reader(io.StringIO(read_text_file(path))))
    if not rows or tuple(rows[0]) != LEARNING_CURVE_COLUMNS:
        raise ConfigError(path, "line 1", f"the header {','.join(LEARNING_CURVE_COLUMNS)}")
    numeric = [i for i, name in enumerate(LEARNING_CURVE_COLUMNS) if name != "accepted"]
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(LEARNING_CURVE_COLUMNS):
            raise ConfigError(path, f"line {line}", f"{len(LEARNING_CURVE_COLUMNS)} comma-separated values, got {len(row)}")
        for i in numeric:
            try:
                ok = math.isfinite(float(row[i]))
            except ValueError:
                ok = False
            if not ok:
                raise ConfigError(path, f"line {line}.{LEARNING_CURVE_COLUMNS[i]}", f"a finite number, got {row[i]!r}")
    return f"learning curve: {len(rows) - 1} iterations"


def check_png(path: Path) -> str:
    """An image the toolkit wrote: a PNG that decodes."""
    try:
        with Image.open(path) as image:
            image.verify()
            fmt, size = image.format, image.size
    except FileNotFoundError:
        raise ConfigError(path, "<file>", "an existing file (no such file)") from None
    except (UnidentifiedImageError, OSError, SyntaxError) as error:
        raise ConfigError(path, "<file>", f"a readable PNG image ({type(error).__name__})") from None
    if fmt != "PNG":
        raise ConfigError(path, "<file>", f"a PNG image, got {fmt}")
    return f"PNG image {size[0]} x {size[1]} px"


def check_file(path: str | Path) -> str:
    """Validate one file; return a one-line summary, or raise ConfigError / ArtifactError."""
    path = Path(path)
    if path.suffix == ".csv":
        return check_learning_curve(path)
    if path.suffix == ".png":
        return check_png(path)
    document = read_data_file(path, "config file")
    kind = document.get("kind") if isinstance(document, dict) else None
    if kind is None:
        return _check_terrain(path)
    checker = CHECKERS.get(kind) if isinstance(kind, str) else None
    if checker is None:
        raise ConfigError(path, "kind", f"one of {sorted(CHECKERS)} (or no kind for a terrain), got {kind!r}")
    return checker(path)
