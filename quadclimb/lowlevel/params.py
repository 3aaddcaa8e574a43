"""The 20 parameters of the single-foot controller (paper section III-A and appendix).

`ControllerParams` holds rho1..rho16, lambda1, lambda2, tau1, tau2 (the searched parameters, in
`PARAM_NAMES` order) and two options that are not searched: `pitch_weight` (DESIGN.md: a deviation
from the paper that adds rho(1 - cos psi2) to the orientation potential; 0.0 is the paper) and
`surface_distance` (whether the surface potential's gap is clamped at 0, see the field).

Potential values are in "potential units" U. They have no physical meaning of their own: the
controller changes the servo targets by eta times the projected negative gradient, so a gradient
of 1 U/rad moves a joint by eta rad per control step. Gains are therefore relative to one another
and to the CG potential, whose scale is fixed by its form (exp(-rho9 min(xi, rho8)) has no gain).

Files: `save_params` / `load_params` read and write a YAML artifact
```yaml
schema_version: 1
kind: lowlevel_params
provenance: {command: ..., seed: ..., package_version: ..., configs: {...}}
params: {rho1: 30.0, ..., tau2: 300}
pitch_weight: 0.0
surface_distance: signed   # optional; absent = clamped (files made before the option)
```
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from quadclimb import __version__
from quadclimb.artifacts import read_artifact, write_artifact
from quadclimb.schema import ConfigError, is_number

ARTIFACT_KIND = "lowlevel_params"

PARAM_NAMES: tuple[str, ...] = (
    *(f"rho{i}" for i in range(1, 17)),
    "lambda1",
    "lambda2",
    "tau1",
    "tau2",
)
N_PARAMS = len(PARAM_NAMES)  # 20
INT_PARAMS = frozenset({"tau1", "tau2"})
SURFACE_DISTANCES = ("clamped", "signed")  # ControllerParams.surface_distance


@dataclass(frozen=True, slots=True)
class ControllerParams:
    """One setting of the low-level controller. All values >= 0; tau1 <= tau2 (integers)."""

    rho1: float
    """Goal pull, U/m: slope of the goal potential's linear term rho1 ||u - u_g||. The constant
    attraction of the moving foot to its goal far from it; larger is a faster, less careful move."""
    rho2: float
    """Goal well depth, U: depth of -rho2 exp(-rho3 ||u - u_g||). Adds pull close to the goal so the
    foot settles on it instead of creeping in."""
    rho3: float
    """Goal well sharpness, 1/m: 1/rho3 is the radius of the goal well (100 -> 1 cm)."""
    rho4: float
    """Lateral emphasis, U/m^2: rho4 (u_y - u_g,y)^2 stiffens the foot sideways, damping the small
    y oscillations the paper mentions."""
    rho5: float
    """Surface repulsion, U: height of rho5 exp(-rho6 d_k) at contact with each obstacle. Larger
    keeps the swinging foot further from the ground and the step faces (higher foot lift)."""
    rho6: float
    """Surface decay, 1/m: 1/rho6 is the range of the surface repulsion (150 -> 6.7 mm)."""
    rho7: float
    """Surface fade near the goal, 1/m^2: the repulsion is scaled by 1 - exp(-rho7 ||u - u_g||^2),
    so it vanishes within about 1/sqrt(rho7) of the goal (4400 -> 15 mm) and lets the foot land."""
    rho8: float
    """CG margin saturation, m: the CG potential exp(-rho9 min(xi, rho8)) stops pushing the CG once
    the support margin xi exceeds rho8."""
    rho9: float
    """CG push, 1/m: steepness (and, since the CG potential has no gain, also strength) of the push
    that moves the CG into the support triangle; the gradient is -rho9 exp(-rho9 xi) per m of xi."""
    rho10: float
    """Roll stiffness, U: rho10 (1 - cos psi1) resists body roll (~rho10 psi1^2 / 2 for small roll)."""
    rho11: float
    """Yaw stiffness, U: rho11 (1 - cos psi3) resists body yaw."""
    rho12: float
    """Support-foot anchoring, U/m^2: rho12 sum ||u^j - u^j_0||^2 pulls the three support feet back
    to where the move started, correcting the nullspace projection's linearisation drift."""
    rho13: float
    """Vortex strength, U/m: magnitude of the vortex field (added to -dU/du of the moving foot) at
    an obstacle's surface; makes the foot climb up and around step faces instead of stalling."""
    rho14: float
    """Vortex edge sharpness, 1/m: slope of the vortex's logistic decay with distance; larger makes
    the vortex switch off more abruptly at distance rho15."""
    rho15: float
    """Vortex range, m: surface distance at which the vortex has fallen to half strength."""
    rho16: float
    """Vortex cut-off near the goal, m: the vortex is off once the foot is above the goal height and
    within rho16 of it in x, so the goal potential alone pulls the foot in."""
    lambda1: float
    """Goal gate, m: goal and surface potentials are off (the foot waits) while the support margin
    xi < lambda1; also the margin that ends the centering phase."""
    lambda2: float
    """CG gate, m: after centering, the CG potential is on only while xi < lambda2."""
    tau1: int
    """Minimum centering, control steps: the centering phase lasts at least tau1 steps."""
    tau2: int
    """Maximum centering, control steps: the centering phase ends at tau2 steps whatever the margin."""
    pitch_weight: float = 0.0
    """NOT a searched parameter; deviation from the paper (DESIGN.md), U: adds
    pitch_weight (1 - cos psi2) to the orientation potential. Counters the nose-up tilt the CG
    potential causes. 0.0 is the paper's controller."""
    surface_distance: str = "clamped"
    """NOT a searched parameter: the distance d_k in the surface potential's exp(-rho6 d_k).
    "clamped": the gap from the foot's surface clamped at 0, as the first trained controllers
    used; a foot resting on the ground (its centre ~1e-5 m inside) feels no push, then the full
    rho5 rho6 once it clears. "signed": the same gap unclamped (negative inside), so the push
    changes smoothly at lift-off (issue 11)."""

    def __post_init__(self) -> None:
        for name in (*PARAM_NAMES, "pitch_weight"):
            problem = _problem(name, getattr(self, name))
            if problem is not None:
                raise ValueError(f"ControllerParams.{name}: expected {problem}, got {getattr(self, name)!r}")
        if self.surface_distance not in SURFACE_DISTANCES:
            raise ValueError(
                f"ControllerParams.surface_distance: expected one of {', '.join(SURFACE_DISTANCES)}, got {self.surface_distance!r}"
            )
        if self.tau1 > self.tau2:
            raise ValueError(f"ControllerParams.tau1: expected tau1 <= tau2 ({self.tau2}), got {self.tau1}")

    def with_pitch_weight(self, pitch_weight: float | None) -> ControllerParams:
        """These parameters with another pitch term (None: unchanged), as `--pitch-weight`
        overrides a file's."""
        return self if pitch_weight is None else replace(self, pitch_weight=float(pitch_weight))

    def with_surface_distance(self, surface_distance: str | None) -> ControllerParams:
        """These parameters with another surface distance (None: unchanged), as
        `--surface-distance` overrides a file's."""
        return self if surface_distance is None else replace(self, surface_distance=surface_distance)

    def with_vector(self, v: np.ndarray) -> ControllerParams:
        """Another 20-vector (`from_vector`) under these options (pitch term, surface distance):
        what policy search and the workers rebuild from a vector."""
        return ControllerParams.from_vector(v, pitch_weight=self.pitch_weight, surface_distance=self.surface_distance)

    def options(self) -> dict[str, float | str]:
        """The settings that are not searched, by name, as files and plans record them."""
        return {"pitch_weight": self.pitch_weight, "surface_distance": self.surface_distance}

    def to_message(self) -> tuple[tuple[float, ...], tuple[tuple[str, float | str], ...]]:
        """These parameters as plain, hashable data for a worker job (the 20-vector and the
        options); `from_message` rebuilds them exactly. A new option travels without the jobs
        changing."""
        return tuple(float(v) for v in self.to_vector()), tuple(self.options().items())

    @classmethod
    def from_message(cls, message: tuple[tuple[float, ...], tuple[tuple[str, float | str], ...]]) -> ControllerParams:
        vector, options = message
        return cls.from_vector(np.asarray(vector), **dict(options))

    def to_vector(self) -> np.ndarray:
        """The 20 searched parameters as floats, in PARAM_NAMES order (pitch_weight excluded)."""
        return np.array([float(getattr(self, n)) for n in PARAM_NAMES])

    @classmethod
    def from_vector(cls, v: np.ndarray, pitch_weight: float = 0.0, surface_distance: str = "clamped") -> ControllerParams:
        """Inverse of `to_vector`. tau1 and tau2 are rounded to the nearest integer (a search moves
        them continuously). Raises ValueError on a wrong shape, non-finite or negative entry, or
        tau1 > tau2 after rounding; clip to `lower_bounds()/upper_bounds()` first to avoid that."""
        v = np.asarray(v, dtype=float)
        if v.shape != (N_PARAMS,):
            raise ValueError(f"expected a ({N_PARAMS},) vector, got shape {v.shape}")
        if not np.all(np.isfinite(v)):
            bad = PARAM_NAMES[int(np.flatnonzero(~np.isfinite(v))[0])]
            raise ValueError(f"ControllerParams.{bad}: expected a finite number")
        values: dict[str, Any] = dict(zip(PARAM_NAMES, v.tolist()))
        for name in INT_PARAMS:
            values[name] = int(round(values[name]))
        return cls(**values, pitch_weight=float(pitch_weight), surface_distance=surface_distance)

    def to_dict(self) -> dict[str, float | int]:
        """The 20 searched parameters by name (the `params:` block of the YAML file)."""
        return {n: getattr(self, n) for n in PARAM_NAMES}

    def to_record(self) -> dict[str, float | int | str]:
        """The 20 parameters and the options in one mapping, as plans and suite cells record the
        controller they ran (`from_record` reads it back)."""
        return {**self.to_dict(), **self.options()}

    @classmethod
    def from_record(cls, record: Mapping[str, Any], source: str | Path) -> ControllerParams:
        """Inverse of `to_record`; a record without `surface_distance` (plans made before the
        option) is "clamped"."""
        values = dict(record)
        pitch_weight = values.pop("pitch_weight", None)
        if pitch_weight is None:
            raise ConfigError(source, "params.pitch_weight", "a number >= 0 (the controller's pitch term)")
        surface_distance = values.pop("surface_distance", "clamped")
        return cls.from_dict(values, source, pitch_weight=pitch_weight, surface_distance=surface_distance)

    @classmethod
    def from_dict(
        cls,
        d: Mapping[str, Any],
        source: str | Path,
        pitch_weight: float = 0.0,
        key_prefix: str = "params",
        surface_distance: Any = "clamped",
    ) -> ControllerParams:
        """Build from a mapping of exactly the 20 names, as read from a file `source`.

        Raises `ConfigError(source, "<key_prefix>.<name>", expected)` for a missing, extra,
        non-numeric (including bool), non-finite or negative entry, a non-integer tau, or
        tau1 > tau2. An integral float such as 10.0 is accepted for a tau.
        """
        prefix = f"{key_prefix}." if key_prefix else ""
        if not isinstance(d, Mapping):
            raise ConfigError(source, key_prefix or "<top level>", f"a mapping of the {N_PARAMS} parameters")
        for name in d:
            if name not in PARAM_NAMES:
                raise ConfigError(source, f"{prefix}{name}", f"no such parameter (known: {', '.join(PARAM_NAMES)})")
        values: dict[str, Any] = {}
        for name in PARAM_NAMES:
            if name not in d:
                raise ConfigError(source, f"{prefix}{name}", "this parameter to be present")
            value = d[name]
            problem = _problem(name, value)
            if problem is not None:
                raise ConfigError(source, f"{prefix}{name}", f"{problem}, got {value!r}")
            values[name] = int(value) if name in INT_PARAMS else float(value)
        if values["tau1"] > values["tau2"]:
            raise ConfigError(source, f"{prefix}tau1", f"tau1 <= tau2 ({values['tau2']}), got {values['tau1']}")
        problem = _problem("pitch_weight", pitch_weight)
        if problem is not None:
            raise ConfigError(source, "pitch_weight", f"{problem}, got {pitch_weight!r}")
        if surface_distance not in SURFACE_DISTANCES:
            raise ConfigError(source, "surface_distance", f"one of {', '.join(SURFACE_DISTANCES)}, got {surface_distance!r}")
        return cls(**values, pitch_weight=float(pitch_weight), surface_distance=surface_distance)


