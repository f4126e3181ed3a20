# The README's quick start: `make demo` and `make test`, each from a fresh clone.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install demo test test-fast lint bench docs clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[all,dev,docs,pandas]"
	touch $(STAMP)

# The main job on the built-in default study: the thesis's whole study (harris2010) into
# ./results/harris2010-<timestamp>/, and a figure of the default design.
demo: install
	$(BIN)/samm optimize
	mkdir -p results
	$(BIN)/samm evaluate --plot results/harris2010-design.png

lint: install
	$(BIN)/ruff check src tests benchmarks

# The suite runs on every core, up to 4, where pytest-xdist (the dev extra) is installed, and
# in one process where it is not; PYTEST_WORKERS=0 runs it in one process anyway.
PYTEST_WORKERS ?= auto
PARALLEL = $$($(BIN)/python -c "import xdist" 2>/dev/null && [ "$(PYTEST_WORKERS)" != 0 ] \
	&& echo "-n $(PYTEST_WORKERS) --maxprocesses 4 --dist loadgroup --no-loadscope-reorder")

# The whole suite. Without Chromium the browser tests skip (SAMM_REQUIRE_BROWSER=1 makes them
# fail instead, as in CI: .ci/run).
test: lint
	$(BIN)/python -m pytest $(PARALLEL)

# The inner loop: lint and every test not marked slow (`pytest -m slow` runs just those).
test-fast: lint
	$(BIN)/python -m pytest $(PARALLEL) -m "not slow"

bench: install
	$(BIN)/python benchmarks/bench_kinematics.py
	$(BIN)/python benchmarks/bench_maps.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_pareto.py
	$(BIN)/python benchmarks/bench_optimize.py
	$(BIN)/python benchmarks/bench_report.py
	$(BIN)/python benchmarks/bench_cluster.py --quick
	$(BIN)/python benchmarks/bench_explorer.py

# The documentation site, offline, warnings as errors: docs/cli.md regenerated from the parsers,
# the mechanisms' figures drawn and the report and explorer screenshots taken (docs/figures/,
# generated; the screenshots need Chromium, and are skipped with a line saying so without it),
# then MkDocs (the docs extra) into site/.
docs: install
	$(BIN)/python docs/gen_cli.py
	$(BIN)/python docs/gen_figures.py
	$(BIN)/python docs/gen_screenshots.py
	$(BIN)/python -m mkdocs build --strict

clean:
	rm -rf $(VENV) build dist site *.egg-info src/*.egg-info .pytest_cache .ruff_cache .hypothesis
