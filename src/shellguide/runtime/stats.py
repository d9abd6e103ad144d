"""Timing statistics of a fixed-rate loop in constant memory: 1-µs histograms, exact maxima.

A run of any length is summarised by p50/p99/max of the tick's lateness (wake-up after its
scheduled start: the period jitter) and of its compute time (wake-up to the end of its work,
for the live loop the command sent), by counts of deadline misses and skipped ticks, and by
the rate achieved. The live loop (``shellguide live``) and the ``view --live`` controller thread
both keep theirs in a :class:`TickStats` (the live loop's adds its braking counters).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Histogram", "TickStats"]

#: Histogram resolution (s) and range; longer values land in the last bin (maxima stay exact).
RESOLUTION = 1e-6
BINS = 100_000


class Histogram:
    """Durations in 1-µs bins up to 100 ms (beyond: last bin), with the exact maximum."""

    def __init__(self) -> None:
        self.counts: NDArray[np.int64] = np.zeros(BINS, dtype=np.int64)
        self.n = 0
        self.max = 0.0
        self.sum = 0.0

    def add(self, seconds: float) -> None:
        """Record one duration (negative values count as zero)."""
        if seconds < 0.0:
            seconds = 0.0
        i = int(seconds * 1e6)
        self.counts[i if i < BINS else BINS - 1] += 1
        self.n += 1
        self.sum += seconds
        if seconds > self.max:
            self.max = seconds

    def percentile(self, p: float) -> float:
        """The ``p``-th percentile (s), to within one bin (upper edge); nan when empty."""
        if self.n == 0:
            return math.nan
        rank = math.ceil(p / 100.0 * self.n)
        i = int(np.searchsorted(np.cumsum(self.counts), max(rank, 1)))
        if i >= BINS - 1:  # the overflow bin: only the maximum is known exactly
            return self.max
        return min((i + 1) * RESOLUTION, self.max)

    def summary(self) -> dict[str, float | None]:
        """p50/p99/max/mean in microseconds (``None`` when empty)."""
        if self.n == 0:
            return {"p50_us": None, "p99_us": None, "max_us": None, "mean_us": None}
        return {
            "p50_us": self.percentile(50) * 1e6,
            "p99_us": self.percentile(99) * 1e6,
            "max_us": self.max * 1e6,
            "mean_us": self.sum / self.n * 1e6,
        }


class TickStats:
    """What a fixed-rate loop measures of itself (:class:`~shellguide.runtime.scheduler.Schedule`
    counts the skipped ticks)."""

    def __init__(self) -> None:
        self.lateness = Histogram()
        self.compute = Histogram()
        self.ticks = 0
        self.deadline_misses = 0
        self.skipped = 0
        self.first_start = math.nan
        self.last_start = math.nan

    def record(self, lateness: float, compute: float, missed: bool, start: float) -> None:
        """One tick started at ``start`` (s): how late it woke, how long its work took,
        whether it missed its deadline."""
        self.ticks += 1
        self.lateness.add(lateness)
        self.compute.add(compute)
        if missed:
            self.deadline_misses += 1
        if self.ticks == 1:
            self.first_start = start
        self.last_start = start

    def miss_fraction(self) -> float:
        """Deadline misses (skipped ticks included) per scheduled tick."""
        scheduled = self.ticks + self.skipped
        return (self.deadline_misses + self.skipped) / scheduled if scheduled else 0.0

    def rate_hz(self) -> float:
        """Ticks per second between the first and the last tick's start (0 before two)."""
        span = self.last_start - self.first_start
        return (self.ticks - 1) / span if self.ticks >= 2 and span > 0 else 0.0

    def status(self, elapsed: float) -> str:
        """The status line: ticks, jitter, compute time and misses."""
        lat, comp = self.lateness, self.compute
        return (
            f"t={elapsed:7.1f}s ticks={self.ticks} "
            f"jitter p50/p99/max={_us(lat.percentile(50))}/{_us(lat.percentile(99))}/"
            f"{_us(lat.max)}us compute p50/p99/max={_us(comp.percentile(50))}/"
            f"{_us(comp.percentile(99))}/{_us(comp.max)}us "
            f"misses={self.deadline_misses + self.skipped} ({100 * self.miss_fraction():.3f}%)"
        )

    def summary(self) -> dict[str, Any]:
        """The timing summary (what a run's closing summary reports)."""
        return {
            "ticks": self.ticks,
            "skipped_ticks": self.skipped,
            "deadline_misses": self.deadline_misses,
            "deadline_miss_fraction": self.miss_fraction(),
            "jitter": self.lateness.summary(),
            "compute": self.compute.summary(),
        }


def _us(seconds: float) -> str:
    return "-" if math.isnan(seconds) else f"{seconds * 1e6:.0f}"
