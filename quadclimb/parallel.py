"""Where parallel work runs: one executor interface; serial, process-pool and Ray backends.

Policy-search rollouts, planner expansions, labelling moves and suite cells all go through
`Executor.map`, which returns results in item order, so a run's results never depend on the
backend or the number of workers (every random draw comes from seeds that travel with the items).
`RayExecutor` (more than one machine) is a third class with the same two methods; Ray is an
optional dependency (`pip install 'quadclimb[cluster]'`) imported only when one is made, so
importing quadclimb never imports Ray.

`progress(done)`, if given, is called in the calling process as results arrive (the number
finished so far), which is what progress bars show.

Workers that need expensive state (a simulator per terrain, say) ask for it with `context=`: a
picklable factory (usually a class) called once per worker on first use; `fn(context, item)` then
gets that worker's instance. Contexts live exactly as long as the executor: the serial executor
closes them in `close()`, a pool's worker processes take theirs with them when the pool shuts
down, and a Ray executor's actors when it kills them. Nothing outlives the executor that made it,
not even a parent killed outright: a pool worker whose parent is gone exits (`_exit_when_orphaned`).
"""

from __future__ import annotations

import collections
import contextlib
import logging
import math
import multiprocessing
import os
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Protocol, TypeVar

from quadclimb import __version__
from quadclimb.schema import ConfigError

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
        chunksize: int | None = None,
    ) -> list[R]:
        """`[fn(item) for item in items]`, or `[fn(ctx, item) ...]` with this worker's instance
        `ctx` of `context()` when a context factory is given. `chunksize`: items handed to a
        worker at a time (None: a quarter of each worker's share, which spares the messages of
        many short items; 1 suits items of seconds each, whose last chunk would otherwise keep
        one worker busy while the others wait)."""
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
        chunksize: int | None = None,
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


# s between a pool worker's checks that the process which started it is still alive.
PARENT_CHECK_S = 1.0


def _ignore_interrupts() -> None:
    """In each pool worker: Ctrl-C (SIGINT, sent to the terminal's whole process group) is the
    parent's to handle. It stops its map and shuts the pool down; a worker hit by it directly
    would die printing a traceback, and the interrupted command must print one line only."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _exit_when_orphaned(parent_pid: int) -> None:
    """End this worker once the process that started it is gone. A parent killed outright
    (SIGKILL, the OOM killer) never shuts its pool down, and each worker, holding its own end of
    the task queue, would wait on that queue for ever (seen: both workers of a killed
    `bench-suite` still there minutes later). The parent has nothing left to hand results to,
    so the worker leaves at once, whatever it was running."""
    while os.getppid() == parent_pid:
        time.sleep(PARENT_CHECK_S)
    os._exit(1)


def _start_pool_worker(parent_pid: int) -> None:
    """A pool worker's initializer: Ctrl-C left to the parent, and a watch on the parent."""
    _ignore_interrupts()
    threading.Thread(target=_exit_when_orphaned, args=(parent_pid,), name="quadclimb-parent-watch", daemon=True).start()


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
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_start_pool_worker, initargs=(os.getpid(),),
        )

    def map(
        self,
        fn: Callable[..., R],
        items: Sequence[Any],
        context: Callable[[], Any] | None = None,
        progress: Callable[[int], None] | None = None,
        chunksize: int | None = None,
    ) -> list[R]:
        chunk = chunksize or max(1, math.ceil(len(items) / (self.workers * 4)))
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


class _RayWorker:
    """What one Ray actor runs: a worker process like a pool's, its contexts in this process's
    `_WORKER_CONTEXTS` (`_call_in_worker`), built on first use and gone when the actor is killed.

    `cwd`: the driver's working directory, entered when this node has it (the same machine, or a
    shared file system mounted at the same path), so relative paths in items mean what they mean
    to the driver, as they do in a spawned pool process."""

    def __init__(self, cwd: str) -> None:
        if os.path.isdir(cwd):
            os.chdir(cwd)

    def identity(self) -> tuple[str, str]:
        """(quadclimb version, host): checked against the driver's when the actors start."""
        return __version__, socket.gethostname()

    def run(self, fn: Callable[..., Any], factory: Callable[[], Any] | None, items: Sequence[Any]) -> list[Any]:
        return [_call_in_worker((fn, factory, item)) for item in items]


