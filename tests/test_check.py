"""`quadclimb check` knows every kind of file the toolkit reads, and the one YAML reader refuses
duplicate keys and tags in every one of them with one line naming file, key and line."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from quadclimb.artifacts import ArtifactError
from quadclimb.checks import check_file
from quadclimb.cli import app
from quadclimb.lowlevel.params import load_params
from quadclimb.resources import data_root
from quadclimb.schema import ConfigError

ROOT = data_root()


def tracked_configs() -> list[Path]:
    listed = subprocess.run(["git", "ls-files", "configs"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return [ROOT / line for line in listed.split()]


def test_every_file_under_configs_checks_ok():
    files = tracked_configs()
    assert len(files) >= 19  # obstacles, params, curve, labels, tasks, suites
    result = CliRunner().invoke(app, ["check", *map(str, files)])
    assert result.exit_code == 0, result.output
    assert result.output.count("ok: ") == len(files)


@pytest.mark.parametrize(
    "name, summary",
    [
        ("suites/paper.yaml", "bench suite 'paper'"),
        ("params/lowlevel.yaml", "low-level controller parameters"),
        ("params/lowlevel.curve.csv", "learning curve"),
        ("params/lowlevel.curve.png", "PNG image"),
        ("labels/step2_6cm.yaml", "footstep labels"),
        ("params/value.yaml", "value weights"),
        ("lowlevel/tasks.yaml", "single-foot tasks"),
        ("obstacles/step4cm.yaml", "terrain 'step4cm'"),
        ("noise/mild.yaml", "noise level 'mild'"),
    ],
)
def test_each_kind_is_recognised(name, summary):
    assert summary in check_file(ROOT / "configs" / name)


def test_a_plan_checks_ok():
    assert "footstep plan on 'step4cm'" in check_file(ROOT / "results" / "plans" / "step4cm" / "plan.json")


def _copy_with(tmp_path: Path, source: str, edit) -> Path:
    text = (ROOT / "configs" / source).read_text()
    path = tmp_path / Path(source).name
    path.write_text(edit(text))
    return path


def test_duplicate_key_in_a_parameter_file_is_refused_with_its_line(tmp_path):
    path = _copy_with(tmp_path, "params/lowlevel.yaml", lambda t: t + "pitch_weight: 0.0\n")
    line = len(path.read_text().splitlines())
    with pytest.raises(ArtifactError) as error:
        load_params(path)  # before: the last value won, silently
    assert error.value.key == "pitch_weight"
    assert f"again on line {line}" in str(error.value) and "\n" not in str(error.value)
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2
    assert f"{path}: pitch_weight: expected each key once per mapping" in result.output


@pytest.mark.parametrize(
    "source",
    ["suites/paper.yaml", "lowlevel/tasks.yaml", "labels/step2_6cm.yaml", "params/value.yaml", "obstacles/step4cm.yaml"],
)
def test_duplicate_top_level_key_refused_in_every_kind(tmp_path, source):
    path = _copy_with(tmp_path, source, lambda t: t + "description: twice\ndescription: twice\n")
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2, result.output
    assert "description: expected each key once per mapping" in result.output
    assert "Traceback" not in result.output


def test_nested_duplicate_key_names_its_path(tmp_path):
    path = _copy_with(tmp_path, "obstacles/step4cm.yaml", lambda t: t.replace("yaw_deg: 0.0\n", "yaw_deg: 0.0\n    yaw_deg: 1.0\n", 1))
    with pytest.raises(ConfigError) as error:
        check_file(path)
    assert error.value.key == "boxes[0].yaw_deg"


def test_tags_are_refused_even_harmless_ones(tmp_path):
    path = _copy_with(tmp_path, "params/lowlevel.yaml", lambda t: t.replace("pitch_weight: ", "pitch_weight: !!float ", 1))
    with pytest.raises(ArtifactError, match="no tags"):
        load_params(path)


def test_json_duplicate_key_is_refused(tmp_path):
    text = (ROOT / "results" / "plans" / "step4cm" / "plan.json").read_text()
    path = tmp_path / "plan.json"
    path.write_text(text.replace('"success":', '"success": false, "success":', 1))
    with pytest.raises(ConfigError) as error:
        check_file(path)
    assert error.value.key == "success"


def test_bad_suite_and_bad_curve_exit_2(tmp_path):
    suite = _copy_with(tmp_path, "suites/paper.yaml", lambda t: t.replace("planner: beam, width: 10", "planner: teleport, width: 10"))
    # the success_rate of iteration 0 (line 2), whatever the shipped curve's numbers are
    curve = _copy_with(tmp_path, "params/lowlevel.curve.csv", lambda t: re.sub(r"^(0,[^,]*,)[^,]*", r"\1lots", t, count=1, flags=re.M))
    for path, words in ((suite, "methods[0]"), (curve, "line 2.success_rate: expected a finite number")):
        result = CliRunner().invoke(app, ["check", str(path)])
        assert result.exit_code == 2 and words in result.output, result.output


def test_unknown_kind_names_the_known_ones(tmp_path):
    path = tmp_path / "x.yaml"
    path.write_text("schema_version: 1\nkind: teleporter\n")
    with pytest.raises(ConfigError, match="bench_suite"):
        check_file(path)