def _problem(name: str, value: Any) -> str | None:
    """What is wrong with `value` for parameter `name`, or None. bool is rejected although Python
    counts it as a number: `rho3: true` in a file is a mistake, not 1.0."""
    is_int_param = name in INT_PARAMS
    expected = "an integer >= 0 (control steps)" if is_int_param else "a finite number >= 0"
    if not is_number(value) or float(value) < 0.0:
        return expected
    fvalue = float(value)
    if is_int_param and fvalue != int(fvalue):
        return expected
    return None


# The search box: (lower, upper, search in log space). Log space for gains and decay rates, which
# matter by their order of magnitude; linear for lengths and step counts, which have a natural
# scale (the support triangle is a few cm) and may sensibly be 0. tau1's box ends where tau2's
# starts, so any clipped vector has tau1 <= tau2.
_SEARCH_BOX: dict[str, tuple[float, float, bool]] = {
    "rho1": (1.0, 1000.0, True),
    "rho2": (0.003, 30.0, True),
    "rho3": (5.0, 2000.0, True),
    "rho4": (10.0, 1.0e5, True),
    "rho5": (0.01, 30.0, True),
    "rho6": (10.0, 2000.0, True),
    "rho7": (100.0, 1.0e5, True),
    "rho8": (0.002, 0.05, False),
    "rho9": (5.0, 2000.0, True),
    "rho10": (1.0, 3000.0, True),
    "rho11": (1.0, 3000.0, True),
    "rho12": (100.0, 1.0e6, True),
    "rho13": (0.3, 3000.0, True),
    "rho14": (20.0, 5000.0, True),
    "rho15": (0.0, 0.08, False),
    "rho16": (0.0, 0.08, False),
    "lambda1": (0.0, 0.03, False),
    "lambda2": (0.0, 0.04, False),
    "tau1": (0.0, 40.0, False),
    "tau2": (40.0, 600.0, False),
}


