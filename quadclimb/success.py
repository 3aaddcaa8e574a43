"""The one success rule of a climb (DESIGN.md "Terrain files"), testable without physics.

A climb succeeds when all four feet and the CG are beyond the terrain's `goal.x`, the robot
stands on its four feet with |roll| and |pitch| below `UPRIGHT_LIMIT_DEG`, and no link other than
a foot touched the terrain on the way. The planner's goal test, the replay's verdict and anything
later that judges a climb call `climb_failures`; nothing else restates the rule.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from quadclimb.robot import LEG_NAMES

UPRIGHT_LIMIT_DEG = 15.0  # a climb ends standing with |roll|, |pitch| below this


def climb_failures(
    feet: np.ndarray,
    cg: np.ndarray,
    rpy: np.ndarray,
    feet_in_contact: np.ndarray,
    non_foot_touches: Mapping[str, float],
    goal_x: float,
    upright_limit_deg: float = UPRIGHT_LIMIT_DEG,
) -> list[str]:
    """Why a climb did not succeed (empty: it did). DESIGN.md's test: all four feet (4, 3) m and
    the CG (3,) m beyond `goal_x`, all four feet touching the terrain, |roll| and |pitch| of
    `rpy` (3,) rad below `upright_limit_deg`, and no non-foot link touching the terrain on the
    way (`non_foot_touches`: link name -> s of its first touch)."""
    reasons = []
    behind = [f"{LEG_NAMES[i]} x = {feet[i, 0]:.3f} m" for i in range(4) if not feet[i, 0] > goal_x]
    if behind:
        reasons.append(f"feet not beyond goal x = {goal_x:.3f} m: " + ", ".join(behind))
    if not cg[0] > goal_x:
        reasons.append(f"CG x = {cg[0]:.3f} m not beyond goal x = {goal_x:.3f} m")
    lifted = [LEG_NAMES[i] for i in range(4) if not feet_in_contact[i]]
    if lifted:
        reasons.append("feet not touching the terrain at the end: " + ", ".join(lifted))
    for name, angle in (("roll", rpy[0]), ("pitch", rpy[1])):
        deg = math.degrees(abs(float(angle)))
        if not deg < upright_limit_deg:
            reasons.append(f"|{name}| = {deg:.1f} deg, not below {upright_limit_deg:g} deg")
    for link, t in sorted(non_foot_touches.items(), key=lambda kv: kv[1]):
        reasons.append(f"non-foot link {link} touched the terrain at t = {t:.2f} s")
    return reasons


def climbed(
    feet: np.ndarray,
    cg: np.ndarray,
    rpy: np.ndarray,
    feet_in_contact: np.ndarray,
    non_foot_touches: Mapping[str, float],
    goal_x: float,
    upright_limit_deg: float = UPRIGHT_LIMIT_DEG,
) -> bool:
    """True when `climb_failures` finds nothing."""
    return not climb_failures(feet, cg, rpy, feet_in_contact, non_foot_touches, goal_x, upright_limit_deg)
