# Each target creates .venv and installs on first use what that target needs (fresh machine
# friendly): `make demo` the package alone, `make test` the package and its test extra
# (physics and view included: the suite covers them), `make physics` the physics extra
# (MuJoCo), `make install`/`lint`/`bench` everything (dev, bench and view extras). Measured
# times: README.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
DEMO_STAMP := $(VENV)/.installed-demo
TEST_STAMP := $(VENV)/.installed-test
PHYSICS_STAMP := $(VENV)/.installed-physics
DEV_STAMP := $(VENV)/.installed-dev

.PHONY: install demo goldens test test-long test-browser browser bench bench-view bench-live bench-sweep atlas lint soak clean physics physics-bench physics-figure

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(DEMO_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e .
	touch $@

$(TEST_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e ".[test]"
	touch $@ $(PHYSICS_STAMP) $(DEMO_STAMP)

$(PHYSICS_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e ".[physics]"
	touch $@ $(DEMO_STAMP)

$(DEV_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e ".[dev,bench,view]"
	touch $@ $(TEST_STAMP) $(PHYSICS_STAMP) $(DEMO_STAMP)

install: $(DEV_STAMP)

# Regenerate tests/data/reproduce_golden.json after a change that alters reproduce's outputs
# on purpose (tests/test_reproduce_golden.py pins them).
goldens: $(TEST_STAMP)
	$(PY) tests/test_reproduce_golden.py --write

demo: $(DEMO_STAMP)
	$(VENV)/bin/shellguide reproduce --out results/reproduce --force

test: $(TEST_STAMP) browser
	$(PY) -m pytest -q

# Debian's chromium for the browser test (tests/view/test_browser.py, docs/view.md): installed
# when missing, as root with apt-get (CI); elsewhere a notice, and the test says it is skipped.
browser:
	@command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "make: installing Debian's chromium for the browser test"; \
	    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; } \
	      || echo "make: apt-get install chromium failed: the browser test will be skipped"; \
	  else \
	    echo "make: no chromium, and no root apt-get to install it: the browser test will be skipped"; \
	  fi; }

test-browser: $(TEST_STAMP) browser
	$(PY) -m pytest -q tests/view/test_browser.py

# Tick benchmark (not part of `make test`): table on stdout, JSON in results/. OpenBLAS's
# OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE (set on some processors here) slow a current numpy: they
# are unset together for this command only (docs/performance.md); never in tests or CI.
BENCH_ARGS ?=
bench: $(DEV_STAMP)
	env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE $(PY) -m benchmarks.tick --json results/bench_tick.json $(BENCH_ARGS)

# Sweep throughput (docs/sweeps.md): the 1,008-cell paper atlas in-process, on 1 and 2 workers.
bench-sweep: $(DEV_STAMP)
	env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE $(PY) -m benchmarks.sweep --json results/bench_sweep.json $(BENCH_ARGS)

# The paper atlas of docs/sweeps.md (about 2-3 min on 2 cores): sweep, then the figures.
atlas: $(TEST_STAMP)
	$(VENV)/bin/shellguide sweep sweeps/atlas_paper.yaml --out results/atlas_paper --force
	$(VENV)/bin/shellguide atlas results/atlas_paper --x q0.joint2 --y push_deg --out docs/figures/atlas --format png

# The live loop's target: 1 kHz for 10 s against sim-robot on loopback (docs/live.md).
bench-live: $(DEV_STAMP)
	env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE $(PY) -m benchmarks.live_loopback --json results/bench_live.json $(BENCH_ARGS)

# First frame of a replay and live-mode rates, measured in headless chromium (docs/view.md).
bench-view: $(DEV_STAMP) browser
	$(PY) -m benchmarks.view --json results/bench_view.json $(BENCH_ARGS)

# Every property test at its long-run example count and a one-minute soak (make test runs
# shorter counts and a 20 s soak; docs/safety.md). SHELLGUIDE_HYPOTHESIS=explore: random
# examples with hypothesis's database instead of the fixed CI ones.
test-long: $(TEST_STAMP)
	SHELLGUIDE_LONG=1 SHELLGUIDE_SOAK_TICKS=60000 $(PY) -m pytest -q tests/safety tests/geometry

# The person, the springs and the robot in MuJoCo (docs/physics.md): Table 3 x 6 methods.
physics: $(PHYSICS_STAMP)
	$(VENV)/bin/shellguide reproduce --physics --out results/physics --force

physics-bench: $(DEV_STAMP)
	$(PY) -m benchmarks.physics --json results/bench_physics.json

# Offscreen rendering needs an OpenGL back-end: EGL from Debian (installed by name if missing).
EGL_PACKAGES := libegl1 libegl-mesa0 libgl1-mesa-dri
physics-figure: $(PHYSICS_STAMP)
	@ldconfig -p | grep -q 'libEGL_mesa.so' || (apt-get update && apt-get install -y $(EGL_PACKAGES))
	MUJOCO_GL=egl $(VENV)/bin/shellguide run scenarios/paper_trajectory1.yaml --physics --method qp \
		--render 4 --out results/physics-figure --force
	cp results/physics-figure/paper_trajectory1/frames_qp.png docs/figures/physics_trajectory1_frames.png
	cp results/physics-figure/paper_trajectory1/force_qp.png docs/figures/physics_trajectory1_force_qp.png

# The full ten-minute (600,000-tick) closed-loop run; make test runs 20 simulated seconds.
soak: $(TEST_STAMP)
	SHELLGUIDE_SOAK_TICKS=600000 $(PY) -m pytest -q tests/safety/test_safety_soak.py

lint: $(DEV_STAMP)
	$(VENV)/bin/ruff check src tests benchmarks examples
	$(VENV)/bin/ruff format --check src tests benchmarks examples
	$(VENV)/bin/mypy

clean:
	rm -rf $(VENV) results .pytest_cache .mypy_cache .ruff_cache
