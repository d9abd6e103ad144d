"""A fixed-rate loop in a thread, with the statistics that show whether it kept its rate.

Tick ``k`` is due at ``t0 + k * period``. The thread sleeps until the deadline (no busy
wait: the machine may be shared) and runs the tick; a tick that starts late does not shift
the later deadlines, so the long-run rate is exact as long as a tick takes less than a
period on average. When the loop falls more than ``max_lag`` behind (the process was
stopped, the machine overloaded) it skips the missed deadlines and counts them, rather than
running a burst of ticks.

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
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shellguide.runtime.timing import set_fifo

__all__ = ["REALTIME_PRIORITY", "SIBLING_PRIORITY", "FixedRateLoop", "LoopStats"]

#: SCHED_FIFO priority of a real-time loop (1..99; low: above ordinary processes only).
REALTIME_PRIORITY = 10
#: SCHED_FIFO priority given to the process's other threads while a real-time loop runs.
SIBLING_PRIORITY = 5


@dataclass(frozen=True)
class LoopStats:
    """What the loop achieved over its last ``window`` ticks.

    Attributes
    ----------
    ticks
        Ticks run since start.
    rate_hz
        Ticks per second over the window (wall clock).
    lateness_p50_us, lateness_p99_us, lateness_max_us
        How late ticks started after their deadline (microseconds).
    tick_p50_us, tick_p99_us
        Duration of the tick function.
    skipped
        Deadlines skipped since start because the loop was more than ``max_lag`` behind.
    """

    ticks: int
    rate_hz: float
    lateness_p50_us: float
    lateness_p99_us: float
    lateness_max_us: float
    tick_p50_us: float
    tick_p99_us: float
    skipped: int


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
    window
        Ticks over which :meth:`stats` reports.
    realtime
        Ask for the ``SCHED_FIFO`` policy (priority ``REALTIME_PRIORITY``) for the thread.
    """

    def __init__(
        self,
        tick: Callable[[], None],
        period: float,
        *,
        max_lag: float = 0.05,
        window: int = 2000,
        name: str = "shellguide-loop",
        realtime: bool = False,
    ) -> None:
        if not period > 0:
            raise ValueError(f"period must be > 0 s, got {period!r}")
        self.tick = tick
        self.period = float(period)
        self.max_lag = float(max_lag)
        self._starts: deque[float] = deque(maxlen=window)
        self._late: deque[float] = deque(maxlen=window)
        self._dur: deque[float] = deque(maxlen=window)
        self.ticks = 0
        self.skipped = 0
        self.error: BaseException | None = None
        self.realtime = realtime
        #: Whether the thread got the real-time policy; why not, if it was asked for.
        self.realtime_active = False
        self.realtime_error: str | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._switch = sys.getswitchinterval()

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
        self._restore_siblings()
        sys.setswitchinterval(self._switch)

    @property
    def running(self) -> bool:
        """Whether the thread runs."""
        return self._thread.is_alive()

    def _become_realtime(self) -> None:
        problem = set_fifo(REALTIME_PRIORITY)  # this thread (Linux)
        if problem is not None:  # no such call, or not permitted
            self.realtime_error = f"SCHED_FIFO not available: {problem}"
            return
        self.realtime_active = True
        self._siblings = []
        me = threading.get_native_id()
        for t in threading.enumerate():
            tid = t.native_id
            if tid is None or tid == me:
                continue
            if set_fifo(SIBLING_PRIORITY, tid) is None:  # (else: a thread that just ended)
                self._siblings.append(tid)

    def _restore_siblings(self) -> None:
        for tid in getattr(self, "_siblings", []):
            set_fifo(0, tid)
        self._siblings = []

    def _run(self) -> None:
        if self.realtime:
            self._become_realtime()
        clock = time.perf_counter
        t0 = clock()
        k = 0
        try:
            while not self._stop.is_set():
                due = t0 + k * self.period
                now = clock()
                if now < due:
                    time.sleep(due - now)
                    now = clock()
                elif now - due > self.max_lag:
                    missed = int((now - due) / self.period)
                    self.skipped += missed
                    k += missed
                    due = t0 + k * self.period
                self.tick()
                end = clock()
                self._starts.append(now)
                self._late.append(now - due)
                self._dur.append(end - now)
                self.ticks += 1
                k += 1
        except BaseException as exc:  # surfaced by stats() callers; the thread ends
            self.error = exc

    def stats(self) -> LoopStats:
        """Statistics over the last window of ticks."""
        starts = np.array(self._starts)
        late = 1e6 * np.array(self._late)
        dur = 1e6 * np.array(self._dur)
        if starts.size < 2:
            return LoopStats(self.ticks, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, self.skipped)
        span = float(starts[-1] - starts[0])
        rate = (starts.size - 1) / span if span > 0 else 0.0
        return LoopStats(
            self.ticks,
            rate,
            float(np.percentile(late, 50)),
            float(np.percentile(late, 99)),
            float(late.max()),
            float(np.percentile(dur, 50)),
            float(np.percentile(dur, 99)),
            self.skipped,
        )