def lower_bounds() -> np.ndarray:
    """(20,) lower edge of the policy-search box, PARAM_NAMES order (a fresh array)."""
    return np.array([_SEARCH_BOX[n][0] for n in PARAM_NAMES])


def upper_bounds() -> np.ndarray:
    """(20,) upper edge of the policy-search box, PARAM_NAMES order (a fresh array)."""
    return np.array([_SEARCH_BOX[n][1] for n in PARAM_NAMES])


def log_scale_mask() -> np.ndarray:
    """(20,) bool: True where a parameter is best searched in log space (its box is > 0)."""
    return np.array([_SEARCH_BOX[n][2] for n in PARAM_NAMES])


#: DESIGN.md's "workable start", hand-set with a prototype of these formulas.
DEFAULT_INITIAL = ControllerParams(
    rho1=30.0, rho2=0.3, rho3=100.0, rho4=3000.0, rho5=0.6, rho6=150.0, rho7=4400.0, rho8=0.02,
    rho9=100.0, rho10=90.0, rho11=90.0, rho12=6000.0, rho13=30.0, rho14=500.0, rho15=0.02,
    rho16=0.02, lambda1=0.008, lambda2=0.015, tau1=10, tau2=300,
)  # fmt: skip


def save_params(params: ControllerParams, path: str | Path, provenance: Mapping[str, Any]) -> Path:
    """Write `params` as a `lowlevel_params` YAML artifact, atomically (temporary file + rename).

    `provenance` is the block that says how the parameters were made (command, seed, config
    hashes, package version; `quadclimb.artifacts.provenance()` builds one). The package version
    is filled in if the block lacks it.
    """
    prov = dict(provenance)
    prov.setdefault("package_version", __version__)
    payload: dict[str, Any] = {"params": params.to_dict(), "pitch_weight": float(params.pitch_weight)}
    if params.surface_distance != "clamped":
        # Written only when not the default, so files made before the option read and hash as
        # they did.
        payload["surface_distance"] = params.surface_distance
    return write_artifact(path, ARTIFACT_KIND, payload, prov)


