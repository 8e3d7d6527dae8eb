# Two commands: `make demo` and `make test`. Each sets up .venv itself on a fresh machine.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test lint bench clean system-packages

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# The stamps are remade whenever pyproject.toml changes, so a new dependency gets installed.
$(VENV)/.demo-installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.test-installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@ $(VENV)/.demo-installed

demo: $(VENV)/.demo-installed
	$(BIN)/overplot demo

lint: $(VENV)/.test-installed
	$(BIN)/ruff check src tests bench examples
	$(BIN)/mypy
	$(BIN)/lint-imports

# The Debian packages the tests need (chromium, poppler-utils): installed as root, otherwise
# make stops here, before anything else, with the one apt-get line to run.
system-packages:
	@tools/system-packages.sh

test: system-packages lint
	$(BIN)/python -m pytest --durations=15

bench: $(VENV)/.test-installed
	for b in bench/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache

# The display's front end: uPlot from npm (pinned by package-lock.json), copied into the
# package so that the server and the wheel carry it (the copies are not committed).
UPLOT_VENDOR := src/overplot/server/static/vendor
UPLOT_FILES := $(UPLOT_VENDOR)/uPlot.iife.min.js $(UPLOT_VENDOR)/uPlot.min.css $(UPLOT_VENDOR)/LICENSE
.PHONY: uplot
uplot: $(UPLOT_FILES)
demo test bench: uplot

node_modules/.package-lock.json: package.json package-lock.json
	npm ci --no-audit --no-fund

$(UPLOT_VENDOR)/LICENSE: node_modules/.package-lock.json
	mkdir -p $(UPLOT_VENDOR)
	cp node_modules/uplot/LICENSE $@

$(UPLOT_VENDOR)/%: node_modules/.package-lock.json
	mkdir -p $(UPLOT_VENDOR)
	cp node_modules/uplot/dist/$* $@
