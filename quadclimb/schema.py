"""One way to read and check the YAML and JSON files the toolkit reads (configs and artifacts).

`parse_yaml` is the only YAML reader in quadclimb. It builds plain data only (`yaml.SafeLoader`:
numbers, strings, lists, mappings) and refuses, with one line naming the file, the key path and
what was expected:
- a key written twice in one mapping (`yaml.safe_load` silently keeps the last: a copy-pasted
  `pitch_weight:` or `boxes:` would otherwise change a run without a word);
- any explicit YAML tag (`!!python/object/...`, `!!float`, `!custom`): configs are plain data;
- syntax errors, with their line and column.
`parse_json` refuses duplicate keys the same way. `read_yaml_file` / `read_json_file` add the
file-level checks (missing, a directory, not UTF-8).

Every problem is a `ConfigError`, whose `str()` is one line `"<file>: <key.path>: expected
<what>"`, which the CLI prints before exiting with code 2. Key paths use dots for mapping keys and
`[i]` for list items (`boxes[1].size[2]`); problems with the file as a whole use the pseudo keys
`<file>` (cannot be read) and `<root>` (empty, or not a mapping); YAML syntax errors and tags use
`line L, column C`.

The checkers below (`check_number`, `check_mapping`, `Checker`) are the one set of value
validators every config and artifact reader uses.
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml


class ConfigError(Exception):
    """A config file (or in-memory config) that cannot be used.

    Attributes:
        file: the file as the user named it (or a source label such as "<dict>").
        key: the key path of the offending value, e.g. "boxes[0].size[2]".
        expected: what was expected there, ending with what was found where that helps.
    """

    def __init__(self, file: str | os.PathLike, key: str, expected: str) -> None:
        # One line, always: the CLI prints str(err) as its whole error message.
        self.file = _one_line(str(file))
        self.key = _one_line(key)
        self.expected = _one_line(expected)
        super().__init__(f"{self.file}: {self.key}: expected {self.expected}")

    def __reduce__(self) -> tuple:
        # Rebuilt from its three parts, so one raised in a worker process (a pool's, a Ray
        # actor's) reaches the parent as itself, still one line, instead of breaking the pool.
        return (type(self), (self.file, self.key, self.expected))


def is_number(value: Any) -> bool:
    """The one rule for "a number" in any config or artifact: a finite real, never a bool (Python
    counts bools as ints, and YAML 1.1 reads yes/no/on/off as bools: `rho3: true` is a mistake,
    not 1.0). numpy scalars count."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.integer, np.floating)):
        return False
    return math.isfinite(float(value))


def number_range(low: float | None = None, high: float | None = None, high_open: bool = False) -> str:
    """How a range reads in a message: "", " >= 0", " in [0, 1)"."""
    if high is None:
        return "" if low is None else f" >= {low}"
    return f" in [{low if low is not None else '-inf'}, {high}{')' if high_open else ']'}"


def check_number(
    value: Any,
    file: str | os.PathLike,
    key: str,
    low: float | None = None,
    high: float | None = None,
    *,
    high_open: bool = False,
    allow_null: bool = False,
) -> float | None:
    """`value` as a float (`is_number`), optionally in [low, high] (or [low, high)), else one
    ConfigError line saying "a finite number >= 0, got ..."; None passes when `allow_null`."""
    if value is None and allow_null:
        return None
    expected = f"a finite number{number_range(low, high, high_open)}{' or null' if allow_null else ''}"
    if not is_number(value):
        raise ConfigError(file, key, f"{expected}, got {value!r}")
    v = float(value)
    if (low is not None and v < low) or (high is not None and (v > high or (high_open and v >= high))):
        raise ConfigError(file, key, f"{expected}, got {v!r}")
    return v


