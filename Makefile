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
	@echo "make: compiling the integrators once (numba, about 30 s; every later run loads them) ..."
	@$(BIN)/python -m frictionlab.sim.precompile
	@echo "make: installed; next time this step is skipped"
	@touch $(STAMP)

DOCS_STAMP := $(VENV)/.docs-installed

$(DOCS_STAMP): $(STAMP) pyproject.toml
	@echo "make: installing the documentation tools (sphinx, numpydoc, pydata-sphinx-theme, sphinx-gallery, myst-parser) ..."
	@$(BIN)/python -m pip install --quiet --progress-bar off -e ".[docs]"
	@touch $(DOCS_STAMP)

.PHONY: install reproduce test bench docs docs-check docs-clean clean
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

# the site: docs/_build/html (warnings are errors; the gallery runs); docs-check then tests that build
# (tests/test_site.py: API pages, internal links and anchors, and in headless Chromium no console error)
docs: $(DOCS_STAMP)
	$(BIN)/python -m sphinx -b html -W --keep-going -q docs docs/_build/html
	@echo "make: the site is docs/_build/html/index.html"

docs-check: docs
	FRICTIONLAB_SITE=docs/_build/html FRICTIONLAB_SITE_REQUIRED=1 $(BIN)/python -m pytest tests/test_site.py -p no:randomly $(ARGS)

docs-clean:
	rm -rf docs/_build docs/gallery docs/api docs/guide/_models docs/sg_execution_times.rst

clean:
	rm -rf $(VENV) frictionlab-output
