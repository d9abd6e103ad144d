"""Waiting for the next tick (a sleep, then a short busy-wait), the timer slack, real time.

Linux wakes a sleeping thread up to its *timer slack* late (50 µs by default);
:func:`reduce_timer_slack` sets it to 1 ns for this process (``prctl(PR_SET_TIMERSLACK)``).
The busy-wait (``spin`` seconds before each deadline) absorbs the rest of the wake-up latency
at the price of that much CPU time per tick. None of this makes the loop real time
(docs/live.md, "What it does not promise").

Real-time priority has one helper, :func:`set_fifo` (SCHED_FIFO for a thread): the live loop
uses it through :func:`set_scheduling` (its ``--fifo-priority`` and ``--cpus``), the
``view --live`` controller thread through :class:`RealtimeThreads` (itself and, lower, its
process's other threads).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import threading
import time
from collections.abc import Callable

__all__ = [
    "REALTIME_PRIORITY",
    "SIBLING_PRIORITY",
    "RealtimeThreads",
    "reduce_timer_slack",
    "set_fifo",
    "set_scheduling",
    "wait_until",
]

_PR_SET_TIMERSLACK = 29

#: SCHED_FIFO priority of a real-time loop thread (1..99; low: above ordinary processes only).
REALTIME_PRIORITY = 10
#: SCHED_FIFO priority given to the process's other threads while a real-time loop runs.
SIBLING_PRIORITY = 5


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


class RealtimeThreads:
    """SCHED_FIFO for the calling thread (``REALTIME_PRIORITY``) and, at ``SIBLING_PRIORITY``,
    for the process's other threads, whose interpreter lock it needs (no priority inversion);
    :meth:`restore_siblings` puts those back under SCHED_OTHER."""

    def __init__(self) -> None:
        self.active = False
        self.error: str | None = None
        self._siblings: list[int] = []

    def acquire(self) -> None:
        """Call from the loop's thread; ``active``, or ``error`` says why not."""
        problem = set_fifo(REALTIME_PRIORITY)  # this thread (Linux)
        if problem is not None:  # no such call, or not permitted
            self.error = f"SCHED_FIFO not available: {problem}"
            return
        self.active = True
        me = threading.get_native_id()
        for t in threading.enumerate():
            tid = t.native_id
            if tid is None or tid == me:
                continue
            if set_fifo(SIBLING_PRIORITY, tid) is None:  # (else: a thread that just ended)
                self._siblings.append(tid)

    def restore_siblings(self) -> None:
        """The other threads back under SCHED_OTHER (the loop's own ends with it)."""
        for tid in self._siblings:
            set_fifo(0, tid)
        self._siblings = []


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
