# quadclimb make targets. Everything runs inside .venv, created on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: help setup demo test bench clean

help:  ## list the targets
	@grep -E '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | sed -E 's/:.*## /\t/' | expand -t 22

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)  ## create .venv and install quadclimb with its test extras

demo: $(STAMP)  ## render every shipped obstacle with the robot at its start pose into out/
	$(PY) scripts/demo.py

test: $(STAMP)  ## run the test suite
	$(PY) -m pytest -q

bench: $(STAMP)  ## run the benchmarks, writing bench/results.json
	$(PY) scripts/bench.py --out bench/results.json

clean:  ## remove .venv, build files and outputs
	rm -rf $(VENV) build *.egg-info out runs bench .pytest_cache
