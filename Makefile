# Everything builds from pyproject.toml into a local .venv on first use (and again when
# pyproject.toml changes), so a fresh clone needs only `make console` or `make test`.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: console test test-fast lint typecheck bench clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	@touch $(STAMP)

console: $(STAMP)
	$(BIN)/hmhe-console

# The whole suite on both cores; slow end-to-end tests included.
test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

# Everything but the slow end-to-end tests, for the edit loop.
test-fast: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q -m "not slow"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

# Types: strict on the protocol, store, run loop and screens (pyproject.toml [tool.mypy]).
typecheck: $(STAMP)
	$(BIN)/mypy

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
