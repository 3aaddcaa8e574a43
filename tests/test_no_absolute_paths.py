"""Committed files name no machine's folders (issue 9).

A path like `/work/main/configs/...` in a committed plan or report is true on one machine only:
elsewhere it misleads a reader and breaks any code that follows it. Artifacts record files with
`resources.repo_relative`; this scans what is committed, so a file made before that, or edited by
hand, cannot slip in.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("configs", "results", "docs", "README.md")
# A root folder of a user, a checkout or a temporary run, at the start of a path: not preceded by
# a name character, so `runs/tmp/x` or `https://host/home/` do not count.
ABSOLUTE = re.compile(r"(?<![\w.~-])/(?:work|tmp|home|root|Users)/")


def tracked_text_files() -> list[Path]:
    try:
        listed = subprocess.run(
            ["git", "ls-files", "-z", "--", *SCANNED], cwd=ROOT, capture_output=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the committed files cannot be listed")
    files = []
    for name in listed.decode().split("\0"):
        path = ROOT / name
        if not name or not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" not in data:  # PNG, GIF and .npz files hold NUL bytes; text files do not
            files.append(path)
    return files


def absolute_paths_in(path: Path) -> list[str]:
    text = path.read_text(encoding="utf-8", errors="replace")
    rel = path.relative_to(ROOT).as_posix()
    return [f"{rel}:{n}: {line.strip()[:160]}" for n, line in enumerate(text.splitlines(), 1) if ABSOLUTE.search(line)]


@pytest.mark.parametrize(
    ("line", "found"),
    [
        ('"command": "quadclimb plan --value /work/main/configs/params/value.yaml"', True),
        ('"path": "/tmp/pytest-1/t.yaml"', True),
        ("see /home/ann/quadclimb or /root/x", True),
        ('"path": "configs/obstacles/step4cm.yaml"', False),
        ("--out runs/tmp/plan and https://example.org/home/page", False),
    ],
)
def test_the_pattern_finds_absolute_paths_only(line: str, found: bool) -> None:
    assert bool(ABSOLUTE.search(line)) is found


def test_committed_text_files_hold_no_absolute_paths() -> None:
    files = tracked_text_files()
    assert any(p.name == "plan.json" for p in files), "the scan found none of the committed plans"
    offending = [hit for path in files for hit in absolute_paths_in(path)]
    assert not offending, "absolute machine paths in committed files:\n" + "\n".join(offending)
