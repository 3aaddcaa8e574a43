"""ControllerParams: names, vector/dict/YAML round trips, validation, search box."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml

from quadclimb.artifacts import ArtifactError
from quadclimb.lowlevel.params import (
    DEFAULT_INITIAL,
    PARAM_NAMES,
    ControllerParams,
    load_params,
    log_scale_mask,
    lower_bounds,
    read_params_artifact,
    save_params,
    upper_bounds,
)
from quadclimb.schema import ConfigError

PROV = {"command": "quadclimb search --seed 7", "seed": 7, "configs": {"tasks": {"path": "t.yaml", "sha256": "ab"}}}


def test_names_order_and_dataclass_fields_agree():
    assert PARAM_NAMES == tuple(f"rho{i}" for i in range(1, 17)) + ("lambda1", "lambda2", "tau1", "tau2")
    names = [f.name for f in dataclasses.fields(ControllerParams)]
    assert names == [*PARAM_NAMES, "pitch_weight", "surface_distance"]


def test_default_initial_is_designs_workable_start():
    expected = [30, 0.3, 100, 3000, 0.6, 150, 4400, 0.02, 100, 90, 90, 6000, 30, 500, 0.02, 0.02, 0.008, 0.015, 10, 300]
    np.testing.assert_array_equal(DEFAULT_INITIAL.to_vector(), expected)
    assert DEFAULT_INITIAL.pitch_weight == 0.0
    assert isinstance(DEFAULT_INITIAL.tau1, int) and isinstance(DEFAULT_INITIAL.tau2, int)


def test_search_box_contains_default_and_suits_log_search():
    lo, hi, log = lower_bounds(), upper_bounds(), log_scale_mask()
    assert lo.shape == hi.shape == log.shape == (20,) and log.dtype == bool
    assert np.all(lo < hi) and np.all(lo >= 0.0)
    v = DEFAULT_INITIAL.to_vector()
    assert np.all((lo <= v) & (v <= hi))
    assert np.all(lo[log] > 0.0)  # log space needs a positive box
    assert all(log[i] for i in range(16) if PARAM_NAMES[i] not in ("rho8", "rho15", "rho16"))
    assert not log[16:].any()  # lambdas (m) and taus (steps) are linear
    # Any clipped vector is a valid parameter set (tau1 <= tau2 by construction of the box).
    rng = np.random.default_rng(0)
    for _ in range(50):
        ControllerParams.from_vector(np.clip(rng.uniform(lo - 1.0, hi + 100.0), lo, hi))
    lo[0] = -1.0  # fresh arrays: mutating one does not change the next
    assert lower_bounds()[0] > 0.0


def test_vector_round_trip_and_tau_rounding():
    p = dataclasses.replace(DEFAULT_INITIAL, rho5=0.123456789012345, pitch_weight=40.0)
    assert ControllerParams.from_vector(p.to_vector(), pitch_weight=40.0) == p
    v = p.to_vector()
    v[18], v[19] = 9.6, 250.4
    q = ControllerParams.from_vector(v)
    assert (q.tau1, q.tau2) == (10, 250) and isinstance(q.tau1, int)
    with pytest.raises(ValueError, match="shape"):
        ControllerParams.from_vector(v[:19])
    v[3] = np.nan
    with pytest.raises(ValueError, match="rho4"):
        ControllerParams.from_vector(v)
    v[3] = -1.0
    with pytest.raises(ValueError, match="rho4"):
        ControllerParams.from_vector(v)
    v[3], v[18], v[19] = 1.0, 50.0, 40.0
    with pytest.raises(ValueError, match="tau1"):
        ControllerParams.from_vector(v)


def test_dict_round_trip():
    p = dataclasses.replace(DEFAULT_INITIAL, rho7=1234.5, tau1=0, tau2=0)
    d = p.to_dict()
    assert list(d) == list(PARAM_NAMES)
    assert ControllerParams.from_dict(d, "<dict>") == p
    assert ControllerParams.from_dict(d, "<dict>", pitch_weight=12.0).pitch_weight == 12.0
    d["tau1"] = 0.0  # integral float accepted for a tau
    assert ControllerParams.from_dict(d, "<dict>").tau1 == 0


def test_yaml_file_round_trip(tmp_path):
    p = dataclasses.replace(DEFAULT_INITIAL, rho2=0.1 + 0.2, rho12=1e-5, pitch_weight=30.0)
    path = save_params(p, tmp_path / "sub" / "lowlevel.yaml", PROV)
    assert [f.name for f in path.parent.iterdir()] == ["lowlevel.yaml"]  # no temp file left
    doc = yaml.safe_load(path.read_text())
    assert doc["schema_version"] == 1 and doc["kind"] == "lowlevel_params"
    assert doc["pitch_weight"] == 30.0 and list(doc["params"]) == list(PARAM_NAMES)
    assert doc["provenance"]["command"] == PROV["command"] and doc["provenance"]["seed"] == 7
    assert "package_version" in doc["provenance"]
    assert load_params(path) == p  # bit-exact floats
    q, prov = read_params_artifact(path)
    assert q == p and prov["configs"] == PROV["configs"]


BAD_VALUES = [
    ("rho3", "1.5", "a finite number >= 0"),
    ("rho3", None, "a finite number >= 0"),
    ("rho3", [1.0], "a finite number >= 0"),
    ("rho3", True, "a finite number >= 0"),
    ("rho3", math.nan, "a finite number >= 0"),
    ("rho3", math.inf, "a finite number >= 0"),
    ("lambda2", -0.001, "a finite number >= 0"),
    ("tau1", 2.5, "an integer >= 0"),
    ("tau2", -1, "an integer >= 0"),
    ("tau2", False, "an integer >= 0"),
]


@pytest.mark.parametrize("key,value,expected", BAD_VALUES)
def test_from_dict_rejects_bad_values_naming_the_key(key, value, expected):
    d = DEFAULT_INITIAL.to_dict()
    d[key] = value
    with pytest.raises(ConfigError) as err:
        ControllerParams.from_dict(d, "runs/p.yaml")
    assert err.value.file == "runs/p.yaml" and err.value.key == f"params.{key}"
    assert str(err.value).startswith(f"runs/p.yaml: params.{key}: expected {expected}")
    assert "\n" not in str(err.value)


def test_from_dict_rejects_missing_extra_and_tau_order():
    d = DEFAULT_INITIAL.to_dict()
    del d["rho11"]
    with pytest.raises(ConfigError, match=r"^f\.yaml: params\.rho11: expected this parameter to be present"):
        ControllerParams.from_dict(d, "f.yaml")
    d = DEFAULT_INITIAL.to_dict() | {"rho17": 1.0}
    with pytest.raises(ConfigError, match=r"^f\.yaml: params\.rho17: expected no such parameter"):
        ControllerParams.from_dict(d, "f.yaml")
    d = DEFAULT_INITIAL.to_dict() | {"tau1": 301}
    with pytest.raises(ConfigError, match=r"^f\.yaml: params\.tau1: expected tau1 <= tau2 \(300\)"):
        ControllerParams.from_dict(d, "f.yaml")
    with pytest.raises(ConfigError, match=r"^f\.yaml: pitch_weight: expected a finite number >= 0"):
        ControllerParams.from_dict(DEFAULT_INITIAL.to_dict(), "f.yaml", pitch_weight=-1.0)
    with pytest.raises(ConfigError, match=r"^f\.yaml: params: expected a mapping"):
        ControllerParams.from_dict([1, 2], "f.yaml")


def test_direct_construction_validates():
    with pytest.raises(ValueError, match="rho1"):
        dataclasses.replace(DEFAULT_INITIAL, rho1=-1.0)
    with pytest.raises(ValueError, match="tau1"):
        dataclasses.replace(DEFAULT_INITIAL, tau1=400)
    with pytest.raises(ValueError, match="pitch_weight"):
        dataclasses.replace(DEFAULT_INITIAL, pitch_weight=math.nan)


def _write(tmp_path, doc) -> str:
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return str(path)


def test_surface_distance_is_written_only_when_signed_and_read_back(tmp_path):
    # A clamped file has no key (files made before the option read and hash as they did); a
    # signed one says so, and survives the plan record's round trip.
    clamped = save_params(DEFAULT_INITIAL, tmp_path / "clamped.yaml", PROV)
    assert "surface_distance" not in yaml.safe_load(clamped.read_text())
    signed = dataclasses.replace(DEFAULT_INITIAL, surface_distance="signed")
    path = save_params(signed, tmp_path / "signed.yaml", PROV)
    assert yaml.safe_load(path.read_text())["surface_distance"] == "signed"
    assert load_params(path) == signed
    assert ControllerParams.from_record(signed.to_record(), "plan.json") == signed
    old_record = {k: v for k, v in signed.to_record().items() if k != "surface_distance"}
    assert ControllerParams.from_record(old_record, "plan.json").surface_distance == "clamped"
    assert DEFAULT_INITIAL.with_vector(signed.to_vector()) == DEFAULT_INITIAL
    assert signed.with_vector(DEFAULT_INITIAL.to_vector()) == signed
    with pytest.raises(ValueError, match="surface_distance"):
        dataclasses.replace(DEFAULT_INITIAL, surface_distance="smooth")


def test_load_rejects_bad_files(tmp_path):
    good = {
        "schema_version": 1,
        "kind": "lowlevel_params",
        "provenance": PROV,
        "params": DEFAULT_INITIAL.to_dict(),
        "pitch_weight": 0.0,
    }
    assert load_params(_write(tmp_path, good)) == DEFAULT_INITIAL
    path = _write(tmp_path, good | {"kind": "value_weights"})
    with pytest.raises(ArtifactError, match="kind"):
        load_params(path)
    path = _write(tmp_path, good | {"params": DEFAULT_INITIAL.to_dict() | {"rho6": "fast"}})
    with pytest.raises(ConfigError, match=r"p\.yaml: params\.rho6: expected a finite number"):
        load_params(path)
    path = _write(tmp_path, good | {"extra": 1})
    with pytest.raises(ConfigError, match=r"p\.yaml: extra: expected no such key"):
        load_params(path)
    path = _write(tmp_path, {k: v for k, v in good.items() if k != "pitch_weight"})
    with pytest.raises(ConfigError, match=r"p\.yaml: pitch_weight: expected a number >= 0"):
        load_params(path)
    path = _write(tmp_path, good | {"surface_distance": "smooth"})
    with pytest.raises(ConfigError, match=r"p\.yaml: surface_distance: expected one of clamped, signed"):
        load_params(path)
    path = _write(tmp_path, {k: v for k, v in good.items() if k != "params"})
    with pytest.raises(ConfigError, match=r"p\.yaml: params: expected a mapping"):
        load_params(path)
    with pytest.raises(ArtifactError, match="existing file"):
        load_params(tmp_path / "missing.yaml")
