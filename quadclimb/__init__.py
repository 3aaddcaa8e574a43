"""quadclimb: learned quadruped obstacle negotiation on PyBullet (Lee, Shen, Yu, Singh, Ng)."""

# The one version string: pyproject.toml reads it (`[tool.setuptools.dynamic]`).
__version__ = "0.1.0"
