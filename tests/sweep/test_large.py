"""Sweeps too large to list (issue 21 item 9): a 10^12-pose random axis and a 10^12-cell sweep
are decoded cell by cell, a 10^6-value axis is validated at a bounded number of values with
status lines; before, the to-do list alone took 7.4 GB and a 10^6-value axis ~14 min."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from tests.sweep.helpers import write_sweep

from shellguide.core.errors import ConfigError
from shellguide.sweep import spec as spec_module
from shellguide.sweep import store
from shellguide.sweep.axes import MAX_CHECKED, PathAxis, values_to_check
from shellguide.sweep.spec import load_sweep
from shellguide.sweep.todo import Todo
from shellguide.sweep.values import LAZY_ABOVE, Grid, expand_values

TERA = 10**12


def test_random_poses_are_drawn_lazily_and_as_before(tmp_path: Path) -> None:
    small = load_sweep(write_sweep(tmp_path, {"pose": {"random": 50, "seed": 3}}))
    axis = small.axes[0]
    lo, hi = np.array(axis.lower), np.array(axis.upper)
    # the rows of one draw of all the poses (the definition before issue 21)
    rows = np.random.default_rng(3).uniform(lo, hi, size=(50, len(lo)))
    assert [small.params(k * len(small.axes[1]))["q0.joint2"] for k in range(50)] == list(
        rows[:, 1]
    )
    big = load_sweep(write_sweep(tmp_path, {"pose": {"random": TERA, "seed": 3}}))
    assert big.n_cells == TERA * len(big.axes[1])
    last = big.cell(big.n_cells - 1)
    assert last.params["pose"] == TERA - 1
    assert all(lo[j] <= q < hi[j] for j, q in enumerate(last.mapping["initial_q"]))


def test_large_ranges_are_lazy_and_equal_numpy() -> None:
    for kind, n in (("linear", 12), ("log", 9), ("linear", LAZY_ABOVE + 7)):
        spec = {kind: [0.5, 2.0], "n": n}
        values = expand_values(spec)
        ref = (
            np.linspace(0.5, 2.0, n)
            if kind == "linear"
            else np.logspace(math.log10(0.5), math.log10(2.0), n)
        )
        assert isinstance(values, Grid) == (n > LAZY_ABOVE)
        assert [values[i] for i in range(n)] == list(ref)
    huge = expand_values({"linear": [0, 1], "n": TERA, "endpoint": False})
    assert len(huge) == TERA and huge[TERA - 1] == np.float64(TERA - 1) * (1 / TERA)


def test_todo_of_a_huge_sweep_is_lazy() -> None:
    todo = Todo.of(TERA, [0, 2, 3, 7, TERA + 5])
    assert len(todo) == TERA - 4
    chunks = todo.chunks(3)
    assert [next(chunks) for _ in range(3)] == [[1], [4, 5, 6], [8, 9, 10]]
    assert 1 in todo and 2 not in todo and TERA - 1 in todo and TERA not in todo


def test_a_million_value_axis_is_validated_at_a_bounded_number_of_values(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls = []
    real = spec_module.scenario_from_mapping

    def counting(*args, **kwargs):  # type: ignore[no-untyped-def]
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(spec_module, "scenario_from_mapping", counting)
    monkeypatch.setattr(spec_module, "PROGRESS_S", 0.0)  # a status line per value
    lines: list[str] = []
    path = write_sweep(tmp_path, {"controller.damping": {"linear": [0, 1], "n": 10**6}})
    plan = load_sweep(path, progress=lines.append)
    assert plan.n_cells == 10**6 * len(plan.method_axis)
    assert len(calls) <= MAX_CHECKED + 10  # the axis' checks, and the file's own few
    assert lines and "values checked" in lines[-1] and "axes.controller.damping" in lines[-1]
    # a bad end of a large range is still found before any work
    bad = write_sweep(tmp_path, {"controller.damping": {"linear": [1, -1], "n": 10**6}})
    with pytest.raises(ConfigError, match=r"axes\.controller\.damping: value -0\.00"):
        load_sweep(bad)


def test_a_long_list_is_checked_at_its_extremes() -> None:
    values = [0.1] * 5000
    values[1234], values[4321] = -7.0, 9.0
    picks = values_to_check(PathAxis("controller.damping", values))
    assert {1234, 4321, 0, 4999} <= set(picks) and len(picks) <= MAX_CHECKED + 2


def test_a_sweep_of_a_trillion_cells_starts_in_bounded_memory(tmp_path: Path) -> None:
    """Runs its first cells, writes them, and stops on SIGTERM with exit 130."""
    sweep = write_sweep(tmp_path, {"pose": {"random": TERA}, "method": ["dls"]})
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "shellguide.cli", "sweep", str(sweep), "--out", str(out),
           "--workers", "0", "--flush-seconds", "0.2", "--no-progress"]  # fmt: skip
    run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 180
        while not list((out / "parts").glob("results-*")) and run.poll() is None:
            assert time.monotonic() < deadline, "no part written"
            time.sleep(0.05)
        status = Path(f"/proc/{run.pid}/status").read_text()
        rss_kb = int(next(x for x in status.splitlines() if x.startswith("VmRSS")).split()[1])
        assert rss_kb < 1_000_000, f"{rss_kb} kB resident"
        run.send_signal(signal.SIGTERM)
        _, err = run.communicate(timeout=120)
    finally:
        run.kill()
    assert run.returncode == 130, err
    assert f"of {TERA} cells saved" in err
    assert len(store.done_cells(out)) >= 1
