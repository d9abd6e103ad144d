"""The fixed-rate loop: deadlines that do not drift, skipping when far behind, errors kept."""

from __future__ import annotations

import sys
import threading
import time

import pytest
from tests.helpers import wait_until

from shellguide.view.view_loop import FixedRateLoop


def test_ticks_follow_the_deadlines_and_restore_the_switch_interval() -> None:
    before = sys.getswitchinterval()
    calls: list[float] = []
    loop = FixedRateLoop(lambda: calls.append(time.perf_counter()), 0.002, window=500)
    loop.start()
    assert sys.getswitchinterval() <= 0.0002 + 1e-12
    assert wait_until(lambda: loop.ticks >= 150)
    loop.stop()
    assert sys.getswitchinterval() == before
    assert not loop.running
    n = len(calls)
    assert n == loop.ticks
    # Deadlines are absolute: over the run the count is the elapsed time / period, whatever
    # the sleep overshoot (a loop that slept a period after each tick would fall behind).
    elapsed = calls[-1] - calls[0]
    assert n - 1 <= elapsed / 0.002 + 1.5
    assert n - 1 >= 0.5 * elapsed / 0.002  # generous: a shared machine
    st = loop.stats()
    assert st.ticks == n and st.rate_hz > 0 and st.tick_p99_us >= st.tick_p50_us >= 0


def test_far_behind_skips_instead_of_bursting() -> None:
    slow = {"first": True}

    def tick() -> None:
        if slow["first"]:
            slow["first"] = False
            time.sleep(0.1)  # 100 periods of 1 ms lost at once

    loop = FixedRateLoop(tick, 0.001, max_lag=0.02)
    loop.start()
    assert wait_until(lambda: loop.skipped >= 50)
    loop.stop()
    assert loop.stats().skipped == loop.skipped


def test_an_exception_stops_the_loop_and_is_kept() -> None:
    def tick() -> None:
        raise RuntimeError("boom")

    loop = FixedRateLoop(tick, 0.001)
    loop.start()
    assert wait_until(lambda: not loop.running)
    assert isinstance(loop.error, RuntimeError)
    loop.stop()


def test_period_must_be_positive() -> None:
    with pytest.raises(ValueError, match="period must be > 0"):
        FixedRateLoop(lambda: None, 0.0)


def test_realtime_is_granted_or_explained() -> None:
    import os

    seen: list[int] = []
    main = threading.get_native_id()
    loop = FixedRateLoop(lambda: seen.append(os.sched_getscheduler(0)), 0.001, realtime=True)
    loop.start()
    assert wait_until(lambda: len(seen) > 0)
    sibling = os.sched_getscheduler(main)
    loop.stop()
    assert seen
    if loop.realtime_active:  # root or CAP_SYS_NICE (CI runs as root)
        assert set(seen) == {os.SCHED_FIFO}
        assert sibling == os.SCHED_FIFO  # this (main) thread too, at the lower priority
        assert os.sched_getscheduler(main) == os.SCHED_OTHER  # and back after stop()
    else:
        assert loop.realtime_error and "SCHED_FIFO" in loop.realtime_error
        assert os.SCHED_FIFO not in seen
