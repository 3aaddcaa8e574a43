"""The `quadclimb` command line. Each command parses its options, calls one library function, and
prints. Bad input (a config or artifact that does not validate) is one line on stderr naming the
file, the key and what was expected, and exit code 2 — never a traceback."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated, Iterator

import typer

from quadclimb.artifacts import ArtifactError
from quadclimb.config import ConfigError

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
    from quadclimb.views import render_start_pose

    with bad_input_exits():
        written = render_start_pose(obstacle, out, width=width, height=height)
    typer.echo(f"wrote {written}")


def main() -> None:  # pragma: no cover - console entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
