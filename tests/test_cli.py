"""The `quadclimb` command line (quadclimb.cli) through typer's CliRunner: exit codes, the one-line
error contract for bad input (file, key path, expectation; exit 2; no traceback), the options
every command spells the same way (issue 9), and `show`'s PNG, from any working directory."""

from __future__ import annotations

import os
import shutil
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import typer
from PIL import Image
from typer.testing import CliRunner

from quadclimb.cli import app
from quadclimb.config import OBSTACLES_DIR, shipped_obstacles

runner = CliRunner()

TERRAIN = """\
name: t
start: {x: 0.0}
goal: {x: 0.12}
boxes:
  - center: [0.25, 0.0, 0.02]
    size: [0.30, 0.80, 0.04]
"""

# (id, file text, key path in the message, text of the expectation in the message)
BAD_FILES = [
    ("unknown_key", TERRAIN + "colour: red\n", "colour", "unknown key 'colour'"),
    ("negative_size", TERRAIN.replace("0.80, 0.04", "0.80, -0.04"), "boxes[0].size[2]", "positive finite number"),
    ("missing_goal", TERRAIN.replace("goal: {x: 0.12}\n", ""), "goal", "required key missing"),
    ("yaml_syntax", TERRAIN.replace("{x: 0.12}", "{x: 0.12"), "line 4, column 6", "valid YAML syntax"),
    ("python_tag", TERRAIN.replace("name: t", "name: !!python/object/apply:os.system ['touch PWNED']"),
     "line 1, column 7", "python/object/apply:os.system"),
    ("empty", "", "<root>", "the file is empty"),
    ("unknown_kind", "schema_version: 1\nkind: wat\n", "kind", "lowlevel_params"),
    ("params_schema", "schema_version: 99\nkind: lowlevel_params\nprovenance: {}\n", "schema_version", "got 99"),
]  # fmt: skip


def one_error_line(result, path: Path | str, key: str, expected: str) -> str:
    """Assert the bad-input contract and return the line."""
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    line = lines[0]
    assert str(path) in line and f": {key}: " in line and "expected" in line and expected in line, line
    return line


def png_size(path: Path) -> tuple[int, int]:
    with Image.open(path) as image:
        assert image.format == "PNG"
        image.load()  # decodes the whole file: a truncated PNG fails here
        return image.size


# ---------------------------------------------------------------------------------------------
# help and entry points


def test_help_lists_the_commands() -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("check", "show"):
        assert command in result.stdout
    result = runner.invoke(app, ["show", "--help"])
    assert result.exit_code == 0
    for option in ("--obstacle", "--out", "--width", "--height"):
        assert option in result.stdout


# ---------------------------------------------------------------------------------------------
# shared options: one spelling everywhere (quadclimb.cli_options)

LONG_COMMANDS = {"train-lowlevel", "eval-lowlevel", "label-footsteps", "plan", "bench-suite", "execute"}


def options_of(command: Any) -> dict[str, Any]:
    """Every spelling of every option of a click command (`--out`, `-o`, `--no-greedy`, ...)."""
    return {opt: p for p in command.params if p.param_type_name == "option" for opt in (*p.opts, *p.secondary_opts)}


@pytest.fixture(scope="module")
def commands() -> dict[str, dict[str, Any]]:
    """Command name -> its options, from the click group typer builds (typer vendors click)."""
    group = typer.main.get_command(app)
    return {name: options_of(command) for name, command in group.commands.items()}


def commands_with(commands: dict[str, dict[str, Any]], option: str) -> set[str]:
    return {name for name, opts in commands.items() if option in opts}


def test_out_is_dash_o_and_obstacle_has_no_short_flag(commands) -> None:
    assert commands_with(commands, "--out") == {"show", "train-lowlevel", "label-footsteps", "fit-value", "plan", "bench-suite",
                                                "execute"}
    for name, opts in commands.items():
        if "-o" in opts:
            assert opts["-o"].name == "out", name
        if "--out" in opts:
            assert opts["--out"].opts == ["--out", "-o"], name
        if "--obstacle" in opts:
            assert opts["--obstacle"].opts == ["--obstacle"], name


def test_gif_takes_a_path_in_every_command(commands) -> None:
    assert commands_with(commands, "--gif") == {"move", "plan", "replay", "execute"}
    for name in ("move", "plan", "replay", "execute"):
        gif = commands[name]["--gif"]
        assert not gif.is_flag and gif.secondary_opts == [] and gif.default is None, name


def test_noise_seed_beam_width_and_pixel_sizes_have_one_name(commands) -> None:
    assert commands_with(commands, "--noise-seed") == {"move", "replay"}
    # --noise is a noise level (configs/noise/), only where the world is a noisy one
    assert commands_with(commands, "--noise") == {"execute"}
    assert commands_with(commands, "--beam-width") == {"label-footsteps", "plan", "execute"}
    # --width/--height are image sizes in pixels, nothing else
    assert commands_with(commands, "--width") == commands_with(commands, "--height") == {"show", "replay"}


def test_workers_default_to_the_core_count_and_long_commands_can_be_quiet(commands) -> None:
    assert commands_with(commands, "--workers") == LONG_COMMANDS
    assert commands_with(commands, "--quiet") == LONG_COMMANDS
    for name in LONG_COMMANDS:
        assert commands[name]["--workers"].default == os.cpu_count(), name
        assert commands[name]["-q"].name == "quiet"


