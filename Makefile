# quadclimb make targets. Everything runs inside .venv, created on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: help setup demo lint test test-all bench clean lock check-install artifacts train-lowlevel labels value value-sweep eval-lowlevel plans reproduce robustness noise-ablation reproduce-exhaustive

help:  ## list the targets
	@grep -E '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | sed -E 's/:.*## /\t/' | expand -t 22

# constraints.txt pins every package to the versions the committed results were made with.
$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)  ## create .venv and install quadclimb with its test extras, at the pinned versions

# Pins already in constraints.txt are kept where they still fit (uv reads the file as preferences),
# so adding a dependency moves only what it must. --universal --python-version 3.10: one file for
# every Python that pyproject.toml admits.
lock: $(STAMP)  ## re-pin constraints.txt after a dependency change in pyproject.toml
	$(PY) -m pip install --quiet uv==0.13.15
	$(VENV)/bin/uv pip compile pyproject.toml --extra test --universal --python-version 3.10 \
		--custom-compile-command 'make lock' --quiet -o constraints.txt

check-install:  ## pip install . (not editable) into a fresh venv and run show + plan from outside the repo
	bash scripts/check_install.sh

demo: $(STAMP)  ## render the obstacles, plan the 4 cm step, replay the plan to out/step4cm_replay.gif
	$(PY) scripts/demo.py

lint: $(STAMP)  ## ruff and the one-way layers contract (import-linter)
	$(VENV)/bin/ruff check quadclimb tests scripts setup.py
	$(VENV)/bin/lint-imports

test: lint  ## lint, then every test not marked slow (what CI runs; a few minutes)
	$(PY) -m pytest -q -m "not slow"

test-all: lint  ## lint, then every test, the slow ones included
	$(PY) -m pytest -q

bench: $(STAMP)  ## run the benchmarks, writing bench/results.json
	$(PY) scripts/bench.py --out bench/results.json

# Regenerating the learned artifacts under configs/ (long: these are not tests). Each recipe is
# the exact command whose provenance the artifact records.
QC := $(VENV)/bin/quadclimb

# Both controllers search from the same start on the same tasks (flat and step2_6cm only); they
# differ in the pitch term alone: 300 (DESIGN.md's deviation, the shipped controller) and 0 (the
# paper's potential). An interrupted run continues with the same command and --resume.
TRAIN_LOWLEVEL := $(QC) train-lowlevel --tasks configs/lowlevel/tasks.yaml --initial configs/params/lowlevel_initial.yaml \
	--surface-distance signed --scenarios 5 --iterations 25 --coords 4 --workers 2 --seed 0

# lowlevel_hard.yaml (issue 12): the shipped controller searched on, with 8 scenarios drawn in the
# worlds of configs/noise/hard.yaml (per-foot friction, link masses, torque caps, 4 mrad servo
# noise) on the same tasks. Not the default: the robustness suite runs the shipped controller at
# both levels (README "Trained in `hard`'s worlds": it does worse there).
TRAIN_LOWLEVEL_HARD := $(QC) train-lowlevel --tasks configs/lowlevel/tasks.yaml --initial configs/params/lowlevel.yaml \
	--scenarios 8 --iterations 20 --coords 4 --workers 2 --seed 0 --out configs/params/lowlevel_hard.yaml --scenario-noise hard

train-lowlevel: $(STAMP)  ## PEGASUS policy search -> configs/params/lowlevel.yaml, lowlevel_pitch0.yaml (~20 min each on 2 cores), lowlevel_hard.yaml (~40 min)
	$(TRAIN_LOWLEVEL) --pitch-weight 300 --out configs/params/lowlevel.yaml
	$(TRAIN_LOWLEVEL) --pitch-weight 0 --out configs/params/lowlevel_pitch0.yaml
	$(TRAIN_LOWLEVEL_HARD)

