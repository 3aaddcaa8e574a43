"""The process pool's workers: they go when the command that started them is killed outright."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

# A command that starts a pool of two workers, prints their pids, and waits to be killed.
POOL_THEN_WAIT = textwrap.dedent("""
    import multiprocessing, time
    from quadclimb.parallel import ProcessExecutor
    pool = ProcessExecutor(2)
    pool.map(abs, [-1, -2, -3, -4], chunksize=1)
    print(" ".join(str(p.pid) for p in multiprocessing.active_children() if "Spawn" in type(p).__name__), flush=True)
    time.sleep(600)
""")


def _running(pid: int) -> bool:
    """The process exists and is not a zombie waiting to be reaped."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_pool_workers_exit_when_their_parent_is_killed_outright():
    """SIGKILL gives the parent no chance to shut its pool down; its workers leave by themselves
    within a few of their parent checks instead of waiting on their task queue for ever."""
    parent = subprocess.Popen([sys.executable, "-c", POOL_THEN_WAIT], stdout=subprocess.PIPE, text=True)
    try:
        workers = [int(pid) for pid in parent.stdout.readline().split()]
        assert len(workers) == 2 and all(_running(pid) for pid in workers)
    finally:
        parent.send_signal(signal.SIGKILL)
        parent.wait()
    deadline = time.monotonic() + 30
    while any(_running(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    left = [pid for pid in workers if _running(pid)]
    for pid in left:  # never leave them behind, even when the test fails
        os.kill(pid, signal.SIGKILL)
    assert not left
