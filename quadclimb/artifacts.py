"""Versioned, atomic reads and writes of every artifact (DESIGN.md "Artifacts").

Artifacts are plain files a person can read and diff: YAML or JSON for parameters, value weights,
labels and plans, `.npz` (never pickle) for long numeric arrays. Each carries a schema version,
its kind, and a provenance block (the command and seed that made it, hashes of the configs it used,
the package version). Every write goes to a temporary file in the target's folder and is renamed
into place, so an interrupted run leaves either the old file or the new one, never half of one.
"""

from __future__ import annotations

import functools
import hashlib
import io
import json
import os
import shlex
import sys
import tempfile
from collections.abc import Mapping
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from quadclimb import __version__
from quadclimb.resources import repo_relative as display_path
from quadclimb.schema import ConfigError, read_data_file

SCHEMA_VERSION = 1


class ArtifactError(Exception):
    """An artifact that cannot be used: wrong kind or schema, corrupt, or made from other configs.

    `str()` is one line naming the file, the key and what was expected, like `ConfigError`.
    """

    def __init__(self, file: str | Path, key: str, expected: str):
        self.file, self.key, self.expected = str(file), key, expected
        super().__init__(f"{self.file}: {key}: expected {expected}")

    def __reduce__(self) -> tuple:
        # As ConfigError's: picklable, so a worker's reaches the parent as itself.
        return (type(self), (self.file, self.key, self.expected))


def sha256_file(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def current_command() -> str:
    """The command line of this process, as a person would type it again."""
    argv = list(sys.argv)
    if argv and argv[0].endswith(("quadclimb", "cli.py", "__main__.py")):
        argv[0] = "quadclimb"
    return shlex.join(argv)


# What artifacts made before their provenance named the BLAS kernels were computed with: not
# recorded then; inferred in session 13, since every kernel an AMD EPYC (AVX2) machine runs gives
# another first footstep of the committed step4cm plan, while CI had reproduced it bit for bit
# on the machines that made it (OpenBLAS picks an AVX-512 kernel on those).
UNRECORDED_BLAS_KERNELS = "unrecorded (an AVX-512 OpenBLAS kernel, presumably SkylakeX)"


# numpy's own loops pick their SIMD code for the CPU at import as well ("dispatch"), and with
# AVX-512 its exp, log, power, arctan, arctan2 and arccos differ in their last bits from its AVX2
# ones (sin, cos, sqrt, sums and matrix products do not; numpy 2.4). Where OpenBLAS runs AVX-512
# kernels numpy does too, and where it runs AVX2 ones numpy did on every machine that made a
# committed result; but on an AMD EPYC of family 26 (Zen 5) OpenBLAS picks Haswell's AVX2
# kernels while numpy runs AVX-512, and there the robustness suite's runs differed from the
# first footstep on (session 28). The kernel names whose CPUs run numpy's AVX-512 code:
AVX512_BLAS_KERNELS = ("SkylakeX", "Cooperlake", "SapphireRapids")


def _numpy_dispatch() -> tuple[list[str], dict[str, bool]]:
    """numpy's dispatch targets (the SIMD levels its loops were built for beyond the baseline)
    and its CPU features as this process runs them; empty where numpy does not say."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:  # numpy 1.x
        try:
            from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
        except ImportError:
            return [], {}
    return list(__cpu_dispatch__), dict(__cpu_features__)


def _avx512(targets: list[str]) -> list[str]:
    return [t for t in targets if t == "X86_V4" or t.startswith("AVX512")]


def numpy_avx512_targets() -> list[str]:
    """numpy's AVX-512 dispatch targets ("X86_V4 AVX512_ICL AVX512_SPR" in numpy 2.4,
    "AVX512F ... AVX512_SKX ..." before): `NPY_DISABLE_CPU_FEATURES` set to them before numpy is
    imported keeps its AVX-512 code off, and the process computes as an AVX2 one. Naming a
    target this numpy does not dispatch to is an ImportWarning, so the list is this numpy's."""
    return _avx512(_numpy_dispatch()[0])


def numpy_uses_avx512() -> bool | None:
    """Whether numpy's loops run AVX-512 code in this process (its dispatch targets, after
    `NPY_DISABLE_CPU_FEATURES`); None where numpy has none (not an x86 build)."""
    dispatch, features = _numpy_dispatch()
    targets = _avx512(dispatch)
    if not targets:
        return None
    return any(features.get(t, False) for t in targets)


def kernels_fingerprint(blas: list[str], numpy_avx512: bool | None) -> str:
    """`blas_kernels`' string from the BLAS libraries' "api:kernel" names and numpy's use of
    AVX-512: numpy's part is named only where it is not the one the BLAS kernels imply, so that
    every record made before it was (on AVX2 machines, or on AVX-512 ones with their kernels)
    names what it was computed with."""
    text = ", ".join(sorted(blas)) if blas else "none found"
    implied = any(kernel in text for kernel in AVX512_BLAS_KERNELS)
    if numpy_avx512 is not None and numpy_avx512 != implied:
        text += ", numpy:AVX-512" if numpy_avx512 else ", numpy:no AVX-512"
    return text


