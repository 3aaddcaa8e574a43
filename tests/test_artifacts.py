"""Versioned, atomic artifacts (quadclimb.artifacts): round trips, atomic writes, the one-line
ArtifactError for every way a file can be unusable, `.npz` without pickle, config hashes."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from quadclimb import __version__, artifacts
from quadclimb.artifacts import (
    SCHEMA_VERSION,
    ArtifactError,
    atomic_save_npz,
    atomic_write_text,
    config_mismatches,
    load_npz,
    provenance,
    read_artifact,
    write_artifact,
)
from quadclimb.config import OBSTACLES_DIR

STEP4 = OBSTACLES_DIR / "step4cm.yaml"


def payload() -> dict:
    """Numpy values of the kinds artifacts hold, plus values that must survive bit-exactly."""
    return {
        "weights": np.array([0.1 + 0.2, -1.0e-300, 12345.678901234567]),
        "counts": np.arange(3, dtype=np.int64),
        "best": np.float64(1.0 / 3.0),
        "n": np.int32(7),
        "ok": np.bool_(True),
        "nested": {"names": ("lf", "rr"), "matrix": np.eye(2), "where": Path("runs/x")},
        "note": "ünïcode survives",
    }


def expected_plain() -> dict:
    return {
        "weights": [0.1 + 0.2, -1.0e-300, 12345.678901234567],
        "counts": [0, 1, 2],
        "best": 1.0 / 3.0,
        "n": 7,
        "ok": True,
        "nested": {"names": ["lf", "rr"], "matrix": [[1.0, 0.0], [0.0, 1.0]], "where": "runs/x"},
        "note": "ünïcode survives",
    }


def leftovers(folder: Path) -> list[Path]:
    return sorted(folder.glob(".*.tmp"))


def assert_one_line(err: ArtifactError, path: Path, key: str, expected: str) -> None:
    message = str(err)
    assert "\n" not in message
    assert err.file == str(path) and err.key == key
    assert message.startswith(f"{path}: {key}: expected ")
    assert expected in err.expected, message


# ---------------------------------------------------------------------------------------------
# Round trips


@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".json"])
def test_round_trip(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"weights{suffix}"
    prov = provenance(command="quadclimb fit --seed 3", seed=3, configs={"obstacle": STEP4}, solver="CLARABEL")
    assert write_artifact(path, "value_weights", payload(), prov) == path
    text = path.read_text(encoding="utf-8")
    # Readable by a person and by the plain parser of its format (no custom tags).
    plain = json.loads(text) if suffix == ".json" else yaml.safe_load(text)
    document = read_artifact(path, "value_weights")
    assert document == plain
    assert document["schema_version"] == SCHEMA_VERSION and document["kind"] == "value_weights"
    assert list(document)[:3] == ["schema_version", "kind", "provenance"]
    for key, value in expected_plain().items():
        assert document[key] == value, key  # floats compare exactly: repr round-trips
    p = document["provenance"]
    assert p["command"] == "quadclimb fit --seed 3" and p["seed"] == 3 and p["solver"] == "CLARABEL"
    assert p["package_version"] == __version__
    assert p["created_utc"].endswith("Z")
    # Repository files are recorded relative to the repository, with the hash of their bytes.
    assert p["configs"]["obstacle"] == {
        "path": "configs/obstacles/step4cm.yaml",
        "sha256": hashlib.sha256(STEP4.read_bytes()).hexdigest(),
    }


def test_provenance_records_the_command_line_by_default(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setattr("sys.argv", ["/venv/bin/quadclimb", "plan", "--obstacle", "step 4cm.yaml"])
    outside = tmp_path / "t.yaml"
    shutil.copy(STEP4, outside)
    p = provenance(configs={"obstacle": outside})
    assert p["command"] == "quadclimb plan --obstacle 'step 4cm.yaml'"  # shell-quoted, re-typable
    assert p["seed"] is None
    assert p["configs"]["obstacle"]["path"] == str(outside.resolve())  # outside the repo: absolute


# ---------------------------------------------------------------------------------------------
# Atomic writes


def test_failed_serialisation_keeps_the_old_file(tmp_path: Path) -> None:
    for suffix in (".yaml", ".json"):
        path = tmp_path / f"plan{suffix}"
        write_artifact(path, "plan", {"steps": [1, 2]}, provenance(command="first"))
        before = path.read_bytes()
        with pytest.raises((TypeError, yaml.YAMLError)):
            write_artifact(path, "plan", {"steps": [1, 2], "bad": object()}, provenance(command="second"))
        assert path.read_bytes() == before
        assert read_artifact(path, "plan")["provenance"]["command"] == "first"
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("fail_at", ["fsync", "replace"])
def test_failure_mid_write_keeps_the_old_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, fail_at: str
) -> None:
    path = tmp_path / "plan.json"
    write_artifact(path, "plan", {"steps": [1]}, provenance(command="first"))
    before = path.read_bytes()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt  # BaseException: an interrupted run, not only an error

    # The new bytes are already in the temporary file when either of these fails.
    monkeypatch.setattr(artifacts.os, fail_at, interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_artifact(path, "plan", {"steps": [1, 2, 3]}, provenance(command="second"))
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert leftovers(tmp_path) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


def test_atomic_write_creates_folders_and_replaces_whole_files(tmp_path: Path) -> None:
    path = tmp_path / "a" / "b" / "notes.txt"
    atomic_write_text(path, "x" * 1000)
    atomic_write_text(path, "short")
    assert path.read_text() == "short"
    assert leftovers(path.parent) == []


# ---------------------------------------------------------------------------------------------
# Unusable files: one line naming file, key and expectation


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def test_wrong_schema_version(tmp_path: Path) -> None:
    path = tmp_path / "w.yaml"
    write_artifact(path, "value_weights", {"theta": [1.0]}, provenance(command="c"))
    document = yaml.safe_load(path.read_text())
    for version in (SCHEMA_VERSION + 1, None, "1"):
        if version is None:
            del document["schema_version"]
        else:
            document["schema_version"] = version
        _write(path, yaml.safe_dump(document))
        with pytest.raises(ArtifactError) as info:
            read_artifact(path, "value_weights")
        assert_one_line(info.value, path, "schema_version", f"got {version!r}")


def test_wrong_kind(tmp_path: Path) -> None:
    path = tmp_path / "labels.json"
    write_artifact(path, "labels", {"tuples": []}, provenance(command="c"))
    with pytest.raises(ArtifactError) as info:
        read_artifact(path, "value_weights")
    assert_one_line(info.value, path, "kind", "'value_weights', got 'labels'")


@pytest.mark.parametrize(
    "name, text, key, expected",
    [
        ("truncated.json", '{"schema_version": 1, "kind": "plan", "provenance": {', "line 1, column 54", "valid JSON"),
        ("garbage.json", "not json at all\n", "line 1, column 1", "valid JSON"),
        ("syntax.yaml", "schema_version: 1\nkind: [plan\n", "line 3, column 1", "valid YAML syntax"),
        ("tag.yaml", "schema_version: 1\nkind: !!python/object/apply:os.system ['touch PWNED']\n", "line 2, column 7", "no tags"),
        ("duplicate.yaml", "schema_version: 1\nkind: plan\nkind: plan\n", "kind", "each key once per mapping, got 'kind' again on line 3"),
        ("duplicate.json", '{"schema_version": 1, "kind": "plan", "kind": "plan"}', "kind", "each key once per object"),
        ("list.yaml", "- 1\n- 2\n", "<top level>", "a mapping"),
        ("empty.yaml", "", "<top level>", "a mapping"),
        ("no_provenance.yaml", "schema_version: 1\nkind: plan\n", "provenance", "a mapping"),
        ("binary.yaml", None, "<file>", "UTF-8"),
    ],
)
def test_corrupt_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, text: str | None, key: str, expected: str
) -> None:
    monkeypatch.chdir(tmp_path)  # the os.system tag would touch ./PWNED if it ever ran
    path = tmp_path / name
    if text is None:
        path.write_bytes(b"\xff\xfe\x00garbage")
    else:
        _write(path, text)
    with pytest.raises(ArtifactError) as info:
        read_artifact(path, "plan")
    assert_one_line(info.value, path, key, expected)
    assert not (tmp_path / "PWNED").exists()


def test_missing_files(tmp_path: Path) -> None:
    for reader, name in ((lambda p: read_artifact(p, "plan"), "plan.json"), (load_npz, "trajectory.npz")):
        path = tmp_path / name
        with pytest.raises(ArtifactError) as info:
            reader(path)
        assert_one_line(info.value, path, "<file>", "an existing")


# ---------------------------------------------------------------------------------------------
# npz: numeric arrays, never pickle


def test_npz_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    arrays = {
        "q_target": rng.normal(size=(50, 12)),
        "steps_per_control": np.array(4),
        "sim_timestep": np.array(1.0 / 240.0),
        "contact": rng.random((50, 4)) > 0.5,
        "joint_names": np.array(["lf_hip_yaw", "lf_hip_pitch", "lf_knee"]),
    }
    path = atomic_save_npz(tmp_path / "trajectory.npz", **arrays)
    assert leftovers(tmp_path) == []
    loaded = load_npz(path, required=("q_target", "joint_names"))
    assert sorted(loaded) == sorted(arrays)
    for key, value in arrays.items():
        assert loaded[key].dtype == value.dtype, key
        np.testing.assert_array_equal(loaded[key], value)
    # Arrays stay usable after the archive is closed (load_npz copies them out).
    assert loaded["q_target"].sum() == pytest.approx(arrays["q_target"].sum())


def test_npz_refuses_object_arrays(tmp_path: Path) -> None:
    path = tmp_path / "t.npz"
    with pytest.raises(TypeError, match="object"):
        atomic_save_npz(path, names=np.array(["a", 1, None], dtype=object))
    assert not path.exists() and leftovers(tmp_path) == []
    # A file that does hold a pickled object array (written by someone else) is refused on load:
    # load_npz uses allow_pickle=False, so no code in the file can run.
    np.savez(path, names=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ArtifactError) as info:
        load_npz(path)
    assert_one_line(info.value, path, "<file>", "readable .npz archive")


def test_npz_corrupt_and_missing_array(tmp_path: Path) -> None:
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(os.urandom(256))
    with pytest.raises(ArtifactError) as info:
        load_npz(corrupt)
    assert_one_line(info.value, corrupt, "<file>", "readable .npz archive")
    path = atomic_save_npz(tmp_path / "t.npz", q=np.zeros((2, 12)))
    with pytest.raises(ArtifactError) as info:
        load_npz(path, required=("q", "q_target"))
    assert_one_line(info.value, path, "q_target", "this array to be present")


# ---------------------------------------------------------------------------------------------
# Config hashes


def test_config_mismatches_names_changed_configs(tmp_path: Path) -> None:
    terrain = tmp_path / "step.yaml"
    tasks = tmp_path / "tasks.yaml"
    shutil.copy(STEP4, terrain)
    tasks.write_text("tasks: []\n")
    path = tmp_path / "params.yaml"
    write_artifact(path, "lowlevel_params", {"params": {}}, provenance(command="c", configs={"obstacle": terrain, "tasks": tasks}))
    document = read_artifact(path, "lowlevel_params")
    assert config_mismatches(document, {"obstacle": terrain, "tasks": tasks}) == []
    # One byte more in the terrain (a comment even) is another config.
    terrain.write_bytes(terrain.read_bytes() + b"# edited\n")
    assert config_mismatches(document, {"obstacle": terrain, "tasks": tasks}) == ["obstacle"]
    # Contents count, not paths: another file with the recorded bytes matches, another terrain
    # does not; nor does a role the artifact never recorded.
    assert config_mismatches(document, {"obstacle": STEP4}) == []
    assert config_mismatches(document, {"obstacle": OBSTACLES_DIR / "step6cm.yaml"}) == ["obstacle"]
    shutil.copy(STEP4, terrain)
    assert config_mismatches(document, {"obstacle": terrain, "robot": tasks}) == ["robot"]


def test_blas_kernels_name_numpy_and_scipy_only_whatever_else_is_loaded():
    # SCS (loaded with cvxpy) brings its own OpenBLAS, which picks other kernels than numpy's on
    # some CPUs (Zen against Haswell on an AMD EPYC); it computes nothing of a move, and the
    # string must not depend on what a process imported before it asked.
    import subprocess
    import sys

    def kernels(first: str) -> str:
        script = f"{first}; from quadclimb.artifacts import blas_kernels; print(blas_kernels())"
        return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout.strip()

    assert kernels("import numpy") == kernels("import cvxpy, scs") != ""


def test_kernels_fingerprint_names_numpy_only_where_the_blas_kernels_do_not_imply_it():
    from quadclimb.artifacts import UNRECORDED_BLAS_KERNELS, kernels_fingerprint

    # The strings every committed record carries stay what they were...
    assert kernels_fingerprint(["openblas:Haswell"], False) == "openblas:Haswell"
    assert kernels_fingerprint(["openblas:SkylakeX"], True) == "openblas:SkylakeX"
    assert kernels_fingerprint(["openblas:Haswell"], None) == "openblas:Haswell"
    # ...and a process whose numpy runs other SIMD code than its kernels imply says so: an AMD
    # Zen 5's (Haswell kernels, numpy's AVX-512 loops) is not an AVX2 machine's.
    assert kernels_fingerprint(["openblas:Haswell"], True) == "openblas:Haswell, numpy:AVX-512"
    assert kernels_fingerprint(["openblas:SkylakeX"], False) == "openblas:SkylakeX, numpy:no AVX-512"
    assert kernels_fingerprint(["scipy-openblas:Haswell", "openblas:Haswell"], False) == "openblas:Haswell, scipy-openblas:Haswell"
    assert kernels_fingerprint([], None) == "none found"
    assert "SkylakeX" in UNRECORDED_BLAS_KERNELS  # the records made before any was named: AVX-512


def test_numpy_avx512_code_kept_off_computes_as_an_avx2_process():
    # numpy's AVX-512 exp differs from its AVX2 one in the last bits; with its AVX-512 targets
    # disabled before import, a process computes as one on an AVX2 machine and says so.
    import os
    import subprocess
    import sys

    from quadclimb.artifacts import numpy_avx512_targets

    script = ("import numpy as np, hashlib; from quadclimb.artifacts import blas_kernels, numpy_uses_avx512; "
              "x = np.random.default_rng(0).normal(size=1000); "
              "print(blas_kernels(), numpy_uses_avx512(), hashlib.sha256(np.exp(x).tobytes()).hexdigest(), sep='|')")

    def fresh_process(**env: str) -> tuple[str, str, str]:
        base = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
        done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, env={**base, **env})
        kernels, avx512, exp_digest = done.stdout.strip().split("|")
        return kernels, avx512, exp_digest

    here = fresh_process()
    off = fresh_process(NPY_DISABLE_CPU_FEATURES=" ".join(numpy_avx512_targets())) if numpy_avx512_targets() else here
    assert off[1] in ("False", "None") and "numpy:AVX-512" not in off[0]
    if here[1] == "True":  # this CPU runs numpy's AVX-512 code: off, other last bits and another string
        assert off[2] != here[2] and off[0] != here[0]
        # Named as numpy's only where the BLAS kernels do not imply it (an AMD Zen 4 or 5).
        assert here[0].endswith(", numpy:AVX-512") == ("SkylakeX" not in here[0])
    else:  # an AVX2 machine: nothing to keep off
        assert off == here
