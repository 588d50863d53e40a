# The two set-up commands of the README: `make run` and `make test`.
# Each creates .venv if missing and installs the package with what it needs.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: run test test-under-load simulate bench study clean install-locked

# Two `make run` (or a `make run` and a `make test`) started at once must not install into the
# same .venv at the same time (pip removes and rewrites files the other is using): the install
# runs under a lock, and whoever gets it second finds the stamp fresh and installs nothing.
LOCK := $(shell command -v flock >/dev/null 2>&1 && echo flock $(VENV).lock)

$(STAMP): setup.py setup.cfg package.xml
	@$(LOCK) $(MAKE) --no-print-directory install-locked

install-locked:
	@if [ ! -x $(PY) ]; then $(PYTHON) -m venv $(VENV) && $(PY) -m pip install -q --upgrade pip; fi
	@if [ ! -f $(STAMP) ] || [ -n "$$(find setup.py setup.cfg package.xml -newer $(STAMP))" ]; then \
		echo "installing into $(VENV)"; \
		$(PY) -m pip install -q -e '.[ros,test,dask,fast]' && $(PY) -m auv_fsmc.core.kernel_cache && touch $(STAMP); \
	fi

## run: the paper's mission through the three ROS nodes, recorded and reported
run: $(STAMP)
	ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST $(VENV)/bin/mission_runner $(ARGS)

## simulate: the same scenario through the ROS-free core simulator
simulate: $(STAMP)
	$(VENV)/bin/simulate $(ARGS)

## test: the test suite
test: $(STAMP)
	$(PY) -m pytest $(PYTEST_ARGS)

## test-under-load: the test suite beside two CPU hogs (a busy CI machine); must pass too
test-under-load: $(STAMP)
	$(PY) bench/beside_hogs.py --hogs 2 -- $(MAKE) --no-print-directory test PYTEST_ARGS="$(PYTEST_ARGS)"

clean:
	rm -rf $(VENV) $(VENV).lock build install log *.egg-info

## bench: the benchmark suite (docs/benchmarks.md and .json)
bench: $(STAMP)
	ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST $(PY) bench/run.py $(ARGS)

## study: the paper's SMC vs FSMC comparison and a campaign, written to docs/results.md
study: $(STAMP)
	ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST $(VENV)/bin/paper_study $(ARGS)
