"""The growable per-tick history of the runners (issue 9, item 8: stream, do not pre-allocate)."""

from __future__ import annotations

import numpy as np
import pytest

from shellguide.sim.history import History


def test_rows_survive_growth_and_capacity_doubles_up_to_the_limit() -> None:
    h = History(limit=100, initial=4)
    cols = h.column("q", (2,))
    per = h.group({"a": (3,), "b": ()}, dtype=np.int64, fill=0)
    capacities = []
    for k in range(100):
        h.reserve(k)
        capacities.append(h.capacity)
        cols["q"][k] = (k, -k)
        per["a"][k] = (k, 2 * k, 3 * k)
        per["b"][k] += k  # a zero-filled series accumulates
    assert sorted(set(capacities)) == [4, 8, 16, 32, 64, 100]
    h.trim(100)
    assert cols["q"].shape == (100, 2) and cols["q"].dtype == np.float64
    np.testing.assert_array_equal(cols["q"][:, 0], np.arange(100))
    np.testing.assert_array_equal(per["a"], np.arange(100)[:, None] * [1, 2, 3])
    np.testing.assert_array_equal(per["b"], np.arange(100))
    assert per["a"].dtype == np.int64 and per["a"].flags.c_contiguous
    assert cols["q"].base is None  # a run that reached its limit keeps the buffers themselves


def test_few_ticks_allocate_only_a_few_rows() -> None:
    h = History(limit=10**9, initial=16)
    cols = h.column("x", (5,))
    for k in range(20):
        h.reserve(k)
        cols["x"][k] = k
    assert h.capacity == 32
    h.trim(20)
    assert cols["x"].shape == (20, 5) and cols["x"].flags.c_contiguous
    np.testing.assert_array_equal(cols["x"][:, 4], np.arange(20))


def test_only_growth_ticks_allocate() -> None:
    h = History(limit=10_000, initial=8)
    cols = h.column("x")
    buffers = set()
    for k in range(10_000):
        h.reserve(k)
        buffers.add(id(cols["x"]))
        cols["x"][k] = k
    assert h.capacity == 10_000
    assert len(buffers) <= 12  # 8 -> 16 -> ... -> 8192 -> 10000: 12 buffers, not 10,000


def test_zero_fill_and_bool_series() -> None:
    h = History(limit=50, initial=2)
    cols = h.column("flag", dtype=bool, fill=0)
    h.column("acc", fill=0)
    h.column("nan", fill=float("nan"))
    for k in range(7):
        h.reserve(k)
        cols["flag"][k] = k % 2 == 1
    assert h.capacity == 8
    h.trim(7)
    assert cols["flag"].dtype == np.bool_
    np.testing.assert_array_equal(cols["flag"], [False, True] * 3 + [False])
    np.testing.assert_array_equal(cols["acc"], np.zeros(7))
    assert np.isnan(cols["nan"]).all()


def test_trim_is_a_view_of_the_first_rows() -> None:
    h = History(limit=10, initial=8)
    cols = h.column("x")
    for k in range(3):
        h.reserve(k)
        cols["x"][k] = k
    h.trim(3)
    np.testing.assert_array_equal(cols["x"], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="cannot trim to 9 rows"):
        h.trim(9)


def test_bad_arguments_are_named() -> None:
    with pytest.raises(ValueError, match="limit must be >= 0"):
        History(limit=-1)
    with pytest.raises(ValueError, match="initial must be >= 1"):
        History(limit=5, initial=0)
    h = History(limit=3, initial=2)
    h.column("x")
    with pytest.raises(ValueError, match="'x' is already a series"):
        h.column("x")
    with pytest.raises(IndexError, match="row 3 is past the limit of 3 rows"):
        h.reserve(3)


def test_an_empty_history() -> None:
    h = History(limit=0)
    cols = h.column("x", (4,))
    h.trim(0)
    assert cols["x"].shape == (0, 4)


def test_a_history_larger_than_the_machine_is_refused_up_front() -> None:
    h = History(limit=10**13)
    h.column("q", (5,))
    assert h.row_bytes() == 40
    with pytest.raises(MemoryError, match=r"history of 10000000000000 ticks needs 4e\+05 GB"):
        h.check_fits()
    small = History(limit=1000)
    small.column("q", (5,))
    small.check_fits(extra_row_bytes=16)  # 56 kB: fits