@contextlib.contextmanager
def _interrupts_deferred() -> Iterator[None]:
    """Hold a SIGINT that arrives inside the block and raise it as KeyboardInterrupt after it."""
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers belong to the main thread; elsewhere there is nothing to defer
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def _import_ray() -> Any:
    """Ray, or the one-line error that says how to get it."""
    try:
        import ray  # the optional `cluster` extra, so only here: importing quadclimb never imports Ray
    except ImportError:
        raise ConfigError("<command line>", "--backend", "Ray installed for --backend ray: pip install 'quadclimb[cluster]'") from None
    return ray


def _unreachable(address: str) -> str | None:
    """Why a HOST:PORT address (or ray://HOST:PORT) does not answer, or None. Ray itself would
    retry an unreachable head for minutes, printing a warning every few seconds."""
    host, sep, port = address.split("://", 1)[-1].rpartition(":")
    if not sep or not port.isdigit():
        return None  # "auto", "local": Ray looks them up itself and fails at once
    try:
        with socket.create_connection((host, int(port)), timeout=5):
            return None
    except OSError as error:
        return f"nothing answers at {host}:{port}: {error.strerror or error}"


def _resolved(ray: Any, address: str) -> str:
    """The HEAD:PORT that "auto" stands for (the cluster `ray start` last made on this machine),
    so that a stale record of one that is gone fails at once instead of retrying for minutes.
    Ray's lookup is not public API: if it moves, "auto" is left to `ray.init`."""
    if address != "auto":
        return address
    try:
        found = ray._private.services.get_ray_address_from_environment("auto", None)
    except Exception:  # no cluster recorded (ray.init says so itself), or the API moved
        return address
    return found if isinstance(found, str) else address


def _first_line(error: BaseException) -> str:
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return lines[0] if lines else type(error).__name__


