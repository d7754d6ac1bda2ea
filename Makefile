# Two commands: `make run` (set up .venv if needed, run the default campaign) and `make test`.
VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin
OUT ?= lpbench-out

.PHONY: run test test-all benchmarks mutate clean

$(BIN)/lpbench: pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

run: $(BIN)/lpbench
	$(BIN)/lpbench run --out $(OUT) --resume

test: $(BIN)/lpbench
	$(BIN)/python -m pytest -m "not slow"

test-all: $(BIN)/lpbench
	$(BIN)/python -m pytest

benchmarks: $(BIN)/lpbench
	for script in benchmarks/*.py; do $(BIN)/python $$script || exit 1; done

# Mutation testing (cosmic-ray; long, not part of CI): `make mutate` or `make mutate MUTATE_GROUPS="metrics dwb"`.
# It writes each mutant into the source files in turn: leave the tree alone until it has finished.
MUTATE_GROUPS ?=

$(BIN)/cosmic-ray: $(BIN)/lpbench
	$(BIN)/python -m pip install --quiet -e '.[test,mutate]'
	touch $@

mutate: $(BIN)/cosmic-ray
	$(BIN)/python scripts/mutate.py run $(MUTATE_GROUPS)

clean:
	rm -rf $(VENV) $(OUT) build *.egg-info
