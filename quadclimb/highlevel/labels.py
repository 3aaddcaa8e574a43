"""`quadclimb label-footsteps`: the partially supervised training set of section IV-C.

1. One successful footstep sequence on the training terrain (the paper: 16 footsteps up the
   2.6 cm step). Either searched for with the simulator — a beam search whose heuristic is plain
   progress toward the goal, `-(cg_to_goal + feet_to_goal_mean) * PROGRESS_HEURISTIC_WEIGHT`,
   no learned value, over the planner's placements or only those with a stride up to
   `demo_max_stride` (3 cm gives the paper's 16 footsteps on the 2.6 cm step; the full grid's
   7 cm strides climb it in 10) — or given by hand: a YAML file listing each footstep's (dx, dy)
   placement offset (see `load_hand_labels`). Its actions are the (assumed) optimal a*_i.
2. For each state s_i of that sequence, suboptimal placements a_i by documented rules (footnote
   10: "clearly suboptimal or inappropriate"), each simulated from s_i:
   - `short`: a stride 3 or 5 cm shorter than a*;
   - `backward`: 1, 3 or 5 cm behind the nominal position;
   - `edge`: the foot centre 5 mm before or after the face of the box ahead of it (an edge);
   - `destabilise`: a* moved 3 or 4.5 cm sideways, out or in (a thin or lopsided support triangle);
   - `overreach`: a stride 5 or 8 cm longer than a*, and at least `OVERREACH_DX` (10 cm, 3 cm past
     the planner's longest) and 3 cm more from the nominal position: at or past the leg's reach
     whatever a* is (from a 3 cm a*, a stride of 8 cm is a good move, not an inappropriate one:
     40 of 108 such alternatives completed with more reward than a*, measured);
   each at lateral offsets a*.dy + {-1.5, 0, +1.5} cm (`edge`, `short`, `backward`, `overreach`)
   — 25 per state (31 where a box face lies ahead), as in the paper's 400 tuples over 16 states.
   Most of them complete (the failed ones say little to a value function that the search only
   asks about completed moves).
3. Each tuple stores the features of s_i, F(s_i, a*_i), F(s_i, a_i), both rewards and whether
   each successor is terminal (the goal reached, or the move failed: the fit, like the search,
   gives it no future): everything `fit-value` needs, so fitting never runs the simulator.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from quadclimb.artifacts import read_artifact, write_artifact
from quadclimb.config import TerrainConfig
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.mdp import FootAction, FootstepMDP, PlannerSettings, PlanState
from quadclimb.highlevel.planner import ExpandJob, plan_footsteps, run_expand_jobs
from quadclimb.highlevel.value import ValueDataset
from quadclimb.lowlevel.params import ControllerParams
from quadclimb.parallel import Executor, SerialExecutor
from quadclimb.robot import LEG_NAMES
from quadclimb.schema import ConfigError, read_yaml_file

LABELS_KIND = "footstep_labels"
HAND_KIND = "footstep_hand_labels"
PROGRESS_HEURISTIC_WEIGHT = 50.0
EDGE_GAP = 0.005  # m, foot centre before / after a box face for the `edge` rule
OVERREACH_DX = 0.10  # m from the nominal position: the shortest `overreach` stride
DY_VARIANTS = (-0.015, 0.0, 0.015)


def progress_heuristic(phi: np.ndarray) -> np.ndarray:
    """The hand-written stand-in for V̂ used to find the demonstration: progress only."""
    i_cg, i_feet = FEATURE_NAMES.index("cg_to_goal"), FEATURE_NAMES.index("feet_to_goal_mean")
    return -PROGRESS_HEURISTIC_WEIGHT * (phi[:, i_cg] + phi[:, i_feet])


def load_hand_labels(path: Path) -> list[tuple[float, float]]:
    """A hand-labelled demonstration:
    ```yaml
    schema_version: 1
    kind: footstep_hand_labels
    steps: [[0.05, 0.0], [0.07, 0.015], ...]   # (dx, dy) m per footstep, crawl order from LF
    ```"""
    document = read_yaml_file(Path(path))
    if not isinstance(document, dict) or document.get("kind") != HAND_KIND:
        raise ConfigError(path, "kind", repr(HAND_KIND))
    extra = sorted(set(document) - {"schema_version", "kind", "steps", "description"})
    if extra:
        raise ConfigError(path, extra[0], "no such key (known: schema_version, kind, steps, description)")
    steps = document.get("steps")
    if not isinstance(steps, list) or not steps:
        raise ConfigError(path, "steps", "a non-empty list of [dx, dy] offsets in m")
    out = []
    for k, step in enumerate(steps):
        ok = isinstance(step, list) and len(step) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in step
        )
        if not ok:
            raise ConfigError(path, f"steps[{k}]", f"[dx, dy] in m, got {step!r}")
        out.append((float(step[0]), float(step[1])))
    return out


def action_at(mdp: FootstepMDP, state: PlanState, dx: float, dy: float, index: int = -1) -> FootAction:
    """A placement at any (dx, dy) from the nominal position (not only the 15-grid)."""
    return mdp.placements(state, [(dx, dy)], first_index=index)[0]


def suboptimal_actions(mdp: FootstepMDP, state: PlanState, best: FootAction) -> list[tuple[str, FootAction]]:
    dx0, dy0 = best.offset
    side = 1.0 if LEG_NAMES[state.next_foot][0] == "l" else -1.0  # +y is outward for left feet
    rules: list[tuple[str, float, float]] = []
    for dy in DY_VARIANTS:
        rules += [("short", dx0 - 0.03, dy0 + dy), ("short", dx0 - 0.05, dy0 + dy)]
        rules += [("backward", -0.01, dy0 + dy), ("backward", -0.03, dy0 + dy), ("backward", -0.05, dy0 + dy)]
        rules += [("overreach", max(dx0 + 0.05, OVERREACH_DX), dy0 + dy),
                  ("overreach", max(dx0 + 0.08, OVERREACH_DX + 0.03), dy0 + dy)]
    for sideways in (0.03, 0.045):
        rules += [("destabilise", dx0, dy0 + sideways * side), ("destabilise", dx0, dy0 - sideways * side)]
    face = _face_ahead(mdp, state, best)
    if face is not None:
        nominal_x = mdp.nominal_position(state, state.next_foot)[0]
        for gap in (-EDGE_GAP, EDGE_GAP):
            for dy in DY_VARIANTS:
                rules.append(("edge", face + gap - nominal_x, dy0 + dy))
    out, seen = [], {(round(dx0, 6), round(dy0, 6))}
    for name, dx, dy in rules:
        key = (round(dx, 6), round(dy, 6))
        if key in seen:
            continue
        seen.add(key)
        out.append((name, action_at(mdp, state, dx, dy)))
    return out


def _face_ahead(mdp: FootstepMDP, state: PlanState, best: FootAction) -> float | None:
    """x of the nearest box face (a rise in terrain height) ahead of the moving foot, within
    15 cm along its path, found on the height map."""
    foot = state.feet[state.next_foot]
    xs = foot[0] + np.linspace(0.0, 0.15, 151)
    heights = mdp.world.terrain.height(np.column_stack([xs, np.full_like(xs, foot[1])]))
    rises = np.nonzero(np.diff(heights) > 1e-4)[0]
    return None if rises.size == 0 else float(0.5 * (xs[rises[0]] + xs[rises[0] + 1]))


@dataclass
class LabelledState:
    index: int
    next_foot: int
    phi: np.ndarray
    best_offset: tuple[float, float]
    best_reward: float
    best_phi_next: np.ndarray
    suboptimal: list[dict[str, Any]]
    best_terminal: bool = False  # the demonstration's move reached the goal (its last one)


def label_footsteps(
    terrain: TerrainConfig,
    params: ControllerParams,
    settings: PlannerSettings = PlannerSettings(),
    executor: Executor | None = None,
    width: int = 10,
    hand_steps: list[tuple[float, float]] | None = None,
    on_progress: Callable[[str], None] | None = None,
    demo_max_stride: float | None = None,
) -> list[LabelledState]:
    """The demonstration and its suboptimal alternatives, all simulated. `demo_max_stride` (m):
    the searched demonstration uses only placements with dx up to it (None: every placement of
    `settings`); the alternatives are simulated with `settings` either way."""
    executor = executor or SerialExecutor()
    say = on_progress or (lambda _msg: None)
    mdp = FootstepMDP(terrain, params, settings)
    try:
        if hand_steps is None:
            say("searching for a demonstration (beam search on progress)")
            demo_settings = settings
            if demo_max_stride is not None:
                strides = tuple(dx for dx in settings.stride_dx if dx <= demo_max_stride + 1e-12)
                if not strides:
                    raise ConfigError("<command line>", "--demo-max-stride", f"at least the shortest stride {min(settings.stride_dx)} m")
                demo_settings = dataclasses.replace(settings, stride_dx=strides)
            found = plan_footsteps(terrain, params, progress_heuristic, executor, width=width, settings=demo_settings)
            if not found.success:
                raise ConfigError(terrain.path, "<terrain>", "a terrain on which the progress-only beam search finds a climb")
            transitions = list(found.best.transitions)
            states = [found.root] + [t.state for t in transitions[:-1]]
            best_actions = [t.action for t in transitions]
        else:
            states, best_actions, transitions = [mdp.root()], [], []
            for k, (dx, dy) in enumerate(hand_steps):
                action = action_at(mdp, states[-1], dx, dy)
                t = mdp.step(states[-1], action)
                if t.failed:
                    raise ConfigError("<hand labels>", f"steps[{k}]", f"a placement the controller can reach (it ended {t.info['record'].status})")
                best_actions.append(action)
                transitions.append(t)
                states.append(t.state)
            states = states[:-1]
        labelled = []
        for i, (state, action, t) in enumerate(zip(states, best_actions, transitions)):
            alternatives = suboptimal_actions(mdp, state, action)
            say(f"state {i + 1}/{len(states)}: {len(alternatives)} suboptimal placements")
            jobs = [ExpandJob.of(mdp, state, a) for _, a in alternatives]
            results = run_expand_jobs(executor, jobs)
            subs = []
            for (rule, a), r in zip(alternatives, results):
                subs.append(
                    {
                        "rule": rule,
                        "offset": list(a.offset),
                        "target": list(a.target),
                        "status": r.info["record"].status,
                        "reward": float(r.reward),
                        "terminal": bool(r.terminal),
                        "phi_next": mdp.features(r.state),
                    }
                )
            labelled.append(
                LabelledState(i, state.next_foot, mdp.features(state), action.offset, float(t.reward), mdp.features(t.state), subs,
                              bool(t.terminal))
            )
        return labelled
    finally:
        mdp.close()


def save_labels(path: Path, labelled: list[LabelledState], prov: dict[str, Any]) -> Path:
    payload = {
        "feature_names": list(FEATURE_NAMES),
        "states": [
            {
                "index": s.index,
                "next_foot": LEG_NAMES[s.next_foot],
                "phi": s.phi,
                "optimal": {"offset": list(s.best_offset), "reward": s.best_reward, "terminal": s.best_terminal,
                            "phi_next": s.best_phi_next},
                "suboptimal": s.suboptimal,
            }
            for s in labelled
        ],
    }
    return write_artifact(path, LABELS_KIND, payload, prov)


def load_labels(path: Path) -> tuple[ValueDataset, dict[str, Any]]:
    """The labels as the arrays of eq. 10 (one row per (s_i, a*_i, a_i) tuple). Whether each
    successor is terminal comes from its `terminal` entry; labels from before they recorded it
    have none, and load as they were fitted then: no successor terminal."""
    document = read_artifact(path, LABELS_KIND)
    names = document.get("feature_names")
    if names != list(FEATURE_NAMES):
        raise ConfigError(path, "feature_names", f"this quadclimb's {len(FEATURE_NAMES)} features in order (labels from another version?)")
    keys = ("phi_s", "phi_next_opt", "r_opt", "phi_next_sub", "r_sub", "state_id", "done_opt", "done_sub")
    rows: dict[str, list] = {k: [] for k in keys}
    recorded = []
    try:
        for i, state in enumerate(document["states"]):
            for sub in state["suboptimal"]:
                rows["phi_s"].append(state["phi"])
                rows["phi_next_opt"].append(state["optimal"]["phi_next"])
                rows["r_opt"].append(state["optimal"]["reward"])
                rows["phi_next_sub"].append(sub["phi_next"])
                rows["r_sub"].append(sub["reward"])
                rows["state_id"].append(i)
                rows["done_opt"].append(state["optimal"].get("terminal", False))
                rows["done_sub"].append(sub.get("terminal", False))
                recorded += ["terminal" in state["optimal"], "terminal" in sub]
    except (KeyError, TypeError) as error:
        raise ConfigError(path, "states", f"states with phi, optimal and suboptimal entries ({error!r})") from None
    if any(recorded) and not all(recorded):
        raise ConfigError(path, "states", "a terminal entry on every optimal and suboptimal move, or on none")
    for key in ("done_opt", "done_sub"):
        if not all(isinstance(v, bool) for v in rows[key]):
            raise ConfigError(path, "states", "terminal entries that are true or false")
    arrays = {k: np.asarray(rows[k], dtype=float) for k in keys[:6]}
    arrays["state_id"] = arrays["state_id"].astype(int)
    done = {k: np.asarray(rows[k], dtype=bool) for k in keys[6:]}
    return ValueDataset(**arrays, **done), document
