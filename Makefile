# make run: set up .venv (if missing), install p2a, run the main job headless on bundled data.
# make test: same environment, then the test suite.
# make docs: same environment, then the documentation site (docs/_build/html), warnings as errors.
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip

.PHONY: install run test docs lint clean

$(VENV)/.installed: pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q "torch==2.13.0"
	$(PIP) install -q -e ".[dev]"
	touch $@

install: $(VENV)/.installed

run: install
	MPLBACKEND=Agg $(PY) -m experiments.takeover

test: install
	MPLBACKEND=Agg $(PY) -m pytest

docs: install
	rm -rf docs/api docs/auto_examples
	MPLBACKEND=Agg $(PY) -m sphinx -W --keep-going -b html -q docs docs/_build/html
	@echo "docs: docs/_build/html/index.html"

lint: install
	$(VENV)/bin/ruff check p2a experiments tests

clean:
	rm -rf $(VENV) outputs multirun .pytest_cache docs/_build docs/api docs/auto_examples