@functools.cache
def blas_kernels() -> str:
    """The BLAS libraries this process computes with and the kernel each picked for this CPU,
    e.g. "openblas:Haswell" (numpy's and scipy's OpenBLAS each choose one at load time), and
    numpy's SIMD code where it is not the one those kernels imply ("openblas:Haswell,
    numpy:AVX-512": `kernels_fingerprint`). The controller's moves are chaotic in their last
    bit: with another kernel a plan's first move comes out differently (step4cm: reached with
    Haswell's, a support slip with Nehalem's), so a result is reproduced bit for bit only where
    this string is the one its provenance records."""
    import numpy  # noqa: F401  (loads numpy's BLAS, so that it is listed)
    import scipy.linalg  # noqa: F401  (and scipy's)
    from threadpoolctl import threadpool_info

    blas = [info for info in threadpool_info() if info.get("user_api") == "blas"]
    # Only numpy's and scipy's own: a solver's bundled BLAS (SCS, loaded with cvxpy, brings an
    # OpenBLAS 0.3.15 that picks "Zen" on an AMD EPYC) computes nothing of a move, and listing it
    # made the string depend on what the process had imported.
    ours = [info for info in blas if any(part.startswith(("numpy", "scipy")) for part in Path(info.get("filepath", "")).parts[-3:-1])]
    found = sorted({f"{info.get('internal_api', info.get('prefix'))}:{info.get('architecture', '?')}" for info in (ours or blas)})
    return kernels_fingerprint(found, numpy_uses_avx512())


def other_blas_kernels(prov: Mapping[str, Any] | None) -> str | None:
    """Why an artifact with provenance `prov` cannot be reproduced bit for bit in this process:
    it was computed with other BLAS kernels or other numpy SIMD code (`blas_kernels`); None when
    they are the same."""
    made = (prov or {}).get("blas_kernels", UNRECORDED_BLAS_KERNELS)
    here = blas_kernels()
    if made == here:
        return None
    why = (f"made with BLAS kernels {made}, this machine computes with {here}: the controller's moves differ "
           f"from the first in their last bits (quadclimb.artifacts.blas_kernels)")
    if here == f"{made}, numpy:AVX-512":
        why += f'; NPY_DISABLE_CPU_FEATURES="{" ".join(numpy_avx512_targets())}" computes as it was made'
    return why


def provenance(
    command: str | None = None,
    seed: int | None = None,
    configs: Mapping[str, str | Path] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """The block that says how an artifact was made. `configs` maps a role ("obstacle",
    "tasks", ...) to the file used; each is recorded with its sha256."""
    block: dict[str, Any] = {
        "command": command if command is not None else current_command(),
        "seed": seed,
        "package_version": __version__,
        "created_utc": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "blas_kernels": blas_kernels(),
        "configs": {
            role: {"path": display_path(p), "sha256": sha256_file(p)} for role, p in (configs or {}).items()
        },
    }
    block.update(extra)
    return block


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp creates the file 0600; give the artifact the mode a plain open() would.
        os.chmod(tmp, 0o666 & ~_current_umask())
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_save_npz(path: str | Path, **arrays: np.ndarray) -> Path:
    """`numpy.savez_compressed` through a temporary file. Arrays must be numeric or str (no
    object arrays: loading uses `allow_pickle=False`)."""
    for name, value in arrays.items():
        if np.asarray(value).dtype == object:
            raise TypeError(f"array {name!r} has dtype object; artifacts never pickle")
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return atomic_write_bytes(path, buffer.getvalue())


def load_npz(path: str | Path, required: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise ArtifactError(path, "<file>", "an existing .npz file") from None
    except Exception as exc:  # zipfile / ValueError on corrupt data
        raise ArtifactError(path, "<file>", f"a readable .npz archive ({type(exc).__name__})") from None
    for key in required:
        if key not in arrays:
            raise ArtifactError(path, key, "this array to be present")
    return arrays


def _to_plain(value: Any) -> Any:
    """numpy scalars and arrays to plain Python, so YAML and JSON stay readable."""
    if isinstance(value, Mapping):
        return {str(k): _to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_to_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _to_plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


def write_artifact(path: str | Path, kind: str, payload: Mapping[str, Any], prov: Mapping[str, Any]) -> Path:
    """Write `{schema_version, kind, provenance, **payload}` as YAML (`.yaml`/`.yml`) or JSON."""
    path = Path(path)
    document = {"schema_version": SCHEMA_VERSION, "kind": kind, "provenance": _to_plain(prov)}
    document.update(_to_plain(payload))
    if path.suffix in (".yaml", ".yml"):
        text = yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=100)
    else:
        text = json.dumps(document, indent=2) + "\n"
    return atomic_write_text(path, text)


def read_artifact(path: str | Path, kind: str) -> dict[str, Any]:
    """Read an artifact written by `write_artifact`, checking that it parses (`schema`'s reader:
    no duplicate keys, no YAML tags), is a mapping, and has this schema version and kind."""
    path = Path(path)
    try:
        document = read_data_file(path)
    except ConfigError as error:
        raise ArtifactError(error.file, error.key, error.expected) from None
    if not isinstance(document, dict):
        raise ArtifactError(path, "<top level>", "a mapping")
    version = document.get("schema_version")
    if version != SCHEMA_VERSION:
        raise ArtifactError(path, "schema_version", f"{SCHEMA_VERSION} (this quadclimb's schema), got {version!r}")
    if document.get("kind") != kind:
        raise ArtifactError(path, "kind", f"{kind!r}, got {document.get('kind')!r}")
    if not isinstance(document.get("provenance"), dict):
        raise ArtifactError(path, "provenance", "a mapping recording how the artifact was made")
    return document


def config_mismatches(document: Mapping[str, Any], current: Mapping[str, str | Path]) -> list[str]:
    """Names of the configs whose hash recorded in the artifact differs from the file given now."""
    recorded = document.get("provenance", {}).get("configs", {})
    mismatched = []
    for role, path in current.items():
        entry = recorded.get(role)
        if entry is None or entry.get("sha256") != sha256_file(path):
            mismatched.append(role)
    return mismatched
