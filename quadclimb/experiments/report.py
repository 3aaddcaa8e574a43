"""A suite's `results.md` and plots, made from `results.json` alone (so they can be remade)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

from quadclimb.artifacts import atomic_write_text
from quadclimb.config import load_terrain
from quadclimb.highlevel.plan_io import default_terrain_path, load_plan
from quadclimb.robot import PACKAGE_ROOT
from quadclimb.schema import read_data_file
from quadclimb.terrain import Terrain

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

LEARNING_CURVE = PACKAGE_ROOT / "configs" / "params" / "lowlevel.curve.csv"


def _fmt(value: Any, unit: str = "", digits: int = 1) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}{unit}"
    return f"{value}{unit}"


def results_markdown(document: dict[str, Any]) -> str:
    cells = document["cells"]
    lines = [f"# Suite `{document['suite']}`", "",
             f"{sum(c['success'] for c in cells)} of {len(cells)} cells climb. Made by `quadclimb bench-suite --suite "
             f"{document['suite_file']}`; every number below is in `results.json`.", "",
             *([f"**Partial: {pending} of {pending + len(cells)} cells not made yet** (the same `bench-suite` command "
                f"makes them).", ""] if (pending := document.get("cells_pending", 0)) else []),
             "| obstacle | method | climbs | footsteps | simulated climb | planning wall | rollouts | min CG margin | "
             "max torque / cap | max tilt | open-loop replays under noise | failure kind |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in cells:
        noisy = f"{c['noisy_replay_successes']}/{c['noisy_replays']}" if c["success"] else "-"
        lines.append(
            f"| `{c['obstacle']}` | {c['method']} | {_fmt(c['success'])} | {c['footsteps'] if c['success'] else '-'} | "
            f"{_fmt(c['sim_time_s'], ' s') if c['success'] else '-'} | {_fmt(c['planning_wall_s'], ' s', 0)} | {c['rollouts']:,} | "
            f"{_fmt(1000 * c['min_cg_margin_m'] if c['min_cg_margin_m'] is not None else None, ' mm')} | "
            f"{_fmt(c['max_torque_fraction'], '', 2)} | {_fmt(c['max_body_tilt_deg'], ' deg')} | {noisy} | "
            f"{c['failure_kind'] or ''} |")
    lines += success_rates(cells)
    lines += margins_given_up(cells)
    rrt = [c for c in cells if c["planner"] == "rrt"]
    if rrt:
        lines += ["", "RRT cells: " + "; ".join(
            f"`{c['obstacle']}`: budget {c['budget_s']:.0f} s, {c['rrt_expansions']} extensions, tree of {c['rrt_tree_size']}, "
            f"furthest CG x {c['best_cg_x']:.3f} m, " + (f"goal after {c['time_to_goal_s']:.0f} s" if c["time_to_goal_s"] else "goal not reached")
            for c in rrt)]
    mh = document.get("max_height")
    if mh:
        probes = ", ".join(f"{p['height_cm']:g} cm {'yes' if p['success'] else 'no'}" for p in mh["probes"])
        probe_failures = "; ".join(f"{c['obstacle']}: {c['failure_kind']}" for c in mh.get("cells", []) if not c["success"])
        lines += ["", f"Max-height sweep ({mh['method']}, bisection to {mh['tolerance_cm']:g} cm, probes not counted above): tallest step climbed "
                      f"**{_fmt(mh['max_height_cm'], ' cm', 2)}**; robot body height standing {mh['standing_body_height_cm']:g} cm. "
                      f"Probes: {probes}. {mh.get('note', '')}" + (f" Why the failing probes fail: {probe_failures}." if probe_failures else "")]
    lines += ["", "Column notes: min CG margin is the smallest support-triangle margin of the three support feet over "
              "every control step of every footstep (negative while the moving foot is still down); max torque is "
              "over the noise-free open-loop replay; the failure kind says how the search stopped and what its "
              "deepest failed moves failed of.", ""]
    lines += robustness_markdown(document.get("robustness"))
    return "\n".join(lines)


def robustness_markdown(section: dict[str, Any] | None) -> list[str]:
    """Markdown lines for a suite's robustness runs (`experiments/robustness.py`): success per
    obstacle family, mode and noise level with the failure kinds, then per obstacle."""
    if not section:
        return []
    runs = section["runs"]
    seeds = section["seeds"]
    lines = ["", f"## Under noise: open-loop replay vs closed loop ({nominal_methods_text(section['method'])} nominal plans, seeds "
                 f"{seeds[0]}-{seeds[-1]}, {len(runs)} runs, {section['wall_s']:.0f} s of run wall time)", "",
             "| family | mode | noise | climbs | rate | failure kinds | footsteps (median, climbs) | replans (median) | wall per climb (median) |",
             "|---|---|---|---|---|---|---|---|---|"]
    if changes := section.get("execute"):
        lines[3:3] = ["The closed loop runs with the shipped `ExecuteSettings` except "
                      + ", ".join(f"`{k}` = {v!r}" for k, v in changes.items()) + " (the suite's `robustness.execute`).", ""]
    if pending := section.get("runs_pending", 0):
        lines[3:3] = [f"**Partial: {pending} of {pending + len(runs)} runs not made yet** (the same `bench-suite` command "
                      f"makes them). The rates below are of the runs made.", ""]
    level_order = {Path(level).stem: i for i, level in enumerate(section["noise"])}
    for r in sorted(section["rates"], key=lambda r: (r["family"], level_order.get(r["noise"], 0), r["mode"] != "open_loop")):
        kinds = ", ".join(f"{k} {n}" for k, n in r["failure_kinds"].items()) or "-"
        lines.append(f"| {r['family']} | {r['mode'].replace('_', '-')} | {r['noise']} | {r['climbs']}/{r['runs']} | "
                     f"{100 * r['climbs'] / r['runs']:.0f}% | {kinds} | {_fmt(r['median_footsteps'], '', 0)} | "
                     f"{_fmt(r['median_replans'], '', 0)} | {_fmt(r['median_wall_s'], ' s')} |")
    totals: dict[tuple[str, str], list[bool]] = {}
    by_obstacle: dict[str, dict[tuple[str, str], list[bool]]] = {}
    for run in runs:
        totals.setdefault((run["mode"], run["noise"]), []).append(run["success"])
        by_obstacle.setdefault(run["obstacle"], {}).setdefault((run["mode"], run["noise"]), []).append(run["success"])
    columns = sorted(totals, key=lambda k: (level_order.get(k[1], 0), k[0] != "open_loop"))
    lines += ["", "Per obstacle (climbs / seeds):", "",
              "| obstacle | " + " | ".join(f"{m.replace('_', '-')} {n}" for m, n in columns) + " |",
              "|---|" + "---|" * len(columns)]
    for obstacle, by_key in by_obstacle.items():
        lines.append(f"| `{obstacle}` | " + " | ".join(f"{sum(by_key.get(k, []))}/{len(by_key.get(k, []))}" for k in columns) + " |")
    lines.append("| all | " + " | ".join(f"**{sum(totals[k])}/{len(totals[k])}** ({100 * sum(totals[k]) / len(totals[k]):.0f}%)"
                                         for k in columns) + " |")
    lines += ["", "Both modes of one seed meet one noisy world (the same moved boxes, friction, masses, torque caps "
                  "and servo-noise stream); `no_plan`: the planner found no climb in its own noise-free world, so "
                  "neither mode is run. Wall per climb is one run's, in one worker process.", ""]
    return lines


def nominal_methods_text(method: str | dict[str, str]) -> str:
    """A robustness section's nominal method(s) in words: `robust10`, or `robust10 at mild,
    robust10_hard at hard` when each level has its own plans."""
    if isinstance(method, str):
        return method
    return ", ".join(f"{m} at {level}" for level, m in method.items())


def nominal_methods(method: str | dict[str, str]) -> set[str]:
    """The method names of a robustness section's `method` record."""
    return {method} if isinstance(method, str) else set(method.values())


def margins_given_up(cells: list[dict[str, Any]]) -> list[str]:
    """Markdown lines naming the cells whose plan gave up a robust margin its method asked for,
    because no plan kept it (`plan_footsteps`: the slip tolerance, then the perturbed worlds);
    empty when none did. Cells made before they recorded it count as none."""
    given_up = []
    for c in cells:
        what = []
        if c.get("slip_fallback_from") is not None:
            what.append(f"support slip {1000 * c['slip_fallback_from']:g} mm -> the default")
        if c.get("perturbed_fallback_from") is not None:
            what.append(f"{c['perturbed_fallback_from']} perturbed worlds -> none")
        if what:
            given_up.append(f"`{c['obstacle']}` x {c['method']} ({', '.join(what)})")
    if not given_up:
        return []
    return ["", "Plans found only after giving up a margin their method asks for (no plan kept it): "
                + "; ".join(given_up) + "."]


def success_rates(cells: list[dict[str, Any]]) -> list[str]:
    """Markdown lines: per family with more than one obstacle, each method's cells that climb
    out of its cells there (the ablation's rates over generated layouts); empty when no family
    has several obstacles."""
    families: dict[str, dict[str, list[bool]]] = {}
    for c in cells:
        families.setdefault(c["family"], {}).setdefault(c["method"], []).append(bool(c["success"]))
    several = {f: by_method for f, by_method in families.items() if max(len(v) for v in by_method.values()) > 1}
    if not several:
        return []
    lines = ["", "Success rates (cells that climb / cells, per family and method):", "",
             "| family | method | climbs | rate |", "|---|---|---|---|"]
    for family, by_method in several.items():
        for method, outcomes in by_method.items():
            lines.append(f"| {family} | {method} | {sum(outcomes)}/{len(outcomes)} | {100 * sum(outcomes) / len(outcomes):.0f}% |")
    return lines


def write_report(out: Path) -> list[Path]:
    """results.md and the plots beside results.json; returns the files written."""
    out = Path(out)
    document = read_data_file(out / "results.json")
    cells = document["cells"]
    written = [atomic_write_text(out / "results.md", results_markdown(document))]
    methods = list(dict.fromkeys(c["method"] for c in cells))

    def save(fig, name: str) -> None:
        path = out / name
        tmp = path.with_suffix(".tmp.png")
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
        plt.close(fig)
        tmp.replace(path)
        written.append(path)

    for family, key, label in (("step", "height_cm", "step height (cm)"), ("angled_step", "angle_deg", "step angle (deg)")):
        rows = [c for c in cells if c["family"] == family]
        if not rows:
            continue
        fig, ax = plt.subplots(figsize=(5, 3))
        for m in methods:
            pts = sorted((c[key], float(c["success"])) for c in rows if c["method"] == m)
            if pts:
                ax.plot(*zip(*pts), "o-", label=m)
        ax.set_xlabel(label)
        ax.set_ylabel("climbs (1 = yes)")
        ax.set_ylim(-0.1, 1.1)
        ax.legend(fontsize=8)
        ax.set_title(f"{document['suite']}: success vs {label.split(' (')[0]}")
        save(fig, f"success_vs_{key.split('_')[0]}.png")

    fig, ax = plt.subplots(figsize=(max(5, 0.45 * len(cells)), 3.2))
    names = [f"{c['obstacle']}\n{c['method']}" for c in cells]
    ax.bar(range(len(cells)), [c["planning_wall_s"] for c in cells], color=["tab:green" if c["success"] else "tab:red" for c in cells])
    ax.set_xticks(range(len(cells)), names, rotation=90, fontsize=6)
    ax.set_ylabel("planning wall (s)")
    ax.set_title("planning time per cell (green: climbs, red: no climb)")
    save(fig, "planning_time.png")

    if LEARNING_CURVE.is_file():
        data = np.genfromtxt(LEARNING_CURVE, delimiter=",", names=True)
        fig, ax = plt.subplots(figsize=(5, 3))
        ax.plot(data["iteration"], data["objective"], "o-")
        ax.set_xlabel("hill-climbing iteration")
        ax.set_ylabel("PEGASUS objective")
        ax.set_title("policy search behind the shipped controller")
        save(fig, "learning_curve.png")

    section = document.get("robustness")
    if section and section["runs"]:
        fig, ax = plt.subplots(figsize=(5, 3.2))
        levels = ["none"] + list(section["noise"])  # the noise-free climbs: the nominal plans
        methods = nominal_methods(section["method"])
        nominal = [c["success"] for c in cells if c["method"] in methods]  # every level's plans
        obstacles = {c["obstacle"] for c in cells if c["method"] in methods}
        # At `none` only the plans themselves (the planner's world): a closed-loop run at `none`
        # is not the plan (README, "Closed loop under noise"), so neither line starts there.
        ax.plot([0], [100 * sum(nominal) / max(1, len(nominal))], "D", color="grey", label="noise-free plans")
        for mode, style in (("open_loop", "s--"), ("closed_loop", "o-")):
            rates = []
            for level in section["noise"]:
                outcomes = [r["success"] for r in section["runs"] if r["mode"] == mode and r["noise"] == level]
                rates.append(100 * sum(outcomes) / len(outcomes) if outcomes else float("nan"))
            ax.plot(range(1, len(levels)), rates, style, label=mode.replace("_", "-"))
        ax.set_xticks(range(len(levels)), levels)
        ax.set_xlabel("noise level")
        ax.set_ylabel("runs that climb (%)")
        ax.set_ylim(-5, 105)
        ax.legend(fontsize=8)
        ax.set_title(f"{document['suite']}: success vs noise ({len(obstacles)} obstacles)", fontsize=9)
        save(fig, "success_vs_noise.png")

    for c in cells + document.get("max_height", {}).get("cells", []):
        written.append(plot_top_view(out, c, plt))
    return written


def plot_top_view(out: Path, cell: dict[str, Any], plt) -> Path:
    """The footstep plan seen from above over the terrain's height map."""
    plan_json = out / cell["plan"]
    plan = read_data_file(plan_json)
    cfg = load_terrain(default_terrain_path(load_plan(plan_json)))
    terrain = Terrain.from_config(cfg)
    xs, ys = np.linspace(-0.2, 0.5, 141), np.linspace(-0.3, 0.3, 121)
    gx, gy = np.meshgrid(xs, ys)
    heights = terrain.height(np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape)
    fig, ax = plt.subplots(figsize=(5, 4))
    image = ax.imshow(100 * heights, origin="lower", extent=(xs[0], xs[-1], ys[0], ys[-1]), cmap="Greys", vmin=0, vmax=max(1.0, 100 * float(heights.max())))
    fig.colorbar(image, ax=ax, label="terrain height (cm)")
    colors = {"lf": "tab:blue", "rf": "tab:orange", "lr": "tab:green", "rr": "tab:red"}
    for k, step in enumerate(plan["footsteps"]):
        x, y, _ = step["target"]
        ok = step["status"] == "reached"
        ax.plot(x, y, "o" if ok else "x", color=colors[step["foot"]], ms=5)
        ax.annotate(str(k), (x, y), fontsize=5, xytext=(2, 2), textcoords="offset points")
    for foot, color in colors.items():
        ax.plot([], [], "o", color=color, label=foot)
    ax.axvline(cfg.goal_x, color="gold", lw=1, label="goal x")
    ax.legend(fontsize=6, loc="upper left")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{cell['obstacle']} x {cell['method']}: {'climbs' if cell['success'] else 'no climb'}", fontsize=9)
    path = plan_json.parent / "top_view.png"
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=100, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(path)
    return path

