"""Progress bars of the long commands: drawn with rich on stderr, and only when stderr is a
terminal and `--quiet` is not given, so stdout carries results only and a log file or a pipe
never sees a bar.

A command opens `progress_bars(quiet)` and adds one `Bar` per line it wants. A bar is itself the
progress callback the library functions take: `bar(done)` (an `Executor.map` `progress`, the
planner's `on_moves`) or `bar(done, total)` (`hill_climb`'s `on_rollouts`). With the bars off
every call is a no-op, so a command never asks whether they are on.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator

from rich.console import Console
from rich.progress import BarColumn, Progress, ProgressColumn, Task, TaskID, TextColumn, TimeElapsedColumn
from rich.text import Text


def stderr_is_terminal() -> bool:
    isatty = getattr(sys.stderr, "isatty", None)
    try:
        return bool(isatty is not None and isatty())
    except ValueError:  # a closed stream
        return False


class _Count(ProgressColumn):
    """`done/total`; just `done` without a total, and nothing before there is anything to count."""

    def render(self, task: Task) -> Text:
        done = int(task.completed)
        if task.total is None:
            return Text(f"{done}" if done else "", style="progress.download")
        return Text(f"{done}/{int(task.total)}", style="progress.download")


class Bar:
    """One line of the display: a description, a count out of an optional total, extra text."""

    def __init__(self, progress: Progress | None = None, task: TaskID | None = None):
        self._progress = progress
        self._task = task
        self._notes: dict[str, str] = {}
        self._done: float = 0.0

    def __call__(self, done: float, total: float | None = None) -> None:
        """Progress callback: `done` so far (of `total`, when given). A count that goes back
        down starts a new batch (the rollouts of the next iteration): its clock restarts."""
        if self._progress is not None and self._task is not None and done < self._done:
            self._progress.reset(self._task, total=total, completed=done)
        self._done = done
        self.update(completed=done, total=total)

    def update(
        self,
        completed: float | None = None,
        total: float | None = None,
        description: str | None = None,
        info: str | None = None,
    ) -> None:
        """Change any of the bar's count, total, description and trailing text."""
        if self._progress is None or self._task is None:
            return
        fields = {} if info is None else {"info": info}
        self._progress.update(self._task, completed=completed, total=total, description=description, **fields)

    def note(self, **parts: str) -> None:
        """Set named parts of the trailing text (`note(moves="120 moves")`); the others stay."""
        self._notes.update(parts)
        self.update(info="  ".join(self._notes.values()))

    def describe(self, text: str) -> None:
        """Set the description (a callback for functions that report lines of text)."""
        self.update(description=text)


class Bars:
    """The bars of one command; `add` returns a `Bar` that does nothing when the bars are off."""

    def __init__(self, progress: Progress | None = None):
        self._progress = progress

    @property
    def enabled(self) -> bool:
        return self._progress is not None

    def add(self, description: str, total: float | None = None, info: str = "") -> Bar:
        if self._progress is None:
            return Bar()
        return Bar(self._progress, self._progress.add_task(description, total=total, info=info))


@contextlib.contextmanager
def progress_bars(quiet: bool = False) -> Iterator[Bars]:
    """Bars on stderr while the block runs (removed when it ends), or no-op bars when `quiet`
    or when stderr is not a terminal."""
    if quiet or not stderr_is_terminal():
        yield Bars()
        return
    progress = Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        _Count(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[info]}"),
        console=Console(stderr=True),
        transient=True,
        redirect_stdout=False,  # results printed meanwhile stay on stdout; stderr lines go above the bars
    )
    with progress:
        yield Bars(progress)
