"""The kinematic runner's memory grows with the ticks it ran, not with the scenario's length
(issue 9, item 8: ``duration: 1e5`` used to allocate its whole history before the first tick)."""

from __future__ import annotations

import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from tests.helpers import scenario_dict

from shellguide.scenarios.scenario import Scenario, load_scenario
from shellguide.sim.history import INITIAL_TICKS
from shellguide.sim.runner import run_method

STOP_AT = 300  # ticks run before the progress callback stops the run


class _StopError(Exception):
    pass


def _stop(k: int) -> None:
    if k >= STOP_AT:
        raise _StopError


def peak_bytes_of_a_stopped_run(run: Callable[[], object]) -> int:
    """Peak traced memory (Python and NumPy buffers) of ``run``, stopped by :func:`_stop`."""
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        with pytest.raises(_StopError):
            run()
        return tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()


def _scenario(write: Callable[..., Path], duration: float) -> Scenario:
    data = scenario_dict(duration=duration)
    data["methods"] = [{"name": "dls", "controller": {"solver": "dls"}}]
    return load_scenario(write(data))


def test_memory_of_a_stopped_run_does_not_scale_with_the_scenario_length(
    write_scenario: Callable[..., Path],
) -> None:
    short = _scenario(write_scenario, 2 * INITIAL_TICKS * 1e-3)  # 2,048 ticks
    long = _scenario(write_scenario, 900.0)  # 900,000 ticks (under MAX_TICKS)
    assert long.n_ticks == 900_000
    peaks = {
        name: peak_bytes_of_a_stopped_run(lambda sc=sc: run_method(sc, "dls", progress=_stop))
        for name, sc in (("short", short), ("long", long))
    }
    # Pre-allocated, the long run's history alone was 900,000 x ~35 columns x 8 B (~250 MB)
    # and its per-tick string lists 2 x 7 MB; grown, both runs hold INITIAL_TICKS rows.
    assert peaks["long"] - peaks["short"] < 1 << 20, peaks
    assert peaks["long"] < 20 << 20, peaks


def test_a_finished_run_has_one_row_per_tick(write_scenario: Callable[..., Path]) -> None:
    sc = _scenario(write_scenario, (INITIAL_TICKS + 5) * 1e-3)  # past the first growth
    r = run_method(sc, "dls")
    n = sc.n_ticks
    assert n == INITIAL_TICKS + 5
    np.testing.assert_array_equal(r.t, 1e-3 * np.arange(1, n + 1, dtype=np.float64))
    assert r.q.shape == (n, 5) and r.qdot.shape == (n, 5) and r.psi.shape == (n,)
    assert len(r.solver) == n and len(r.active_limits) == n
    assert all(v.shape == (n, 3) for v in r.hand_move_by_shell.values())
    assert all(v.shape == (n, 3) for v in r.readings.values())
    assert r.q.flags.c_contiguous and r.clamps["link3"].dtype == np.int64
    # the recorded configurations are the ones the loop integrated: q[k+1] follows q[k]
    assert np.all(np.isfinite(r.q)) and np.any(r.q[-1] != r.q[0])