def test_the_old_spellings_are_gone(tmp_path: Path) -> None:
    for args in (
        ["label-footsteps", "--width", "3"],
        ["replay", str(tmp_path / "plan.json"), "--noise", "1"],
        ["show", "-o", "step4cm"],  # -o is --out now: --obstacle is missing
    ):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert "Traceback" not in result.output


def test_show_dash_o_is_the_output_file(tmp_path: Path) -> None:
    out = tmp_path / "o.png"
    result = runner.invoke(app, ["show", "--obstacle", "flat", "-o", str(out), "--width", "96", "--height", "64"])
    assert result.exit_code == 0, result.output
    assert png_size(out) == (96, 64)


def test_console_script_is_the_typer_app() -> None:
    (script,) = [ep for ep in entry_points(group="console_scripts") if ep.name == "quadclimb"]
    assert script.value == "quadclimb.cli:app"
    assert script.load() is app


# ---------------------------------------------------------------------------------------------
# check


def test_check_accepts_every_shipped_obstacle() -> None:
    paths = shipped_obstacles()
    assert len(paths) >= 7
    result = runner.invoke(app, ["check", *map(str, paths)])
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    lines = result.stdout.splitlines()
    assert len(lines) == len(paths)
    for path, line in zip(paths, lines):
        assert line.startswith(f"ok: {path}: terrain '{path.stem}'")


@pytest.mark.parametrize("case, text, key, expected", BAD_FILES, ids=[c[0] for c in BAD_FILES])
def test_check_rejects_a_bad_file_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, case: str, text: str, key: str, expected: str
) -> None:
    monkeypatch.chdir(tmp_path)  # the os.system tag would touch ./PWNED if it ever ran
    path = tmp_path / f"{case}.yaml"
    path.write_text(text)
    result = runner.invoke(app, ["check", str(path)])
    one_error_line(result, path, key, expected)
    assert result.stdout == ""
    assert not (tmp_path / "PWNED").exists()


def test_check_reports_each_file_and_fails_if_any_is_bad(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(TERRAIN + "colour: red\n")
    good = OBSTACLES_DIR / "step4cm.yaml"
    result = runner.invoke(app, ["check", str(good), str(bad), str(good)])
    assert result.exit_code == 2
    one_error_line(result, bad, "colour", "unknown key")
    assert len(result.stdout.splitlines()) == 2  # both good files still reported


def test_check_missing_file_and_directory(tmp_path: Path) -> None:
    missing = tmp_path / "nope.yaml"
    one_error_line(runner.invoke(app, ["check", str(missing)]), missing, "<file>", "an existing")
    one_error_line(runner.invoke(app, ["check", str(tmp_path)]), tmp_path, "<file>", "got a directory")


def test_check_without_files_is_a_usage_error() -> None:
    result = runner.invoke(app, ["check"])
    assert result.exit_code == 2
    assert "Traceback" not in result.output


# ---------------------------------------------------------------------------------------------
# show


def test_show_writes_a_png_of_the_requested_size(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["show", "--obstacle", "step4cm", "--out", "x.png", "--width", "160", "--height", "120"])
    assert result.exit_code == 0, result.output
    assert "x.png" in result.stdout
    assert png_size(tmp_path / "x.png") == (160, 120)
    with Image.open(tmp_path / "x.png") as image:
        rgb = np.asarray(image.convert("RGB"))
    # The robot's body is the only strongly blue surface, the step the only orange one.
    assert ((rgb[..., 2] > 120) & (rgb[..., 0] < 90)).sum() > 50
    assert ((rgb[..., 0] > 150) & (rgb[..., 2] < 120)).sum() > 200
    assert not list(tmp_path.glob(".*.tmp"))  # the atomic write left no temporary file


@pytest.mark.parametrize("form", ["name", "name.yaml", "absolute path", "relative path", "copied file"])
def test_show_resolves_the_obstacle_from_any_directory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, form: str) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # nowhere near the repository
    shipped = OBSTACLES_DIR / "step4cm.yaml"
    if form == "copied file":
        shutil.copy(shipped, elsewhere / "mine.yaml")
    obstacle = {
        "name": "step4cm",
        "name.yaml": "step4cm.yaml",
        "absolute path": str(shipped),
        "relative path": os.path.relpath(shipped, elsewhere),  # ../../.../configs/obstacles/step4cm.yaml
        "copied file": "mine.yaml",
    }[form]
    out = tmp_path / "out" / "frame.png"  # a folder that does not exist yet
    result = runner.invoke(app, ["show", "--obstacle", obstacle, "--out", str(out), "--width", "96", "--height", "64"])
    assert result.exit_code == 0, result.output
    assert png_size(out) == (96, 64)


def test_show_unknown_obstacle_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["show", "--obstacle", "nosuch", "--out", "x.png"])
    line = one_error_line(result, "nosuch", "obstacle", "shipped obstacle name")
    assert "step4cm" in line  # lists what exists
    assert not (tmp_path / "x.png").exists()


def test_show_bad_terrain_file_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.yaml"
    bad.write_text(TERRAIN.replace("0.80, 0.04", "0.80, -0.04"))
    result = runner.invoke(app, ["show", "--obstacle", str(bad), "--out", "x.png"])
    one_error_line(result, bad, "boxes[0].size[2]", "positive finite number")
    assert not (tmp_path / "x.png").exists()


def test_show_refuses_a_silly_image_size(tmp_path: Path) -> None:
    result = runner.invoke(app, ["show", "--obstacle", "flat", "--out", str(tmp_path / "x.png"), "--width", "3"])
    assert result.exit_code == 2
    assert "Traceback" not in result.output
    assert not (tmp_path / "x.png").exists()
