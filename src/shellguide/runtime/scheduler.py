"""The one fixed-rate scheduler: deadlines that do not drift, skipped ticks counted.

Tick ``k`` is due at ``t0 + k * period``. :meth:`Schedule.wait` waits for the next deadline
(a sleep, then ``spin`` seconds of busy-wait: :func:`~shellguide.runtime.timing.wait_until`); a
tick that starts late does not shift the later deadlines, so the long-run rate is exact as long
as a tick takes less than a period on average. When the loop is ``max_lag`` or more behind (the
process was stopped, the machine overloaded) it skips the missed deadlines and counts them in
its :class:`~shellguide.runtime.stats.TickStats`, rather than running a burst of ticks.

The live loop (``shellguide live``) drives a :class:`Schedule` itself, inline (it busy-waits
the last ``spin`` seconds polling its driver, and skips when a whole period behind);
:class:`FixedRateLoop` runs one in a daemon thread for ``view --live``'s controller (sleep
only: the machine may be shared; skips when 50 ms behind).

With ``realtime=True`` the loop's thread asks Linux for the ``SCHED_FIFO`` real-time policy
(what a robot's control loop uses; needs root or ``CAP_SYS_NICE``): it then preempts ordinary
processes when its deadline comes. The process's other threads (the web server's, the page
updater) get the policy too, at a lower priority: the loop needs the interpreter lock they may
hold, and an ordinary-priority holder waiting behind other processes for a CPU would delay it
(priority inversion). Without the permission it runs as before and says why.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable

from shellguide.runtime.stats import TickStats
from shellguide.runtime.timing import RealtimeThreads, wait_until

__all__ = ["FixedRateLoop", "Schedule"]


class Schedule:
    """The deadlines of a fixed-rate loop and the statistics of its ticks.

    Parameters
    ----------
    period
        Seconds between deadlines (> 0).
    max_lag
        How far behind (s) the loop may fall before :meth:`wait` skips deadlines.
    spin
        Seconds of busy-wait before each deadline (0: sleep only).
    """

    def __init__(self, period: float, *, max_lag: float, spin: float = 0.0) -> None:
        if not period > 0:
            raise ValueError(f"period must be > 0 s, got {period!r}")
        self.period = float(period)
        self.max_lag = float(max_lag)
        self.spin = float(spin)
        self.stats = TickStats()
        self.t0 = time.perf_counter()
        self.k = 0

    def start(self) -> float:
        """Tick 0 is due now; returns that time (``time.perf_counter`` seconds)."""
        self.t0 = time.perf_counter()
        self.k = 0
        return self.t0

    @property
    def due(self) -> float:
        """When the next tick is due."""
        return self.t0 + self.k * self.period

    def wait(self, during: Callable[[float], None] | None = None) -> float:
        """Skip the deadlines missed by ``max_lag`` or more, wait for the next one (calling
        ``during(now)`` in the busy-wait) and return it: the tick's scheduled start."""
        behind = time.perf_counter() - self.due
        if behind >= self.max_lag and behind >= self.period:
            skip = int(behind // self.period)
            self.k += skip
            self.stats.skipped += skip
        due = self.due
        wait_until(due, self.spin, during)
        return due

    def done(self, due: float, start: float, end: float, deadline: float | None = None) -> None:
        """Record the tick scheduled at ``due`` that started at ``start`` and ended at ``end``
        (a miss if it ended more than ``deadline`` s after ``due``) and move to the next."""
        missed = deadline is not None and end - due > deadline
        self.stats.record(start - due, end - start, missed, start)
        self.k += 1


class FixedRateLoop:
    """Call ``tick()`` every ``period`` seconds in a daemon thread until :meth:`stop`.

    Parameters
    ----------
    tick
        The work of one period (e.g. one controller step and integration).
    period
        Seconds between deadlines (> 0).
    max_lag
        How far behind the loop may fall before it skips deadlines (s).
    realtime
        Ask for the ``SCHED_FIFO`` policy for the thread
        (:class:`~shellguide.runtime.timing.RealtimeThreads`).
    """

    def __init__(
        self,
        tick: Callable[[], None],
        period: float,
        *,
        max_lag: float = 0.05,
        name: str = "shellguide-loop",
        realtime: bool = False,
    ) -> None:
        self.tick = tick
        self.schedule = Schedule(period, max_lag=max_lag)
        self.period = self.schedule.period
        self.error: BaseException | None = None
        self.realtime = realtime
        self._realtime = RealtimeThreads()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._switch = sys.getswitchinterval()

    @property
    def ticks(self) -> int:
        """Ticks run since start."""
        return self.schedule.stats.ticks

    @property
    def skipped(self) -> int:
        """Deadlines skipped since start."""
        return self.schedule.stats.skipped

    @property
    def realtime_active(self) -> bool:
        """Whether the thread got the real-time policy."""
        return self._realtime.active

    @property
    def realtime_error(self) -> str | None:
        """Why the thread did not get the real-time policy, if it was asked for."""
        return self._realtime.error

    def start(self) -> None:
        """Start the thread. Python's GIL switch interval is lowered to a tenth of the period
        while it runs, so that the page and web-socket threads cannot hold it for 5 ms."""
        sys.setswitchinterval(min(self._switch, self.period / 10.0))
        self._thread.start()

    def stop(self) -> None:
        """Stop the thread (waits for the current tick) and restore the switch interval."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        self._realtime.restore_siblings()
        sys.setswitchinterval(self._switch)

    @property
    def running(self) -> bool:
        """Whether the thread runs."""
        return self._thread.is_alive()

    def stats(self) -> TickStats:
        """The statistics of the ticks run so far."""
        return self.schedule.stats

    def _run(self) -> None:
        if self.realtime:
            self._realtime.acquire()
        schedule, clock = self.schedule, time.perf_counter
        schedule.start()
        try:
            while not self._stop.is_set():
                due = schedule.wait()
                start = clock()
                self.tick()
                schedule.done(due, start, clock())
        except BaseException as exc:  # surfaced by stats() callers; the thread ends
            self.error = exc