class RayExecutor:
    """Ray actors as the workers, on this machine or across the nodes of a Ray cluster.

    One actor (one CPU) per worker holds that worker's contexts, so a world is built once per
    actor and reused until `close()`: the one-world-per-process pool of `ProcessExecutor`, spread
    over machines. Items go out in chunks (as `ProcessExecutor` sends them) to whichever actor is
    free, and come back in item order, so results equal the local backends' (every random draw
    travels with its item). `close()` kills the actors (their contexts die with them) and shuts
    down the Ray instance if this executor started it; `with` does it on an exception or Ctrl-C.

    Args:
        workers: actors to start, each asking Ray for one CPU; None: one per CPU of the cluster.
            More than the cluster's CPUs is refused (the extra actors would never be scheduled).
        address: the cluster to join, as `ray.init` takes it: "auto" (the one `ray start` made on
            this machine) or "HOST:6379" (its head node). None: `RAY_ADDRESS` if set, else a
            private Ray instance on this machine for this executor (with `workers` CPUs, or the
            core count, whichever is larger).

    Raises:
        ConfigError: Ray is not installed, no cluster answers at `address`, too many workers, or
            a node cannot run quadclimb or runs another version of it than this process.
    """

    def __init__(self, workers: int | None = None, address: str | None = None):
        if workers is not None and workers < 1:
            raise ValueError("workers must be >= 1")
        ray = _import_ray()
        self._ray = ray
        self._actors: list[Any] = []
        self._started = False
        address = address or os.environ.get("RAY_ADDRESS") or None
        if not ray.is_initialized():
            self._init(ray, address, workers)
        try:
            cpus = int(ray.cluster_resources().get("CPU", 0))
            if workers is not None and workers > cpus:
                raise ConfigError("<command line>", "--workers", f"at most the Ray cluster's {cpus} CPUs (one actor each), got {workers}")
            self.workers = workers or max(1, cpus)
            actor = ray.remote(num_cpus=1, max_restarts=0)(_RayWorker)
            self._actors = [actor.remote(os.getcwd()) for _ in range(self.workers)]
            self._check_workers()
        except BaseException:
            self.close()
            raise

    def _init(self, ray: Any, address: str | None, workers: int | None) -> None:
        why = None if address is None else _unreachable(_resolved(ray, address))
        if why is not None:
            raise ConfigError("<command line>", "--ray-address", f"a Ray cluster answering at {address} ({why})")
        # Ray's own log lines (it started, the dashboard, token hints) would crowd the command's
        # one-line messages on stderr: errors only. Workers' output stays in Ray's log files.
        quiet = {"logging_level": logging.ERROR, "log_to_driver": False}
        local = {"num_cpus": max(workers or 1, default_workers()), "include_dashboard": False}
        # ray.init sets a SIGTERM handler that exits at once; keep the caller's (the CLI turns
        # SIGTERM into an interrupt that shuts the workers down and keeps finished work).
        in_main_thread = threading.current_thread() is threading.main_thread()
        previous = signal.getsignal(signal.SIGTERM) if in_main_thread else None
        try:
            if address is None:
                ray.init(address="local", **local, **quiet)
            else:
                ray.init(address=address, **quiet)
        except (ConnectionError, TimeoutError, RuntimeError, ValueError) as error:
            where = address or "a local Ray instance"
            raise ConfigError("<command line>", "--ray-address", f"a Ray cluster answering at {where} ({_first_line(error)})") from None
        finally:
            if in_main_thread and previous is not None:
                signal.signal(signal.SIGTERM, previous)
        self._started = True

    def _check_workers(self) -> None:
        ray = self._ray
        try:
            seen = ray.get([a.identity.remote() for a in self._actors])
        except ray.exceptions.RayError as error:
            raise ConfigError(
                "<command line>",
                "--backend",
                f"Ray workers that can import quadclimb {__version__} (install it on every node; the worker said: {_first_line(error)})",
            ) from None
        other = sorted({f"{version} on {host}" for version, host in seen if version != __version__})
        if other:
            raise ConfigError("<command line>", "--backend", f"quadclimb {__version__} on every Ray node, as here; found {', '.join(other)}")

    def map(
        self,
        fn: Callable[..., R],
        items: Sequence[Any],
        context: Callable[[], Any] | None = None,
        progress: Callable[[int], None] | None = None,
        chunksize: int | None = None,
    ) -> list[R]:
        ray = self._ray
        chunk = chunksize or max(1, math.ceil(len(items) / (self.workers * 4)))
        todo = collections.deque(range(0, len(items), chunk))
        out: list[Any] = [None] * len(items)
        running: dict[Any, tuple[Any, int]] = {}  # result ref -> (actor, first item index)

        def submit(actor: Any) -> None:
            start = todo.popleft()
            running[actor.run.remote(fn, context, items[start : start + chunk])] = (actor, start)

        for actor in self._actors:
            if todo:
                submit(actor)
        done = 0
        try:
            while running:
                # Ctrl-C is taken between Ray calls, never inside one: a KeyboardInterrupt raised
                # from inside ray.wait was, now and then, followed by a SIGSEGV at interpreter exit.
                with _interrupts_deferred():
                    ready, _ = ray.wait(list(running), num_returns=1, timeout=0.5)
                    if not ready:
                        continue
                    actor, start = running.pop(ready[0])
                    results = self._get(ready[0])
                out[start : start + len(results)] = results
                done += len(results)
                if progress is not None:
                    progress(done)
                if todo:
                    submit(actor)
        except BaseException:
            for ref in running:  # queued chunks; a running one ends with its actor in close()
                with contextlib.suppress(Exception):
                    ray.cancel(ref)
            raise
        return out

    def _get(self, ref: Any) -> list[Any]:
        """The chunk's results; a worker's exception is re-raised as itself (so a ConfigError is
        still one line), chained to Ray's error, which carries the worker's traceback."""
        ray = self._ray
        try:
            return ray.get(ref)
        except ray.exceptions.RayTaskError as error:
            cause = getattr(error, "cause", None)
            if isinstance(cause, BaseException) and not isinstance(cause, ray.exceptions.RayError):
                raise cause from error
            raise

    def close(self) -> None:
        """Kill the actors and, if this executor started Ray, shut it down. Idempotent. A Ctrl-C
        during it waits until it is done (a shutdown cut short leaves Ray half stopped), then
        raises KeyboardInterrupt."""
        ray = self._ray
        with _interrupts_deferred():
            actors, self._actors = self._actors, []
            for actor in actors:
                with contextlib.suppress(Exception):
                    ray.kill(actor, no_restart=True)
            if self._started:
                self._started = False
                ray.shutdown()

    def __enter__(self) -> RayExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


BACKENDS = ("local", "ray")


def make_executor(workers: int | None, backend: str = "local", address: str | None = None) -> Executor:
    """The executor for `--workers` and `--backend`: "local" runs `workers` processes on this
    machine (`SerialExecutor` for one); "ray" runs `workers` Ray actors (None: one per CPU of
    the cluster) on the cluster at `address` (see `RayExecutor`)."""
    if backend == "ray":
        return RayExecutor(workers, address)
    if backend != "local":
        raise ConfigError("<command line>", "--backend", f"one of {', '.join(BACKENDS)}, got {backend!r}")
    workers = default_workers() if workers is None else workers
    return SerialExecutor() if workers <= 1 else ProcessExecutor(workers)
