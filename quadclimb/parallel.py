"""Where parallel work runs: one executor interface, a serial and a process-pool backend.

Policy-search rollouts, planner expansions, labelling moves and suite cells all go through
`Executor.map`, which returns results in item order, so a run's results never depend on the
backend or the number of workers (every random draw comes from seeds that travel with the items).
A second backend (Ray, for more than one machine) is a second class with the same two methods.

`progress(done)`, if given, is called in the calling process as results arrive (the number
finished so far), which is what progress bars show.

Workers that need expensive state (a simulator per terrain, say) ask for it with `context=`: a
picklable factory (usually a class) called once per worker on first use; `fn(context, item)` then
gets that worker's instance. Contexts live exactly as long as the executor: the serial executor
closes them in `close()`, a pool's worker processes take theirs with them when the pool shuts
down. Nothing outlives the executor that made it.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Protocol, TypeVar

T = TypeVar("T")
R = TypeVar("R")
C = TypeVar("C")


class Executor(Protocol):
    """Runs `fn` over items and returns the results in item order."""

    workers: int

    def map(
        self,
        fn: Callable[..., R],
        items: Sequence[Any],
        context: Callable[[], Any] | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> list[R]:
        """`[fn(item) for item in items]`, or `[fn(ctx, item) ...]` with this worker's instance
        `ctx` of `context()` when a context factory is given."""
        ...

    def close(self) -> None: ...


def default_workers() -> int:
    """The machine's core count (what `--workers` defaults to)."""
    return max(1, os.cpu_count() or 1)


def _close(context: Any) -> None:
    close = getattr(context, "close", None)
    if callable(close):
        close()


class SerialExecutor:
    """Everything in this process, in order (tests, one worker, debugging)."""

    workers = 1

    def __init__(self) -> None:
        self._contexts: dict[Callable[[], Any], Any] = {}

    def map(
        self,
        fn: Callable[..., R],
        items: Sequence[Any],
        context: Callable[[], Any] | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> list[R]:
        if context is not None and context not in self._contexts:
            self._contexts[context] = context()
        ctx = self._contexts.get(context) if context is not None else None
        out: list[R] = []
        for item in items:
            out.append(fn(item) if context is None else fn(ctx, item))
            if progress is not None:
                progress(len(out))
        return out

    def close(self) -> None:
        for ctx in self._contexts.values():
            _close(ctx)
        self._contexts.clear()

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# A pool worker's contexts, keyed by factory. This dict exists in the worker processes only (the
# parent never fills it) and dies with them when the pool shuts down.
_WORKER_CONTEXTS: dict[Callable[[], Any], Any] = {}


def _ignore_interrupts() -> None:
    """In each pool worker: Ctrl-C (SIGINT, sent to the terminal's whole process group) is the
    parent's to handle. It stops its map and shuts the pool down; a worker hit by it directly
    would die printing a traceback, and the interrupted command must print one line only."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _call_in_worker(job: tuple[Callable[..., Any], Callable[[], Any] | None, Any]) -> Any:
    fn, factory, item = job
    if factory is None:
        return fn(item)
    if factory not in _WORKER_CONTEXTS:
        _WORKER_CONTEXTS[factory] = factory()
    return fn(_WORKER_CONTEXTS[factory], item)


class ProcessExecutor:
    """A pool of worker processes. 'spawn' keeps PyBullet clients out of forked memory; each
    worker builds its contexts (worlds) once and reuses them until the pool closes."""

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError("workers must be >= 1")
        self.workers = workers
        self._pool = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_interrupts
        )

    def map(
        self,
        fn: Callable[..., R],
        items: Sequence[Any],
        context: Callable[[], Any] | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> list[R]:
        chunk = max(1, math.ceil(len(items) / (self.workers * 4)))
        out: list[R] = []
        for result in self._pool.map(_call_in_worker, [(fn, context, item) for item in items], chunksize=chunk):
            out.append(result)
            if progress is not None:
                progress(len(out))
        return out

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> ProcessExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_executor(workers: int) -> SerialExecutor | ProcessExecutor:
    return SerialExecutor() if workers <= 1 else ProcessExecutor(workers)
