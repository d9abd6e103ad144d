# Each target creates .venv and installs the project on first use (fresh machine friendly).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: install demo test bench lint soak clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev,bench]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(PY) examples/one_step.py

test: $(STAMP)
	$(PY) -m pytest -q

# The full ten-minute (600,000-tick) closed-loop run; make test runs one simulated minute.
soak: $(STAMP)
	SHELLGUIDE_SOAK_TICKS=600000 $(PY) -m pytest -q tests/safety/test_safety_soak.py

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/mypy

clean:
	rm -rf $(VENV) results .pytest_cache .mypy_cache .ruff_cache
