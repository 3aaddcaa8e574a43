"""The one build step pyproject.toml cannot declare: ship `configs/` and `urdf/` inside the wheel.

Both folders stay at the repository's top (that is where people edit and diff them), but a wheel
installs only packages, so the build copies them to `quadclimb/_data/`, where
`quadclimb.resources.data_root()` finds them. An editable install skips the copy: it imports the
package from the checkout, whose top already holds the folders, and a copy would go stale.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
DATA_DIRS = ("configs", "urdf")
# What a run leaves in those folders that is not data (see .gitignore): a policy-search checkpoint,
# an atomic write's temporary file (`.name.*.tmp`).
NOT_DATA = shutil.ignore_patterns("*.checkpoint.json", ".*", "__pycache__")


class BuildWithData(build_py):
    def run(self) -> None:
        super().run()
        if self.editable_mode:
            return
        target = Path(self.build_lib) / "quadclimb" / "_data"
        # build/ persists between builds: start empty so a file deleted from configs/ is not shipped.
        shutil.rmtree(target, ignore_errors=True)
        for name in DATA_DIRS:
            shutil.copytree(HERE / name, target / name, ignore=NOT_DATA)


setup(cmdclass={"build_py": BuildWithData})