def check_keys(value: Any, file: str | os.PathLike, key: str, allowed: Sequence[str], required: Sequence[str] = ()) -> dict[str, Any]:
    """`value` as a mapping whose keys are all in `allowed` and include `required`, else one
    ConfigError line naming the first unknown or missing key."""
    if not isinstance(value, Mapping):
        raise ConfigError(file, key or "<top level>", f"a mapping with keys {', '.join(allowed)}")
    prefix = f"{key}." if key else ""
    for k in value:
        if k not in allowed:
            raise ConfigError(file, f"{prefix}{k}", f"no such key (known: {', '.join(allowed)})")
    for k in required:
        if k not in value:
            raise ConfigError(file, f"{prefix}{k}", "this key to be present")
    return dict(value)


def check_mapping(value: Any, file: str | os.PathLike, key: str, allowed: set[str]) -> dict[str, Any]:
    """`value` as a mapping whose keys are all in `allowed`, else one ConfigError line (for the
    small YAML files other than terrains: task lists, suites)."""
    if not isinstance(value, dict):
        raise ConfigError(file, key, f"a mapping, got {type(value).__name__}")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise ConfigError(file, f"{key}.{unknown[0]}", f"one of {sorted(allowed)} (unknown key)")
    return value


def _one_line(text: str) -> str:
    return " ".join(text.split())


def describe(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return f"bool {bool(value)}"
    if value is None:
        return "nothing (null)"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, (list, tuple, np.ndarray)):
        return f"a list of {len(value)}"
    return f"{type(value).__name__} {value!r}"


class Checker:
    """Validation helpers that know the source name for their error messages."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, expected: str) -> ConfigError:
        return ConfigError(self.source, key or "<root>", expected)

    def mapping(self, value: Any, key: str, allowed: Sequence[str], what: str) -> Mapping:
        if not isinstance(value, Mapping):
            raise self.fail(key, f"{what}, got {describe(value)}")
        for k in value:
            if not isinstance(k, str):
                raise self.fail(join_key(key, repr(k)), f"a string key (one of {', '.join(allowed)})")
            if k not in allowed:
                hint = difflib.get_close_matches(k, allowed, n=1)
                near = f"; did you mean {hint[0]!r}?" if hint else ""
                raise self.fail(
                    join_key(key, k),
                    f"one of the keys {', '.join(allowed)}, got unknown key {k!r}{near}",
                )
        return value

    def number(self, value: Any, key: str, *, positive: bool = False) -> float:
        what = "a positive finite number" if positive else "a finite number"
        # bool is an int subclass in Python and YAML 1.1 reads yes/no/on/off as bools: refuse.
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.integer, np.floating)):
            hint = ""
            if isinstance(value, str):
                try:
                    float(value)
                    # YAML 1.1 needs a dot in a float: 1e-3 is a string, 1.0e-3 a number.
                    hint = " (write it with a dot, e.g. 1.0e-3: YAML reads 1e-3 as a string)"
                except ValueError:
                    pass
            raise self.fail(key, f"{what}, got {describe(value)}{hint}")
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(key, f"{what}, got {x}")
        if positive and x <= 0.0:
            raise self.fail(key, f"{what}, got {x:g}")
        return x

    def vector(self, value: Any, key: str, *, positive: bool = False, n: int = 3) -> np.ndarray:
        what = f"a list of {n} {'positive ' if positive else ''}numbers [x, y, z] in m"
        if isinstance(value, np.ndarray):
            value = value.tolist()
        if not isinstance(value, (list, tuple)):
            raise self.fail(key, f"{what}, got {describe(value)}")
        if len(value) != n:
            raise self.fail(key, f"{what}, got a list of {len(value)}")
        items = [self.number(v, f"{key}[{i}]", positive=positive) for i, v in enumerate(value)]
        return np.array(items)

    def string(self, value: Any, key: str, *, nonempty: bool) -> str:
        what = "a non-empty string" if nonempty else "a string"
        if not isinstance(value, str):
            quote = " (quote it)" if isinstance(value, (bool, int, float)) else ""
            raise self.fail(key, f"{what}, got {describe(value)}{quote}")
        if nonempty and not value.strip():
            raise self.fail(key, f"{what}, got {value!r}")
        return value


def join_key(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


# --------------------------------------------------------------------------------------------
# Reading files


class _TagFound(Exception):
    def __init__(self, tag: str, mark: yaml.Mark) -> None:
        super().__init__(tag)
        self.tag, self.mark = tag, mark


class _PlainDataLoader(yaml.SafeLoader):
    """SafeLoader that refuses explicit tags while composing, before anything is constructed."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        tag = getattr(event, "tag", None)
        if tag not in (None, "!"):
            raise _TagFound(tag, event.start_mark)
        return super().compose_node(parent, index)


