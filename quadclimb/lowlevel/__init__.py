"""The single-foot controller (paper section III and appendix).

Pure-math parts, free of PyBullet and kinematics: `params` (the 20 parameters and their files),
`potentials` (each potential's value and gradient w.r.t. the moving foot, the support margin, the
body angles and the support feet), `vortex` (the field around obstacle faces) and `phases`
(which terms are on at a control step). `controller.py` chains them to the 18-d state.
`PotentialFieldPolicy` (`policy.py`) is that controller as a policy for the `FootMove-v0`
Gymnasium environment (`quadclimb.envs`); it imports no simulator either.
"""

from quadclimb.lowlevel.params import (
    DEFAULT_INITIAL,
    PARAM_NAMES,
    ControllerParams,
    load_params,
    log_scale_mask,
    lower_bounds,
    read_params_artifact,
    save_params,
    upper_bounds,
)
from quadclimb.lowlevel.phases import ActiveTerms, PhaseTracker, active_terms
from quadclimb.lowlevel.policy import PotentialFieldPolicy
from quadclimb.lowlevel.potentials import (
    cg_potential,
    constraint_potential,
    goal_potential,
    obstacle_geometry,
    orientation_potential,
    surface_potential,
)
from quadclimb.lowlevel.vortex import vortex_components, vortex_field

__all__ = [
    "DEFAULT_INITIAL",
    "PARAM_NAMES",
    "ActiveTerms",
    "ControllerParams",
    "PhaseTracker",
    "PotentialFieldPolicy",
    "active_terms",
    "cg_potential",
    "constraint_potential",
    "goal_potential",
    "load_params",
    "log_scale_mask",
    "lower_bounds",
    "obstacle_geometry",
    "orientation_potential",
    "read_params_artifact",
    "save_params",
    "surface_potential",
    "upper_bounds",
    "vortex_components",
    "vortex_field",
]
