"""The shell readings the live loop hands to the controller: stale and future ones removed.

A reading's age on the loop's clock is the state's age plus how much older than the state the
reading was (both stamps on the sender's clock). A reading older than ``reading_timeout`` is
*stale*; one stamped ahead of its state by more than
:data:`~shellguide.live.udp.FUTURE_TOLERANCE` (1 ms; another clock, a stamp of int64 max) is
*future* (the UDP driver marks it with an age of ``-inf``; any driver's reading stamped more
than the tolerance after its state is one). Neither makes a demand, and each is
counted as a flag (``reading_stale``, ``reading_future``); a non-finite reading is passed on
(the controller ignores that shell and flags it).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from shellguide.live.conditioning import LowPass
from shellguide.live.driver import DriverState
from shellguide.live.udp import FUTURE_TOLERANCE

__all__ = ["usable_readings"]


def usable_readings(
    now: float,
    last: DriverState,
    timeout: float,
    filters: dict[str, LowPass] | None,
    out: dict[str, tuple[float, ...] | None],
    flag: Callable[[str, str], None],
) -> int:
    """Fill ``out`` with the (filtered) readings of ``last``, ``None`` (no demand) for a
    stale or future one; the number of shells with a fresh, finite reading.

    Parameters
    ----------
    now
        The loop's clock (s).
    last
        The newest state.
    timeout
        ``reading_timeout`` (s).
    filters
        The reading low-pass filters by shell (``None``: no filtering).
    out
        Filled by shell name.
    flag
        Called as ``flag(kind, first_line)`` for a stale or future reading.
    """
    since = now - last.received
    usable = 0
    for name, value in last.readings.items():
        reading: tuple[float, ...] | None = value
        ahead = last.reading_age[name]  # < 0: stamped after its state
        age = since + ahead
        if reading is None or not (ahead >= -FUTURE_TOLERANCE and age <= timeout):  # nan: stale
            if ahead < -FUTURE_TOLERANCE:
                flag("reading_future", f"shell {name}'s reading is stamped ahead of its state")
            elif reading is not None:
                flag("reading_stale", f"shell {name}'s reading is older than {timeout:g} s")
            out[name] = None
            if filters is not None:
                filters[name].reset()
            continue
        finite = all(map(math.isfinite, reading))
        usable += finite
        if filters is not None:
            if finite:
                reading = tuple(filters[name].update(np.asarray(reading)).tolist())
            else:
                filters[name].reset()
        out[name] = reading
    return usable