def _check_duplicate_keys(root: yaml.Node, source: str) -> None:
    def walk(node: yaml.Node, path: str) -> None:
        if isinstance(node, yaml.MappingNode):
            seen: set[str] = set()
            for knode, vnode in node.value:
                if knode.tag == "tag:yaml.org,2002:merge":
                    continue
                k = str(knode.value)
                if k in seen:
                    raise ConfigError(
                        source,
                        join_key(path, k),
                        f"each key once per mapping, got {k!r} again on line {knode.start_mark.line + 1}",
                    )
                seen.add(k)
                walk(vnode, join_key(path, k))
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                walk(item, f"{path}[{i}]")

    walk(root, "")


def parse_yaml(text: str, source: str | os.PathLike) -> Any:
    """Plain data from YAML `text`; `source` names the file in errors. None for an empty
    document. Raises ConfigError (one line) for a duplicate key, a tag or a syntax error."""
    source = str(source)
    loader = _PlainDataLoader(text)
    try:
        root = loader.get_single_node()
        if root is None:
            return None
        _check_duplicate_keys(root, source)
        return loader.construct_document(root)
    except _TagFound as found:
        where = f"line {found.mark.line + 1}, column {found.mark.column + 1}"
        raise ConfigError(
            source,
            where,
            f"plain YAML data (numbers, strings, lists, mappings; no tags), got the tag {found.tag!r}",
        ) from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "<root>"
        detail = e.problem or "a well-formed document"
        if e.context:
            started = f" on line {e.context_mark.line + 1}" if e.context_mark else ""
            detail += f" ({e.context}{started})"
        raise ConfigError(source, where, f"valid YAML syntax: {detail}") from None
    except yaml.YAMLError as e:
        raise ConfigError(source, "<root>", f"valid YAML ({e})") from None
    finally:
        loader.dispose()


def parse_json(text: str, source: str | os.PathLike) -> Any:
    """Plain data from JSON `text`, refusing a key written twice in one object (one line)."""
    source = str(source)

    def unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in pairs:
            if k in out:
                raise ConfigError(source, k, f"each key once per object, got {k!r} again")
            out[k] = v
        return out

    try:
        return json.loads(text, object_pairs_hook=unique)
    except json.JSONDecodeError as e:
        raise ConfigError(source, f"line {e.lineno}, column {e.colno}", f"valid JSON: {e.msg}") from None


def read_text_file(file: str | os.PathLike, what: str = "file") -> str:
    """The UTF-8 text of `file`; missing, a directory, unreadable or undecodable is one line."""
    source = str(file)
    path = Path(file).expanduser()
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ConfigError(source, "<file>", f"an existing {what} (no such file)") from None
    except IsADirectoryError:
        raise ConfigError(source, "<file>", f"a {what}, got a directory") from None
    except OSError as e:
        raise ConfigError(source, "<file>", f"a readable {what} ({e.strerror})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ConfigError(source, "<file>", f"UTF-8 text (undecodable byte at offset {e.start})") from None


def read_yaml_file(file: str | os.PathLike, what: str = "file") -> Any:
    """The plain data of a YAML file (`parse_yaml` after `read_text_file`)."""
    return parse_yaml(read_text_file(file, what), file)


def read_data_file(file: str | os.PathLike, what: str = "file") -> Any:
    """YAML (`.yaml`, `.yml`) or JSON (anything else) by suffix, with the same checks."""
    text = read_text_file(file, what)
    if Path(file).suffix in (".yaml", ".yml"):
        return parse_yaml(text, file)
    return parse_json(text, file)
