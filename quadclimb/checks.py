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


# kind -> checker; later stages register theirs here.
CHECKERS: dict[str, Callable[[Path], str]] = {
    "lowlevel_params": _check_lowlevel_params,
}


def _register_optional() -> None:
    """Checkers of stages that may not be present in every build of the package."""
    try:
        from quadclimb.lowlevel.tasks import load_tasks
    except ImportError:
        return
    CHECKERS.setdefault("lowlevel_tasks", lambda p: f"{len(load_tasks(p))} single-foot tasks")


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
    _register_optional()
    kind = peek_kind(path)
    if kind is None:
        return _check_terrain(path)
    checker = CHECKERS.get(kind)
    if checker is None:
        raise ConfigError(path, "kind", f"one of {sorted(CHECKERS)} (or no kind for a terrain), got {kind!r}")
    return checker(path)
