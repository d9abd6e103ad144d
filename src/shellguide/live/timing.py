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
import sys
import time

__all__ = ["reduce_timer_slack", "wait_until"]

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


def wait_until(deadline: float, spin: float) -> None:
    """Return at ``deadline`` (``time.perf_counter`` seconds) or just after it.

    Sleeps until ``spin`` seconds before it, then busy-waits.
    """
    clock = time.perf_counter
    remaining = deadline - clock()
    if remaining > spin:
        time.sleep(remaining - spin)
    while clock() < deadline:
        pass
