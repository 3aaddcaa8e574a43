"""Sweep alpha and beta of eq. 10 on one label set: margins held, delta, Bellman RMSE, and whether
test obstacles climb with each fit (issue 11, "alpha and beta chosen by a recorded sweep").

    python scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml \
        --alpha 0.001 0.01 0.1 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep

Every (alpha, beta) is fitted with one compiled `ValueQP`; its value file goes to
OUT/values/, and each `--climb NAME:WIDTH` is planned with it (`quadclimb plan`'s code, plan in
OUT/plans/). A finished row is saved at once in OUT/sweep.json, keyed on the sha256 of the labels
and the parameters, so an interrupted sweep continues where it stopped and a changed artifact
starts it afresh. OUT/table.md is the table for the README, with the fit the rule below prefers:
every margin held (delta > 0) first, then the most climbs, then the smaller Bellman RMSE.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path
from typing import Any

from quadclimb.artifacts import atomic_write_text, provenance, sha256_file
from quadclimb.highlevel.commands import run_plan
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.labels import load_labels
from quadclimb.highlevel.value import ValueQP, save_value
from quadclimb.parallel import make_executor


def climb_spec(text: str) -> tuple[str, int]:
    name, _, width = text.partition(":")
    return name, int(width or 10)


def row_key(alpha: float, beta: float) -> str:
    return f"a{alpha:g}_b{beta:g}"


def preference(row: dict[str, Any]) -> tuple:
    """Sort key, best first: every margin held, most climbs, smallest Bellman RMSE."""
    all_held = row["n_satisfied"] == row["n_tuples"] and row["delta"] > 0.0
    climbs = sum(c["success"] for c in row["climbs"].values())
    return (not all_held, -climbs, row["bellman_rmse"])


def table(rows: list[dict[str, Any]], climbs: list[tuple[str, int]]) -> str:
    head = "| alpha | beta | margins held | delta | Bellman RMSE | " + " | ".join(f"{n} (w{w})" for n, w in climbs) + " |"
    lines = [head, "|" + "---|" * (5 + len(climbs))]
    for r in sorted(rows, key=lambda r: (r["alpha"], r["beta"])):
        cells = []
        for name, _ in climbs:
            c = r["climbs"][name]
            cells.append(f"{'climbs' if c['success'] else 'no'} ({c['footsteps']} steps)")
        lines.append(f"| {r['alpha']:g} | {r['beta']:g} | {r['n_satisfied']}/{r['n_tuples']} | {r['delta']:.4f} | "
                     f"{r['bellman_rmse']:.3f} | " + " | ".join(cells) + " |")
    best = min(rows, key=preference)
    lines += ["", f"Preferred (every margin held, then most climbs, then smallest Bellman RMSE): "
                  f"alpha {best['alpha']:g}, beta {best['beta']:g}."]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--labels", type=Path, required=True)
    parser.add_argument("--params", type=Path, required=True, help="low-level parameters the plans use")
    parser.add_argument("--alpha", type=float, nargs="+", required=True)
    parser.add_argument("--beta", type=float, nargs="+", required=True)
    parser.add_argument("--gamma", type=float, default=0.9)
    parser.add_argument("--climb", type=climb_spec, nargs="*", default=[], help="NAME:WIDTH obstacles to plan with each fit")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()

    data, _ = load_labels(args.labels)
    inputs = {"labels_sha256": sha256_file(args.labels), "params_sha256": sha256_file(args.params), "gamma": args.gamma,
              "climb": [list(c) for c in args.climb]}
    record_path = args.out / "sweep.json"
    record = json.loads(record_path.read_text()) if record_path.exists() else {}
    if record.get("inputs") != inputs:
        record = {"inputs": inputs, "rows": {}}
    command = shlex.join(["python", *sys.argv])
    qp = ValueQP(data)
    with make_executor(args.workers) as executor:
        for alpha in args.alpha:
            for beta in args.beta:
                key = row_key(alpha, beta)
                if key in record["rows"]:
                    continue
                fit = qp.solve(alpha, beta, args.gamma)
                value_path = args.out / "values" / f"{key}.yaml"
                save_value(value_path, fit, FEATURE_NAMES, provenance(command=command, configs={"labels": args.labels}))
                row = {"alpha": alpha, "beta": beta, "delta": float(fit.delta), "n_satisfied": int(fit.n_satisfied),
                       "n_tuples": int(fit.n_tuples), "bellman_rmse": float(fit.bellman_rmse), "climbs": {}}
                for name, width in args.climb:
                    result, _ = run_plan(name, args.params, value_path, width, 15, args.workers, None, False,
                                         args.out / "plans" / key / name, None, command, executor=executor)
                    row["climbs"][name] = {"success": bool(result.success), "footsteps": len(result.best.transitions),
                                           "moves": int(result.moves_simulated)}
                record["rows"][key] = row
                atomic_write_text(record_path, json.dumps(record, indent=1) + "\n")
                print(f"{key}: {row['n_satisfied']}/{row['n_tuples']} margins, delta {row['delta']:.4f}, "
                      f"rmse {row['bellman_rmse']:.3f}, " + ", ".join(f"{n} {'climbs' if c['success'] else 'no'}"
                                                                     for n, c in row["climbs"].items()), flush=True)
    atomic_write_text(args.out / "table.md", table(list(record["rows"].values()), args.climb))
    print((args.out / "table.md").read_text())


if __name__ == "__main__":
    main()
