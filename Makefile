# The two set-up commands of the README: `make run` and `make test`.
# Each creates .venv if missing and installs the package with what it needs.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: run test simulate bench study clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip

$(STAMP): setup.py setup.cfg package.xml | $(PY)
	$(PY) -m pip install -q -e '.[ros,test,dask]'
	touch $@

## run: the paper's mission through the three ROS nodes, recorded and reported
run: $(STAMP)
	ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST $(VENV)/bin/mission_runner $(ARGS)

## simulate: the same scenario through the ROS-free core simulator
simulate: $(STAMP)
	$(VENV)/bin/simulate $(ARGS)

## test: the test suite
test: $(STAMP)
	$(PY) -m pytest $(PYTEST_ARGS)

clean:
	rm -rf $(VENV) build install log *.egg-info

## bench: the benchmark suite (docs/benchmarks.md and .json)
bench: $(STAMP)
	ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST $(PY) bench/run.py $(ARGS)

## study: the paper's SMC vs FSMC comparison and a campaign, written to docs/results.md
study: $(STAMP)
	ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST $(VENV)/bin/paper_study $(ARGS)
