"""The one scheduler: deadlines that do not drift, skipping when far behind, errors kept."""

from __future__ import annotations

import sys
import threading
import time

import pytest
from tests.helpers import wait_until

from shellguide.runtime.scheduler import FixedRateLoop, Schedule


def test_ticks_follow_the_deadlines_and_restore_the_switch_interval() -> None:
    before = sys.getswitchinterval()
    calls: list[float] = []
    loop = FixedRateLoop(lambda: calls.append(time.perf_counter()), 0.002)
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
    assert st.ticks == n and st.rate_hz() > 0
    assert st.compute.percentile(99) >= st.compute.percentile(50) >= 0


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


def test_schedule_skips_whole_periods_missed_and_counts_them() -> None:
    schedule = Schedule(0.001, max_lag=0.001)
    t0 = schedule.start()
    assert schedule.wait() == t0  # tick 0 is due at once
    time.sleep(0.01)  # ten periods late
    schedule.done(t0, t0, time.perf_counter(), deadline=0.0005)
    due = schedule.wait()
    assert schedule.stats.skipped >= 9 and due == t0 + schedule.k * 0.001
    assert schedule.stats.deadline_misses == 1 and schedule.stats.ticks == 1


def test_schedule_within_its_lag_runs_every_deadline() -> None:
    schedule = Schedule(0.001, max_lag=0.05)
    t0 = schedule.start()
    for k in range(5):
        due = schedule.wait()
        assert due == t0 + k * 0.001
        schedule.done(due, time.perf_counter(), time.perf_counter())
    assert schedule.stats.skipped == 0 and schedule.stats.ticks == 5
