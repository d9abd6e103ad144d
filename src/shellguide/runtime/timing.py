"""Waiting for the next tick: a sleep, then a short busy-wait; the process's timer slack.

Linux wakes a sleeping thread up to its *timer slack* late (50 µs by default);
:func:`reduce_timer_slack` sets it to 1 ns for this process (``prctl(PR_SET_TIMERSLACK)``).
The busy-wait (``spin`` seconds before each deadline) absorbs the rest of the wake-up latency
at the price of that much CPU time per tick. None of this makes the loop real time
(docs/live.md, "What it does not promise").
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import time
from collections.abc import Callable

__all__ = ["reduce_timer_slack", "set_fifo", "set_scheduling", "wait_until"]

_PR_SET_TIMERSLACK = 29


def reduce_timer_slack() -> bool:
    """Set this process's timer slack to 1 ns (Linux only); whether it worked."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return int(libc.prctl(_PR_SET_TIMERSLACK, 1, 0, 0, 0)) == 0
    except (OSError, AttributeError):
        return False


def set_fifo(priority: int, tid: int = 0) -> str | None:
    """Put thread ``tid`` (0: the calling one) under SCHED_FIFO at ``priority`` (1-99;
    ``priority`` 0: back to SCHED_OTHER); ``None``, or why it could not (no permission: root
    or CAP_SYS_NICE; not Linux)."""
    try:
        policy = os.SCHED_FIFO if priority > 0 else os.SCHED_OTHER
        os.sched_setscheduler(tid, policy, os.sched_param(priority))
    except (OSError, AttributeError) as exc:
        return f"cannot use SCHED_FIFO priority {priority}: {exc}"
    return None


def set_scheduling(fifo_priority: int | None, cpus: list[int] | None) -> list[str]:
    """Apply the optional SCHED_FIFO priority and CPU affinity; one line per problem.

    A failure (no permission, no such CPU, not Linux) is reported, not raised: the loop then
    runs at normal priority, and the summary says so.
    """
    problems: list[str] = []
    if cpus is not None:
        try:
            os.sched_setaffinity(0, cpus)
        except (OSError, ValueError, AttributeError) as exc:
            problems.append(f"cannot pin to CPUs {cpus}: {exc}")
    if fifo_priority is not None:
        problem = set_fifo(fifo_priority)
        if problem is not None:
            problems.append(problem)
    return problems


def wait_until(deadline: float, spin: float, during: Callable[[float], None] | None = None) -> None:
    """Return at ``deadline`` (``time.perf_counter`` seconds) or just after it.

    Sleeps until ``spin`` seconds before it, then busy-waits, calling ``during(now)`` (if
    given) in the busy-wait while at least 50 µs remain.
    """
    clock = time.perf_counter
    remaining = deadline - clock()
    if remaining > spin:
        time.sleep(remaining - spin)
    if during is not None:
        last = deadline - 50e-6
        now = clock()
        while now < last:
            during(now)
            now = clock()
    while clock() < deadline:
        pass
