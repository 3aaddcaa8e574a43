"""The options several `quadclimb` commands share, each defined once (issue 9, "CLI conventions").

A command declares `out: OutOption = Path("x.yaml")` and gets the same spelling, short flag and
help as every other command. What an option means in one command (what `--out` holds, say) is in
that command's description, so the shared help stays true everywhere:

- `--out/-o PATH`: where the command writes its result (a file or a directory);
- `--obstacle NAME|PATH`: a terrain file, or a shipped obstacle's name; no short flag;
- `--params PATH`: low-level controller parameters, by default the shipped trained ones;
- `--gif PATH`: also render the motion to this GIF;
- `--noise-seed N`: run under the noise model's perturbations drawn from this seed;
- `--workers N`: worker processes, by default the machine's core count (with `--backend ray`,
  Ray actors, by default one per CPU of the cluster);
- `--backend local|ray` and `--ray-address ADDRESS` (or `RAY_ADDRESS`): where the workers run,
  wherever a command has `--workers`;
- `--beam-width N`: the footstep beam search's width (image sizes are `--width/--height`);
- `--quiet/-q`: no progress bar (there is none anyway when stderr is not a terminal).
"""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from quadclimb.parallel import default_workers

DEFAULT_WORKERS = default_workers()

OutOption = Annotated[
    Optional[Path],
    typer.Option("--out", "-o", help="Output file or directory (the command's description says which)."),
]
_OBSTACLE = typer.Option("--obstacle", help="Terrain YAML: a path, or a shipped obstacle's name (`step4cm` or `step4cm.yaml`).")
ObstacleOption = Annotated[str, _OBSTACLE]
OptionalObstacleOption = Annotated[Optional[str], _OBSTACLE]  # the same option where it may be left out
ParamsOption = Annotated[
    Optional[Path],
    typer.Option("--params", help="Low-level controller parameters (default: the shipped trained ones)."),
]
GifOption = Annotated[
    Optional[Path],
    typer.Option("--gif", help="Also render the motion to this GIF file."),
]
NoiseSeedOption = Annotated[
    Optional[int],
    typer.Option(
        "--noise-seed",
        help="Run under the noise model's draw for this seed (friction, mass, servo noise; default: no noise).",
    ),
]
WorkersOption = Annotated[
    int,
    typer.Option(
        "--workers",
        min=1,
        help="Worker processes, or with --backend ray Ray actors (results do not depend on it).",
        show_default=f"{DEFAULT_WORKERS}, the core count; with --backend ray, the cluster's CPUs",
    ),
]


class Backend(str, Enum):
    """`--backend`: the executors of `quadclimb.parallel`."""

    local = "local"
    ray = "ray"


class Estimator(str, Enum):
    """`execute --estimator`: `ExecuteSettings.estimator` (quadclimb.highlevel.execute)."""

    odometry = "odometry"
    readings = "readings"


class SurfaceDistance(str, Enum):
    """`--surface-distance`: `ControllerParams.surface_distance` (quadclimb.lowlevel.params)."""

    clamped = "clamped"
    signed = "signed"


SurfaceDistanceOption = Annotated[
    Optional[SurfaceDistance],
    typer.Option(
        "--surface-distance",
        case_sensitive=False,
        help="Override the file's surface potential distance: clamped (gap clamped at 0, the first "
        "controllers) or signed (smooth at lift-off).",
    ),
]


BackendOption = Annotated[
    Backend,
    typer.Option(
        "--backend",
        case_sensitive=False,
        help="Where the workers run: local processes, or Ray actors on the cluster of --ray-address "
        "(pip install 'quadclimb\\[cluster]'). Results do not depend on it.",
    ),
]
RayAddressOption = Annotated[
    Optional[str],
    typer.Option(
        "--ray-address",
        envvar="RAY_ADDRESS",
        help="With --backend ray: the cluster to join, 'auto' (the one `ray start` made on this machine) "
        "or HEAD_IP:6379; unset: a Ray instance on this machine for this run.",
    ),
]
BeamWidthOption = Annotated[
    int,
    typer.Option("--beam-width", min=1, help="Beam width of the footstep search (paper: 10)."),
]
ClearanceOption = Annotated[
    Optional[float],
    typer.Option("--clearance", min=0.0, max=0.05,
                 help="m that every non-foot link must keep from the terrain in a planned move (a move passing closer fails; "
                 "default 0: only a touch fails it, the paper's planner). A robust plan's margin for a world a few mm off."),
]
EdgeClearanceOption = Annotated[
    Optional[float],
    typer.Option("--edge-clearance", min=0.0, max=0.05,
                 help="m that a foothold must keep from a box's rim (closer placements are screened out; default 0.0005). "
                 "A robust plan's margin for boxes a few mm from where the terrain file has them."),
]
SlipToleranceOption = Annotated[
    Optional[float],
    typer.Option("--slip-tolerance", min=0.001, max=0.05,
                 help="m that a support foot may drift from where it started in a planned move, without noise and in each "
                 "perturbed world (a move drifting more fails; default 0.010). A robust plan's margin under the closed "
                 "loop's 30 mm slip limit."),
]
PerturbedWorldsOption = Annotated[
    Optional[int],
    typer.Option("--perturbed-worlds", min=0, max=10,
                 help="Perturbed copies of the planner's world every planned move must also succeed in (default 0: one "
                 "noise-free simulation judges a move). A robust plan's margin for a world whose friction, masses and "
                 "servos are not the model's."),
]
PerturbedNoiseOption = Annotated[
    Optional[str],
    typer.Option("--perturbed-noise",
                 help="Noise level (a name or file) whose friction, mass, torque-cap and servo-noise draws make the "
                 "perturbed worlds (default mild)."),
]
ScenarioNoiseOption = Annotated[
    Optional[str],
    typer.Option("--scenario-noise",
                 help="Draw the PEGASUS scenarios after the first (which stays noise-free) in the worlds of this noise "
                 "level (a name or file): its per-foot friction, link masses, torque caps and servo noise (default: "
                 "the built-in model: terrain friction, body mass, 2 mrad servo noise)."),
]
QuietOption = Annotated[
    bool,
    typer.Option("--quiet", "-q", help="No progress bar on stderr (there is none when stderr is not a terminal)."),
]
