# racesim: two commands on a fresh machine.
#   make demo   creates .venv, installs racesim, runs the default Darlington scenario into out/
#   make test   the full test suite, plus ruff check and ruff format --check
#   make test-fast  the fast lane: no solves, no simulations (under 2 minutes)
#   make fuzz-nightly  the hardening suite randomised, FUZZ_FACTOR (default 20) times the fuzz examples
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# test processes (pytest-xdist): one per core; a test file runs whole in one of them
TEST_WORKERS ?= auto
PYTEST := OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(PY) -m pytest -q -p no:cacheprovider -n $(TEST_WORKERS) --dist loadfile

.PHONY: demo test test-fast fuzz-nightly install lint format clean

$(STAMP): pyproject.toml plugins/racesim-brush-tyre/pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	$(PY) -m pip install --quiet -e plugins/racesim-brush-tyre
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/racesim demo scenarios/darlington.yaml --out out/darlington --force

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PYTEST)

test-fast: $(STAMP)
	$(PYTEST) -m "not solve and not slow"

FUZZ_FACTOR ?= 20
fuzz-nightly: $(STAMP)
	RACESIM_FUZZ_NIGHTLY=$(FUZZ_FACTOR) $(PYTEST) tests/hardening -m "not slow"

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

clean:
	rm -rf $(VENV) out .pytest_cache .ruff_cache
