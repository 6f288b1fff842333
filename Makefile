# The two commands of the README: `make demo` and `make test`. Both create .venv on first use.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: demo test lint mutants clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $@

demo: $(BIN)/.installed
	$(BIN)/f2f-track demo --force

test: $(BIN)/.installed
	$(BIN)/python -m pytest

# Mutation testing of the core (docs/mutation.md): about an hour on 2 cores from scratch; a rerun
# re-tests only what changed. Not part of .ci/run.
mutants: $(BIN)/.installed
	$(BIN)/python -m pip install -q -e '.[mutants]'
	$(BIN)/python scripts/mutants.py --max-children 2

lint: $(BIN)/.installed
	$(BIN)/ruff check f2f_track tests scripts examples

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache demo_out mutants