# Held-out moves and crawl starts (obstacles training never sees), 5 noise scenarios each, success
# per obstacle: the retrained controllers, the shipped one with the surface potential of before
# (clamped), the hand-set start, and the controller shipped before issue 11 (trained on test
# obstacles; kept in results/lowlevel_eval/ for the comparison).
EVAL_LOWLEVEL := $(QC) eval-lowlevel --scenarios 5 --workers 2 --quiet
eval-lowlevel: $(STAMP)  ## held-out success per obstacle of each controller, also in hard's worlds -> results/lowlevel_eval/*.txt (~10 min)
	set -e; for set in heldout heldout_crawl; do \
		t=configs/lowlevel/$$set.yaml; o=results/lowlevel_eval/$$set; \
		$(EVAL_LOWLEVEL) --tasks $$t --params configs/params/lowlevel.yaml > $${o}_pitch300.txt; \
		$(EVAL_LOWLEVEL) --tasks $$t --params configs/params/lowlevel.yaml --surface-distance clamped > $${o}_pitch300_clamped.txt; \
		$(EVAL_LOWLEVEL) --tasks $$t --params configs/params/lowlevel_pitch0.yaml > $${o}_pitch0.txt; \
		$(EVAL_LOWLEVEL) --tasks $$t --params configs/params/lowlevel_initial.yaml --pitch-weight 300 > $${o}_initial_pitch300.txt; \
		$(EVAL_LOWLEVEL) --tasks $$t --params results/lowlevel_eval/lowlevel_before_issue11.yaml > $${o}_before_issue11.txt; \
		$(EVAL_LOWLEVEL) --tasks $$t --params configs/params/lowlevel_hard.yaml > $${o}_hard.txt; \
		$(EVAL_LOWLEVEL) --tasks $$t --params configs/params/lowlevel.yaml --scenario-noise hard > $${o}_pitch300_in_hard.txt; \
		$(EVAL_LOWLEVEL) --tasks $$t --params configs/params/lowlevel_hard.yaml --scenario-noise hard > $${o}_hard_in_hard.txt; \
	done
	head -n 3 results/lowlevel_eval/*.txt

labels: $(STAMP)  ## demonstration + suboptimal footsteps on the 2.6 cm step -> configs/labels/step2_6cm.yaml
	$(QC) label-footsteps --obstacle step2_6cm --params configs/params/lowlevel.yaml \
		--out configs/labels/step2_6cm.yaml --workers 2 --beam-width 10 --demo-max-stride 0.03

# alpha and beta from the recorded sweep (results/value_sweep/table.md, `make value-sweep`): no fit
# holds every margin on these labels; this one climbs step4cm with the smallest Bellman RMSE.
value: $(STAMP)  ## the QP of eq. 10 on those labels -> configs/params/value.yaml
	$(QC) fit-value --labels configs/labels/step2_6cm.yaml --method qp --alpha 0.001 --beta 10 --gamma 0.9 \
		--out configs/params/value.yaml

value-sweep: $(STAMP)  ## eq. 10 over alpha x beta: margins, delta, Bellman RMSE, step4cm and four_heights climbs -> results/value_sweep/ (~30 min)
	$(PY) scripts/sweep_value.py --labels configs/labels/step2_6cm.yaml --params configs/params/lowlevel.yaml \
		--alpha 0.0001 0.001 0.01 --beta 0 1 10 --climb step4cm:10 four_heights:2 --out results/value_sweep

PLANNED := step4cm irregular_6_3 angled_step4cm_20deg step6cm

# `plan` and `replay` exit 1 when the robot does not climb: that is a result the table reports
# (four_heights with the beta = 0 value is expected not to climb), so `|| [ $$? -eq 1 ]` lets it
# pass; bad input (2), an interrupt (130) or a crash still stops make.
NO_CLIMB_OK := || [ $$? -eq 1 ]

plans: $(STAMP)  ## plan and replay the README's obstacles with the shipped artifacts -> results/plans/ (~10 min)
	set -e; for o in $(PLANNED); do \
		$(QC) plan --obstacle $$o --workers 2 --out results/plans/$$o $(NO_CLIMB_OK); \
		$(QC) replay results/plans/$$o/plan.json > results/plans/$$o/replay.txt $(NO_CLIMB_OK); \
	done
	$(QC) plan --obstacle four_heights --beam-width 2 --fallback-width 0 --workers 2 --out results/plans/four_heights_w2 $(NO_CLIMB_OK)
	$(QC) replay results/plans/four_heights_w2/plan.json > results/plans/four_heights_w2/replay.txt $(NO_CLIMB_OK)
	$(QC) fit-value --labels configs/labels/step2_6cm.yaml --method qp --alpha 0.001 --beta 0 --gamma 0.9 \
		--out results/plans/value_beta0.yaml
	$(QC) plan --obstacle four_heights --beam-width 2 --fallback-width 0 --workers 2 --value results/plans/value_beta0.yaml \
		--out results/plans/four_heights_w2_beta0 $(NO_CLIMB_OK)
	$(QC) replay results/plans/four_heights_w2_beta0/plan.json > results/plans/four_heights_w2_beta0/replay.txt $(NO_CLIMB_OK)
	$(PY) scripts/plan_table.py $(addprefix results/plans/,$(PLANNED) four_heights_w2 four_heights_w2_beta0) > results/plans/table.md
	cat results/plans/table.md

reproduce: $(STAMP)  ## the paper's experiments: suites paper, ablations, baselines -> results/<suite>/ (~45 min)
	$(QC) bench-suite --suite configs/suites/paper.yaml --workers 2
	$(QC) bench-suite --suite configs/suites/ablations.yaml --workers 2
	$(QC) bench-suite --suite configs/suites/baselines.yaml --workers 2

# Issue 12: each family's nominal plan open-loop and closed-loop under mild and hard noise, seeds
# 1-10. Finished runs are kept: an interrupted run continues with the same command.
robustness: $(STAMP)  ## climbs under noise, open vs closed loop -> results/robustness/ (~1 h on 2 cores when every closed-loop run is stale)
	$(QC) bench-suite --suite configs/suites/robustness.yaml --workers 2

# Which factor of `hard` breaks the closed loop: each factor alone (configs/noise/ablation/) on the
# robustness suite's robust plans; runs kept under runs/noise-ablation/, table in its summary.md.
noise-ablation: $(STAMP)  ## closed loop with one factor of hard noise at a time, 4 cm step, seeds 1-5 (~30 min on 2 cores, an estimate)
	$(PY) scripts/noise_ablation.py --level hard --obstacles step4cm --seeds 5 --processes 2

reproduce-exhaustive: $(STAMP)  ## the paper suite with the exhaustive planner (--no-screen) -> results/paper_exhaustive/ (make bench compares moves with results/paper)
	$(QC) bench-suite --suite configs/suites/paper.yaml --workers 2 --no-screen --out results/paper_exhaustive

artifacts: train-lowlevel labels value  ## regenerate every learned artifact, in order

clean:  ## remove .venv, build files and outputs
	rm -rf $(VENV) build *.egg-info out runs bench .pytest_cache
