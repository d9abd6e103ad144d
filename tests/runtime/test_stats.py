"""Percentiles from the 1-µs histograms agree with NumPy's to within one bin."""

from __future__ import annotations

import math

import numpy as np

from shellguide.runtime.stats import Histogram, TickStats


def test_percentiles_within_one_microsecond_and_exact_max() -> None:
    rng = np.random.default_rng(1)
    values = rng.lognormal(mean=-9.5, sigma=0.7, size=20_000)  # ~75 µs, long tail
    h = Histogram()
    for v in values:
        h.add(float(v))
    for p in (50, 99):
        assert abs(h.percentile(p) - np.percentile(values, p)) <= 1.01e-6
    assert h.max == values.max() and h.n == values.size


def test_empty_and_overflow() -> None:
    h = Histogram()
    assert math.isnan(h.percentile(50)) and h.summary()["p99_us"] is None
    h.add(0.5)  # beyond the 100 ms range: last bin, exact maximum
    assert h.percentile(50) == 0.5 and h.max == 0.5


def test_miss_fraction_counts_skipped_ticks() -> None:
    s = TickStats()
    for i in range(98):
        s.record(1e-6, 1e-4, missed=i == 0, start=i * 1e-3)
    s.skipped = 2
    assert s.miss_fraction() == 3 / 100
    assert "misses=3 (3.000%)" in s.status(1.0)


def test_rate_is_ticks_over_the_span_of_their_starts() -> None:
    s = TickStats()
    assert s.rate_hz() == 0.0
    for i in range(11):
        s.record(0.0, 0.0, False, start=2.0 + i * 0.002)
    assert abs(s.rate_hz() - 500.0) < 1e-6
