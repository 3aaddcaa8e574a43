"""`quadclimb check`: validate any config or artifact file by what it is.

A file that names its `kind` at the top level (parameter files, task lists, value weights, labels,
plans, suites) is checked by that kind's own loader; a YAML file without one is a terrain.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import yaml

from quadclimb.config import ConfigError


def _check_terrain(path: Path) -> str:
    from quadclimb.config import load_terrain

    cfg = load_terrain(path)
    return f"terrain {cfg.name!r} with {len(cfg.boxes)} box(es), goal x = {cfg.goal_x:g} m"


def _check_lowlevel_params(path: Path) -> str:
    from quadclimb.lowlevel.params import load_params

    load_params(path)
    return "low-level controller parameters (20)"


def _check_tasks(path: Path) -> str:
    from quadclimb.lowlevel.tasks import load_tasks

    return f"{len(load_tasks(path))} single-foot tasks"


def _check_value(path: Path) -> str:
    from quadclimb.highlevel.features import FEATURE_NAMES
    from quadclimb.highlevel.value import load_value

    fit = load_value(path, FEATURE_NAMES)
    return f"value weights ({fit.method}, {len(fit.theta)} features)"


def _check_labels(path: Path) -> str:
    from quadclimb.highlevel.labels import load_labels

    data, document = load_labels(path)
    return f"footstep labels: {len(document['states'])} states, {len(data.r_opt)} tuples"


def _check_plan(path: Path) -> str:
    from quadclimb.highlevel.replay import check_plan_file

    return check_plan_file(path)


def _check_hand_labels(path: Path) -> str:
    from quadclimb.highlevel.labels import load_hand_labels

    return f"{len(load_hand_labels(path))} hand-labelled footsteps"


# kind -> checker (each imports its stage lazily, so `check` on a terrain stays light)
CHECKERS: dict[str, Callable[[Path], str]] = {
    "lowlevel_params": _check_lowlevel_params,
    "lowlevel_tasks": _check_tasks,
    "value_weights": _check_value,
    "footstep_labels": _check_labels,
    "footstep_hand_labels": _check_hand_labels,
    "footstep_plan": _check_plan,
}


def peek_kind(path: Path) -> str | None:
    """The top-level `kind` of a YAML/JSON file, or None (a terrain). Syntax errors are left to
    the real loader, which reports them with their line."""
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(path, "<file>", "an existing file (no such file)") from None
    except IsADirectoryError:
        raise ConfigError(path, "<file>", "a config file, got a directory") from None
    except OSError as error:  # permissions, a broken symlink, ...
        raise ConfigError(path, "<file>", f"a readable file ({error.strerror or type(error).__name__})") from None
    except (yaml.YAMLError, UnicodeDecodeError):
        return None
    if isinstance(document, dict) and isinstance(document.get("kind"), str):
        return document["kind"]
    return None


def check_file(path: str | Path) -> str:
    """Validate one file; return a one-line summary, or raise ConfigError / ArtifactError."""
    path = Path(path)
    kind = peek_kind(path)
    if kind is None:
        return _check_terrain(path)
    checker = CHECKERS.get(kind)
    if checker is None:
        raise ConfigError(path, "kind", f"one of {sorted(CHECKERS)} (or no kind for a terrain), got {kind!r}")
    return checker(path)
