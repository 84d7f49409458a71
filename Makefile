# Two entry points (see README Quickstart): `make reproduce` and `make test`.
# Each creates .venv and installs the package with its dependencies on first use.
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

$(STAMP): pyproject.toml
	@command -v $(PY) >/dev/null 2>&1 || { echo "need $(PY) on PATH (or run: make PY=python3 ...)"; exit 2; }
	@echo "make: creating $(VENV) with $(PY) ..."
	@$(PY) -m venv $(VENV)
	@echo "make: upgrading pip ..."
	@$(BIN)/python -m pip install --quiet --upgrade pip
	@echo "make: installing frictionlab and its dependencies (numpy, scipy, numba, sympy, matplotlib, pandas, pyarrow, dask) into $(VENV) — a minute or two on first use ..."
	@$(BIN)/python -m pip install --quiet --progress-bar off -e ".[test]"
	@echo "make: installed; next time this step is skipped"
	@touch $(STAMP)

.PHONY: install reproduce test bench clean
install: $(STAMP)

reproduce: $(STAMP)
	@echo "make: running frictionlab reproduce $(ARGS) (every scenario of Section 4; the first run compiles the kernels)"
	$(BIN)/frictionlab reproduce $(ARGS)

# the suite on TEST_JOBS processes (pytest-xdist, one test file per process at a time: a file's
# module fixtures are built once); TEST_JOBS=1 runs it in this process
TEST_JOBS ?= 2
test: $(STAMP)
	$(BIN)/python -m pytest $(if $(filter 1,$(TEST_JOBS)),,-n $(TEST_JOBS) --dist loadfile) $(ARGS)

# peers missing from .venv are skipped; install them with: $(BIN)/pip install -e ".[bench]"
bench: $(STAMP)
	$(BIN)/python benchmarks/engine.py $(ARGS)

clean:
	rm -rf $(VENV) frictionlab-output
