# uavoid: every target creates ./.venv and installs into it, so a fresh clone needs nothing else.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
OUT ?= results/paper
# the tests run on every core (pytest-xdist, an idle worker taking queued tests from a
# busy one); `make test PYTEST_ARGS=` runs them in one process
PYTEST_ARGS ?= -n auto --dist worksteal

.PHONY: help venv install install-all paper test lint types pytest bench clean

help:
	@echo "make paper   - set up and run the paper's simulation study into $(OUT)"
	@echo "make test    - set up with all extras, then lint, type check and run the tests"
	@echo "make bench   - print the benchmark figures (benchmarks/)"

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# the main job needs the optimum (CasADi) for its optimality gap
$(VENV)/.installed: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[optimal,progress]"
	touch $@

$(VENV)/.installed-all: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[all]"
	touch $@ $(VENV)/.installed

install: $(VENV)/.installed
install-all: $(VENV)/.installed-all

paper: $(VENV)/.installed
	$(BIN)/uavoid paper --out $(OUT)

lint: $(VENV)/.installed-all
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks

types: $(VENV)/.installed-all
	$(BIN)/mypy

pytest: $(VENV)/.installed-all
	$(BIN)/pytest -q $(PYTEST_ARGS)

test: lint types pytest

bench: $(VENV)/.installed-all
	@for f in benchmarks/bench_*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache build dist
