"""PyBullet, imported without the build-time banner it prints on standard error.

`import pybullet` writes "pybullet build time: ..." to file descriptor 2 from C. The CLI imports
the simulator at start-up, so without this every command, including one whose whole output
should be a one-line error, would start with that banner. Here the descriptor points to
/dev/null for the import only (an exception raised by the import is still reported: Python
prints it later, after the descriptor is back).
"""

from __future__ import annotations

import ctypes
import os
import sys

sys.stderr.flush()
try:
    _saved_stderr = os.dup(2)
except OSError:  # no descriptor 2 at all: nothing to keep clean
    _saved_stderr = -1
if _saved_stderr >= 0:
    _null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(_null, 2)
try:
    import pybullet  # noqa: E402
finally:
    if _saved_stderr >= 0:
        ctypes.CDLL(None).fflush(None)  # anything C buffered goes to /dev/null, not later to fd 2
        os.dup2(_saved_stderr, 2)
        os.close(_saved_stderr)
        os.close(_null)

__all__ = ["pybullet"]
