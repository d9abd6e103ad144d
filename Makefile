# Each target creates .venv and installs the project on first use (fresh machine friendly).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: install demo test bench bench-sweep atlas lint soak clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev,bench]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/shellguide reproduce --out results/reproduce --force

test: $(STAMP)
	$(PY) -m pytest -q

# Tick benchmark (not part of `make test`): table on stdout, JSON in results/. OpenBLAS's
# OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE (set on some processors here) slow a current numpy: they
# are unset together for this command only (docs/performance.md); never in tests or CI.
BENCH_ARGS ?=
bench: $(STAMP)
	env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE $(PY) -m benchmarks.tick --json results/bench_tick.json $(BENCH_ARGS)

# Sweep throughput (docs/sweeps.md): the 1,008-cell paper atlas in-process, on 1 and 2 workers.
bench-sweep: $(STAMP)
	env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE $(PY) -m benchmarks.sweep --json results/bench_sweep.json $(BENCH_ARGS)

# The paper atlas of docs/sweeps.md (about 2-3 min on 2 cores): sweep, then the figures.
atlas: $(STAMP)
	$(VENV)/bin/shellguide sweep sweeps/atlas_paper.yaml --out results/atlas_paper --force
	$(VENV)/bin/shellguide atlas results/atlas_paper --x q0.joint2 --y push_deg --out docs/figures/atlas --format png

# The full ten-minute (600,000-tick) closed-loop run; make test runs one simulated minute.
soak: $(STAMP)
	SHELLGUIDE_SOAK_TICKS=600000 $(PY) -m pytest -q tests/safety/test_safety_soak.py

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks examples
	$(VENV)/bin/ruff format --check src tests benchmarks examples
	$(VENV)/bin/mypy

clean:
	rm -rf $(VENV) results .pytest_cache .mypy_cache .ruff_cache
