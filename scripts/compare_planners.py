"""Plan one obstacle with the exhaustive planner and with each piece of the screened one, and say
what each piece simulates and whether it still finds the exhaustive plan (issue 10).

    .venv/bin/python scripts/compare_planners.py --obstacle four_heights --beam-width 2
    .venv/bin/python scripts/compare_planners.py --obstacle four_heights --beam-width 2 --edge-clearance 0.003
    .venv/bin/python scripts/compare_planners.py --obstacle step4cm --lazy-margin 0.5

Planners: `exhaustive` (every placement to its end; the centering phase shared, which changes
nothing), `screens` (kinematic screens only), `early_ends` (early ends only), `screened` (both:
the default), and with `--lazy-margin M` also `lazy` (the default plus the opt-in lazy
expansion). Per planner: whether it climbs, footsteps, discounted return, moves simulated,
seconds simulated, screened placements, early ends, and whether its footsteps are the
exhaustive plan's. Deterministic but for the wall time (shipped parameters and value).
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Sequence

from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.lookahead import LookaheadSettings
from quadclimb.highlevel.mdp import PlannerSettings
from quadclimb.highlevel.planner import plan_footsteps
from quadclimb.highlevel.value import load_value
from quadclimb.lowlevel.move import EARLY_END_KINDS
from quadclimb.lowlevel.params import load_params
from quadclimb.parallel import make_executor
from quadclimb.resources import configs_dir


def planners(lazy_margin: float | None, edge_clearance: float | None) -> dict[str, PlannerSettings]:
    look = LookaheadSettings() if edge_clearance is None else LookaheadSettings(edge_clearance=edge_clearance)
    default = PlannerSettings(lookahead=look)
    out = {
        "exhaustive": PlannerSettings.exhaustive(),
        "screens": dataclasses.replace(default, early_ends=None),
        "early_ends": dataclasses.replace(default, lookahead=None),
        "screened": default,
    }
    if lazy_margin is not None:
        out["lazy"] = dataclasses.replace(default, lookahead=dataclasses.replace(look, lazy_margin=lazy_margin))
    return out


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--obstacle", required=True)
    parser.add_argument("--beam-width", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--lazy-margin", type=float, default=None, help="also plan with the lazy expansion at this margin")
    parser.add_argument("--edge-clearance", type=float, default=None, help="m, the on_edge screen's (default: the planner's)")
    args = parser.parse_args(argv)
    terrain = load_terrain(resolve_obstacle(args.obstacle))
    params = load_params(configs_dir() / "params" / "lowlevel.yaml")
    value = load_value(configs_dir() / "params" / "value.yaml", FEATURE_NAMES)
    reference = None
    print("| planner | climbs | footsteps | return | moves | seconds simulated | screened | early ends | exhaustive plan | wall |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with make_executor(args.workers) as executor:
        for name, settings in planners(args.lazy_margin, args.edge_clearance).items():
            r = plan_footsteps(terrain, params, value.value, executor, width=args.beam_width, settings=settings)
            path = [a.index for a in r.best.path]
            reference = path if reference is None else reference
            early = {k: v for k, v in r.move_outcomes.items() if k in EARLY_END_KINDS}
            print(f"| {name} | {'yes' if r.success else 'no'} | {len(path)} | {r.best.g:.3f} | {r.moves_simulated} | "
                  f"{r.simulated_s:.0f} | {sum(r.screened.values())} {r.screened or ''} | {sum(early.values())} {early or ''} | "
                  f"{'yes' if path == reference else 'no'} | {r.wall_s:.0f} s |", flush=True)


if __name__ == "__main__":
    main()
