# One idempotent setup step (.venv from PyPI only), then the jobs that need it.
#   make test    set up, lint (ruff), then run the whole test suite (unit, ros, e2e, realtime, faults)
#   make run     set up, then `lauv run` on the default scenario (writes runs/default/run.mcap)
#   make bench   set up, then `lauv bench`
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
PKGS   := lauv_msgs_py lauv_dynamics lauv_observer lauv_control lauv_bringup
SOURCES := $(shell find src config -type f -not -path '*/build/*' -not -path '*.egg-info*' -not -path '*__pycache__*' 2>/dev/null)

export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export RMW_IMPLEMENTATION ?= rmw_fastrtps_cpp

.PHONY: setup lint test test-unit run bench clean
setup: $(VENV)/.pkgs-stamp

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)

$(VENV)/.deps-stamp: requirements.txt constraints.txt | $(VENV)/bin/python
	$(VENV)/bin/pip install --quiet -r requirements.txt -c constraints.txt
	touch $@

# Non-editable install: the ament marker, package.xml, config/ and the lib/<pkg> launchers are
# wheel data files, which editable installs do not copy.
$(VENV)/.pkgs-stamp: $(VENV)/.deps-stamp $(SOURCES)
	rm -rf $(addprefix src/,$(addsuffix /build,$(PKGS)))
	$(VENV)/bin/pip install --quiet --no-deps --no-build-isolation --force-reinstall $(addprefix ./src/,$(PKGS))
	rm -rf $(addprefix src/,$(addsuffix /build,$(PKGS)))
	touch $@

lint: setup
	$(VENV)/bin/ruff check src tests

test: setup lint
	scripts/isolated $(VENV)/bin/python -m pytest $(PYTEST_ARGS)

test-unit: setup
	scripts/isolated $(VENV)/bin/python -m pytest -m unit $(PYTEST_ARGS)

run: setup
	scripts/isolated $(VENV)/bin/lauv run $(RUN_ARGS)

bench: setup
	scripts/isolated $(VENV)/bin/lauv bench $(BENCH_ARGS)

clean:
	rm -rf $(VENV) runs
