"""Where the shipped data is: `configs/` and `urdf/`, in a source checkout or an installed wheel.

The repository keeps both folders at its top level. A wheel cannot install folders beside the
package, so the build (`setup.py`) copies them into it as `quadclimb/_data/configs` and
`quadclimb/_data/urdf`. `data_root()` is the folder that holds the two: `quadclimb/_data` when that
exists (a regular `pip install .`), else the checkout's top (a source tree, or an editable install,
which imports the package from the checkout and so needs no copy).

Paths written into artifacts go through `repo_relative`, so a committed plan or parameter file
reads the same on every machine and names none of them.

This module imports nothing from quadclimb, so every layer may use it.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path


@cache
def data_root() -> Path:
    """The folder holding `configs/` and `urdf/`. Raises FileNotFoundError naming both places
    looked in when neither holds them (a broken install: reinstall the package).

    Real folders, not `importlib.resources` traversables: PyBullet opens the URDF by file name."""
    package = Path(__file__).resolve().parent
    candidates = (package / "_data", package.parent)
    for root in candidates:
        if (root / "configs").is_dir() and (root / "urdf").is_dir():
            return root
    looked = " and ".join(str(root) for root in candidates)
    raise FileNotFoundError(f"quadclimb's data (configs/, urdf/) is in neither {looked}; reinstall quadclimb")


def configs_dir() -> Path:
    """`configs/`: obstacles, parameters, labels, task lists and suites."""
    return data_root() / "configs"


def obstacles_dir() -> Path:
    """`configs/obstacles/`: the shipped terrain files, looked up by name."""
    return configs_dir() / "obstacles"


def urdf_path() -> Path:
    """The robot's URDF, `urdf/quadclimb.urdf`."""
    return data_root() / "urdf" / "quadclimb.urdf"


def repo_relative(path: str | Path) -> str:
    """How an artifact records a file: relative to `data_root()` when the file is inside it (so
    `configs/obstacles/step4cm.yaml` means the shipped obstacle, in a checkout and in a wheel
    alike), else relative to the working directory when inside that, else the absolute path,
    since no relative form of a file outside both would be found again from anywhere else.
    Always '/'-separated, so the same run writes the same text on every system."""
    resolved = Path(path).resolve()
    for base in (data_root(), Path.cwd().resolve()):
        if resolved.is_relative_to(base):
            return resolved.relative_to(base).as_posix()
    return resolved.as_posix()
