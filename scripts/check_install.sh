#!/usr/bin/env bash
# Does quadclimb work as an installed wheel, away from its checkout (issue 9)?
#
# Copies the repository's files (tracked and new, not ignored: what a clone would hold, without
# the checkout's build/ leftovers) to a temporary folder, installs that with
# `pip install -c constraints.txt .` (not editable) into a fresh venv, and from another temporary
# folder runs `quadclimb show` and `quadclimb plan`, so the URDF, obstacles, parameters
# and value weights must all come from the installed package. Exits non-zero at the first
# failure. Not part of `make test`: it installs everything into a new venv (about a minute here).
#
#     bash scripts/check_install.sh        # or: make check-install
set -euo pipefail

repo="$(cd "$(dirname "$0")/.." && pwd)"
python="${PYTHON:-python3}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
start=$SECONDS
step() { printf '[%4ds] %s\n' "$((SECONDS - start))" "$*"; }

step "copying the repository's files to $work/src"
mkdir "$work/src"
# --ignore-failed-read: a tracked file deleted in the work tree is left out (tar names it).
git -C "$repo" ls-files -z --cached --others --exclude-standard \
    | tar -C "$repo" --null -T - --ignore-failed-read -cf - | tar -C "$work/src" -xf -

step "installing into a fresh venv: pip install -c constraints.txt . (not editable)"
"$python" -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --upgrade pip
"$work/venv/bin/python" -m pip install --quiet -c "$work/src/constraints.txt" "$work/src"
rm -rf "$work/src"  # nothing may come from a source tree from here on

mkdir "$work/run"
cd "$work/run"
qc="$work/venv/bin/quadclimb"

root="$("$work/venv/bin/python" -c 'from quadclimb.resources import data_root; print(data_root())')"
step "data root: $root"
case "$root" in
    "$work/venv/"*) ;;
    *) echo "FAIL: the data root is not inside the installed package" >&2; exit 1 ;;
esac

step "quadclimb show --obstacle step4cm --out step4cm.png"
"$qc" show --obstacle step4cm --out step4cm.png
[ -s step4cm.png ] || { echo "FAIL: show wrote no step4cm.png" >&2; exit 1; }

step "quadclimb plan --obstacle step4cm --workers 2 --out plan"
# The paper's planner (width 10) with the shipped artifacts: it climbs the step (about 100 s on 2
# cores here), which only works if the wheel's parameters, value and obstacles are all found.
status=0
"$qc" plan --obstacle step4cm --workers 2 --out plan || status=$?
[ "$status" -eq 0 ] || { echo "FAIL: plan exited $status (0 = climbed)" >&2; exit 1; }
step "quadclimb check plan/plan.json"
"$qc" check plan/plan.json

recorded="$("$work/venv/bin/python" -c 'import json; print(json.load(open("plan/plan.json"))["obstacle"]["path"])')"
step "plan.json records the obstacle as $recorded"
[ "$recorded" = configs/obstacles/step4cm.yaml ] \
    || { echo "FAIL: expected the shipped obstacle's relative path configs/obstacles/step4cm.yaml" >&2; exit 1; }

step "PASS: installed quadclimb works outside the repository"
