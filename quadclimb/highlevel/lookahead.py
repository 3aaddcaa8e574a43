"""Kinematic lookahead for the footstep planner: what a placement can be told without simulating it.

Two uses, both from kinematics and the terrain alone (microseconds per placement, against
0.1-0.5 s of simulation per move):

- **Screens**: a placement the leg cannot make is a failed child with a named kind, never
  simulated:
  - ``unreachable``: the target is out of the leg's reach from the current body pose, with
    `LookaheadSettings.reach_slack` to spare (the body moves during a move, so a target a few mm
    beyond the current reach is still made; measured: 3 of 1,241 reached moves on step2_6cm had no
    IK within limits from the start pose);
  - ``unstable_support``: the triangle of the other three feet is so thin that no CG position
    would sit `min_support_inradius` inside it once the foot lifts (its inradius is the best
    support margin the controller could reach);
  - ``on_edge``: the terrain height changes by more than `edge_height` within `edge_clearance` of
    the target's xy: the foot would land on a rim, half on a face. `rise_clearance` (None: the
    same) sets how far a rise (terrain higher than the target's, the foot of a riser) must be,
    apart from a drop (the target on a box, near its rim);
  - ``long_stance`` (only with `Lookahead.max_stance_m`, which the closed loop's replans set from
    the plan they replace, `ExecuteSettings.replan_stance_slack_m`): the placement would stretch
    the stance (`stance_length`) past that limit, and further than it already is.
- **Prediction**: the state a placement would reach if the move succeeds, for ranking placements
  before simulating them (the opt-in lazy expansion, `LookaheadSettings.lazy_margin`): the moved foot at its target, the other
  three where they are; the CG moved as the controller moves it, by the least shift that puts it
  `cg_margin` inside the triangle of the support feet (the CG potential stops pushing there: rho8),
  plus `body_follow` times the shift of the feet's centroid (the posture potential drags the body
  after the moving leg); the body's orientation kept, the joints from IK, the duration from the
  foot's travel at `predicted_foot_speed`. The planner's reward and V̂ of that state give the
  predicted Q̂(s, a) = R̂ + γ V̂(ŝ). Measured on the 1,241 reached moves of an exhaustive width-10
  search of step2_6cm: the error of the predicted score, within a depth, has a standard
  deviation of 0.8 (carrying the body with the centroid alone: 0.95), against a spread of the
  true scores of 1.3; most of what remains is the body's roll and the knees. Too coarse to
  decide which placements to simulate (`LookaheadSettings`), which is why the lazy expansion is
  off by default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadclimb.kinematics import Kinematics, body_frame_feet
from quadclimb.terrain import Terrain

SCREEN_KINDS = ("unreachable", "unstable_support", "on_edge", "long_stance")


def stance_length(feet: np.ndarray, heading: float = 0.0) -> float:
    """m: how far the foremost foot (4, 2+) is ahead of the rearmost along the direction of
    travel `heading` (rad from +x)."""
    along = np.asarray(feet, dtype=float)[:, :2] @ np.array([np.cos(heading), np.sin(heading)])
    return float(along.max() - along.min())


@dataclass(frozen=True)
class LookaheadSettings:
    """Screens and (opt-in) lazy expansion of the planner (not learned; defaults from
    measurements on the training obstacle step2_6cm, `scripts/measure_moves.py`).

    `lazy_margin`: None simulates every placement the screens pass. A number turns on the lazy
    expansion (`search.LazyExpansion`): a depth stops simulating once `width` simulated children
    score at least the best unsimulated prediction plus `lazy_margin` (score units), `lazy_batch`
    placements per round. Off by default because the predictions are not good enough to pay
    (issue 10, measured with an exhaustive width-10 search): within a depth the predicted score's
    error has a standard deviation of 0.8 on step2_6cm and 1.1 on step4cm, against a spread of
    the true scores of 1.3; simulating only the placements that keep the exhaustive beam needs
    85-90 % of them, and at margin 0.5 (60-70 %) the plan of step4cm took 14 footsteps instead of
    10 (return 8.94 instead of 9.11), so that it simulated only 8 % fewer moves in all.
    """

    reach_slack: float = 0.004  # m beyond the leg's reach from the current body pose
    min_support_inradius: float = 0.015  # m; reached moves had >= 46 mm on step2_6cm
    # m around the target's xy. The width-2 climb of four_heights needs a foothold within 1 mm
    # of a block's rim: at 1-3 mm the screen removed it and that climb failed (measured).
    edge_clearance: float = 0.0005
    edge_height: float = 0.005  # m of height change that makes an edge
    # m around the target's xy within which a rise (higher terrain: the foot of a riser) makes an
    # edge; None: `edge_clearance`. A foot at the foot of a riser cannot slide off it: it only
    # needs its radius and its landing error clear of the face.
    rise_clearance: float | None = None
    predicted_foot_speed: float = 0.041  # m/s of foot travel (fit to reached moves on step2_6cm)
    body_follow: float = 0.5  # of the feet centroid's shift (0.5 predicted best on step2_6cm)
    lazy_margin: float | None = None  # score units; None: no lazy expansion
    lazy_batch: int = 10  # placements per round


def _inradius(triangle_xy: np.ndarray) -> float:
    """m: radius of the circle inscribed in the triangle (3, 2)."""
    a, b, c = triangle_xy
    perimeter = float(np.linalg.norm(b - c) + np.linalg.norm(a - c) + np.linalg.norm(a - b))
    area = abs(float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))) / 2.0
    return 2.0 * area / perimeter if perimeter > 0.0 else 0.0


def _into_triangle(triangle_xy: np.ndarray, p: np.ndarray, margin: float) -> np.ndarray:
    """The point nearest `p` (2,) whose margin inside the triangle (3, 2) is at least `margin`:
    `p` itself if it has it, else its projection onto the triangle shrunk by `margin` about its
    incentre (the incentre itself if the triangle is thinner than that)."""
    a, b, c = triangle_xy
    sides = np.array([np.linalg.norm(b - c), np.linalg.norm(a - c), np.linalg.norm(a - b)])
    perimeter = float(sides.sum())
    if perimeter <= 0.0:
        return np.asarray(triangle_xy[0], dtype=float)
    incentre = sides @ triangle_xy / perimeter
    radius = _inradius(triangle_xy)
    scale = max(radius - margin, 0.0) / radius if radius > 0.0 else 0.0
    shrunk = incentre + (triangle_xy - incentre) * scale
    edges = [(shrunk[i], shrunk[(i + 1) % 3]) for i in range(3)]
    sides_of = [float((v[0] - u[0]) * (p[1] - u[1]) - (v[1] - u[1]) * (p[0] - u[0])) for u, v in edges]
    if all(x >= 0.0 for x in sides_of) or all(x <= 0.0 for x in sides_of):
        return np.asarray(p, dtype=float)
    best, best_d = incentre, np.inf
    for u, v in edges:
        uv = v - u
        t = min(max(float((p - u) @ uv) / max(float(uv @ uv), 1e-18), 0.0), 1.0)
        q = u + t * uv
        d = float(np.linalg.norm(q - p))
        if d < best_d:
            best, best_d = q, d
    return best


_RING = np.column_stack([np.cos(np.linspace(0, 2 * np.pi, 8, endpoint=False)), np.sin(np.linspace(0, 2 * np.pi, 8, endpoint=False))])


class Lookahead:
    """Screens and predictions on one terrain for one robot."""

    def __init__(self, kin: Kinematics, terrain: Terrain, settings: LookaheadSettings = LookaheadSettings(), cg_margin: float = 0.02,
                 heading: float = 0.0):
        """`cg_margin`: m, the support margin the controller's CG potential brings the CG to
        (its rho8); `heading`: rad, the direction of travel (the stance screen's axis)."""
        self.kin, self.terrain, self.settings, self.cg_margin, self.heading = kin, terrain, settings, cg_margin, heading
        # m: the `long_stance` screen's limit; None (the planner's own searches) screens nothing.
        # Not a setting: the closed loop derives it from the plan it follows (`ClosedLoopRun`).
        self.max_stance_m: float | None = None
        ik = kin._ik  # the leg's planar link lengths, for the reach test
        self._reach = None if ik is None else (np.abs(ik["L1"] - ik["L2"]), ik["L1"] + ik["L2"], ik["L0"])

    # -- screens ------------------------------------------------------------------------------
    def screen(self, omega: np.ndarray, feet: np.ndarray, foot: int, targets: np.ndarray) -> list[str | None]:
        """The screen kind each target (n, 3) of `foot` fails, or None; first failing screen wins,
        in the order of SCREEN_KINDS."""
        targets = np.asarray(targets, dtype=float).reshape(-1, 3)
        kinds: list[str | None] = [None] * len(targets)
        unreachable = self.unreachable(omega, foot, targets)
        support = [f for f in range(4) if f != foot]
        thin = _inradius(feet[support, :2]) < self.settings.min_support_inradius
        edges = self.on_edge(targets)
        too_long = self.stretches_stance(feet, foot, targets)
        for k in range(len(targets)):
            if unreachable[k]:
                kinds[k] = "unreachable"
            elif thin:
                kinds[k] = "unstable_support"
            elif edges[k]:
                kinds[k] = "on_edge"
            elif too_long[k]:
                kinds[k] = "long_stance"
        return kinds

    def stretches_stance(self, feet: np.ndarray, foot: int, targets: np.ndarray) -> np.ndarray:
        """(n,) bool: with `foot` at the target the stance would be longer than `max_stance_m`
        and than it is now (a stance already past the limit may still shorten or keep its
        length: the foot that has to catch up is the one the screen must let through)."""
        limit = self.max_stance_m
        if limit is None:
            return np.zeros(len(targets), dtype=bool)
        before = stance_length(feet, self.heading)
        moved = np.repeat(np.asarray(feet, dtype=float)[None, :, :2], len(targets), axis=0)
        moved[:, foot] = np.asarray(targets, dtype=float)[:, :2]
        after = np.array([stance_length(m, self.heading) for m in moved])
        return (after > limit) & (after > before + 1e-9)

    def unreachable(self, omega: np.ndarray, foot: int, targets: np.ndarray) -> np.ndarray:
        """(n,) bool: the target's distance from the leg's hip-pitch axis, in the body pose of
        `omega`, is outside the two-link annulus by more than `reach_slack` (joint limits are not
        screened: the body's own motion during a move changes them)."""
        if self._reach is None:
            return np.zeros(len(targets), dtype=bool)
        inner, outer, coxa = (v[foot] for v in self._reach)
        body = body_frame_feet(self.kin, omega, targets)
        d = np.einsum("ji,nj->ni", self.kin.rotations[foot, 0], body - self.kin.origins[foot, 0])
        r = np.hypot(d[:, 0], d[:, 1]) - coxa
        dist = np.hypot(r, d[:, 2])
        slack = self.settings.reach_slack
        return (dist > outer + slack) | (dist < inner - slack)

    def on_edge(self, targets: np.ndarray) -> np.ndarray:
        """(n,) bool: the height drops by more than `edge_height` from the target's xy to a ring
        of 8 points `edge_clearance` around it, or rises by more than that to a ring
        `rise_clearance` around it (the same ring when that is None)."""
        s = self.settings
        xy = np.asarray(targets, dtype=float)[:, :2]
        here = self.terrain.height(xy)[:, None]

        def ring_heights(radius: float) -> np.ndarray:
            ring = (xy[:, None, :] + radius * _RING[None]).reshape(-1, 2)
            return self.terrain.height(ring).reshape(len(xy), 8)

        around = ring_heights(s.edge_clearance)
        if s.rise_clearance is None:
            return np.max(np.abs(around - here), axis=1) > s.edge_height
        drops = np.max(here - around, axis=1) > s.edge_height
        rises = np.max(ring_heights(s.rise_clearance) - here, axis=1) > s.edge_height
        return drops | rises

    # -- prediction ---------------------------------------------------------------------------
    def predict(self, omega: np.ndarray, feet: np.ndarray, foot: int, target: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """The state a successful move of `foot` to `target` would reach: Ω (18,), feet (4, 3),
        CG (3,), and the predicted duration (s)."""
        target = np.asarray(target, dtype=float)
        after = feet.copy()
        after[foot] = target
        predicted = omega.copy()
        cg_before = self.kin.center_of_gravity(omega)
        support = [f for f in range(4) if f != foot]
        centroid_shift = after.mean(axis=0) - feet.mean(axis=0)
        shift = centroid_shift.copy()
        shift[:2] = _into_triangle(feet[support, :2], cg_before[:2], self.cg_margin) - cg_before[:2]
        shift[:2] += self.settings.body_follow * centroid_shift[:2]
        predicted[:3] += shift
        try:
            predicted[6:] = self.kin.leg_ik_batch(np.arange(4), body_frame_feet(self.kin, predicted, after), False).reshape(12)
        except ValueError:
            pass  # out of reach even without limits: keep the joints; the screen says unreachable
        cg = self.kin.center_of_gravity(predicted)
        duration = float(np.linalg.norm(target - feet[foot])) / self.settings.predicted_foot_speed
        return predicted, after, cg, duration
