"""quadclimb: learned quadruped obstacle negotiation on PyBullet (Lee, Shen, Yu, Singh, Ng)."""

# The one version string: pyproject.toml reads it (`[tool.setuptools.dynamic]`).
__version__ = "0.1.0"

# Gymnasium environments (`quadclimb.envs`), registered by entry-point strings so that
# `gymnasium.make("quadclimb/FootstepClimb-v0")` works after `import quadclimb` without importing
# the simulator here. `import quadclimb` still works without gymnasium installed.
try:
    from gymnasium.envs.registration import register as _register
    from gymnasium.envs.registration import registry as _registry
except ImportError:  # pragma: no cover - gymnasium is a dependency; a stripped install may lack it
    _register = None

ENV_IDS = {
    "quadclimb/FootstepClimb-v0": "quadclimb.envs.footstep:FootstepClimbEnv",
    "quadclimb/FootMove-v0": "quadclimb.envs.foot_move:FootMoveEnv",
}
if _register is not None:
    for _env_id, _entry_point in ENV_IDS.items():
        if _env_id not in _registry:
            _register(id=_env_id, entry_point=_entry_point)
