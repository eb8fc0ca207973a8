# usv_drake: the two commands of the README, and a few helpers.
#   make run    set up .venv if needed, simulate the paper scenario into out/paper/
#   make test   set up .venv if needed, run the test suite (its slow tier is make test-slow)
SHELL := /bin/bash
PYTHON ?= $(shell command -v python3.12 2>/dev/null || echo python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
SCENARIO ?= scenarios/paper.yaml

.PHONY: run test test-slow test-all lint format diagrams docs bench lock clean

# Every package comes from requirements.lock, exact versions with their hashes, so a clone
# next year installs today's environment; usv_drake itself is installed last, editable and
# without build isolation (its build tools are in the lock too), and so is the installable
# example law, which the tests run through every command as a user's plug-in. Then the
# portable kernels are compiled into Numba's cache, so that no run waits for it.
$(STAMP): pyproject.toml requirements.lock examples/custom_law/pyproject.toml \
		examples/custom_law/usv_custom_law/__init__.py
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	@$(BIN)/python -c 'import sys; assert sys.version_info[:2] == (3, 12), \
		"usv_drake needs Python 3.12, .venv has " + sys.version.split()[0]'
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes \
		-r requirements.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps \
		--no-build-isolation -e .
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps \
		--no-build-isolation ./examples/custom_law
	$(BIN)/python -c 'from usv_drake.model import ieee_math; ieee_math.compile_kernels()'
	@touch $(STAMP)

run: $(STAMP)
	$(BIN)/usv-drake run $(SCENARIO) --out out/paper --force

# The suite in two tiers: `make test` leaves out the tests marked slow (long runs, the
# Otter's, whole benches, signal timings), `make test-slow` runs only those; CI runs both.
test: $(STAMP)
	$(BIN)/python -m pytest -q -n auto -m "not slow"

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -n auto -m slow

test-all: $(STAMP)
	$(BIN)/python -m pytest -q -n auto

lint: $(STAMP)
	$(BIN)/ruff check usv_drake tests examples tools
	$(BIN)/ruff format --check usv_drake tests examples tools
	$(BIN)/lint-imports

format: $(STAMP)
	$(BIN)/ruff format usv_drake tests examples tools
	$(BIN)/ruff check --fix usv_drake tests examples tools

# Regenerates the committed diagram graphs in diagrams/ (a test fails when they are stale).
diagrams: $(STAMP)
	$(BIN)/usv-drake diagrams --out diagrams --force

# Regenerates docs/scenario_reference.md from the schema's docstrings and docs/metrics.md
# from the metrics and their registry (a test fails when either is stale).
docs: $(STAMP)
	$(BIN)/python tools/scenario_reference.py
	$(BIN)/python tools/metrics_reference.py

# Regenerates requirements.lock from pyproject.toml (its dependencies and the test extra)
# and tools/lock-build.in; a test fails when the two disagree.
lock: $(STAMP)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check uv==0.13.8
	$(BIN)/uv pip compile --quiet --universal --python-version 3.12 --generate-hashes \
		--extra test pyproject.toml tools/lock-build.in -o requirements.lock

bench: $(STAMP)
	$(BIN)/usv-drake bench speed

clean:
	rm -rf out .pytest_cache .ruff_cache