_FILE_KEYS = ("schema_version", "kind", "provenance", "params", "pitch_weight", "surface_distance")


def read_params_artifact(path: str | Path) -> tuple[ControllerParams, dict[str, Any]]:
    """Read a `lowlevel_params` file: (params, provenance block).

    Raises `quadclimb.artifacts.ArtifactError` for an unreadable file, bad YAML, wrong schema
    version or kind, or a missing provenance block, and `ConfigError` for a bad parameter or an
    unknown top-level key; both print as one line naming the file and key.
    """
    document = read_artifact(path, ARTIFACT_KIND)
    for key in document:
        if key not in _FILE_KEYS:
            raise ConfigError(path, key, f"no such key (known: {', '.join(_FILE_KEYS)})")
    if "params" not in document:
        raise ConfigError(path, "params", f"a mapping of the {N_PARAMS} parameters")
    if "pitch_weight" not in document:
        # Required although 0.0 is the paper: results are reported with and without the pitch
        # term, so a file must say which controller it is.
        raise ConfigError(path, "pitch_weight", "a number >= 0 (0.0 = the paper's orientation potential)")
    params = ControllerParams.from_dict(
        document["params"],
        path,
        pitch_weight=document["pitch_weight"],
        surface_distance=document.get("surface_distance", "clamped"),  # absent: files before the option
    )
    return params, document["provenance"]


def load_params(path: str | Path) -> ControllerParams:
    """Read the parameters of a `lowlevel_params` file (see `read_params_artifact`)."""
    return read_params_artifact(path)[0]


__all__ = [
    "ARTIFACT_KIND",
    "DEFAULT_INITIAL",
    "INT_PARAMS",
    "N_PARAMS",
    "PARAM_NAMES",
    "SURFACE_DISTANCES",
    "ControllerParams",
    "load_params",
    "log_scale_mask",
    "lower_bounds",
    "read_params_artifact",
    "save_params",
    "upper_bounds",
]

