"""Timed cases and the interleaved runner the benchmarks share (docs/performance.md).

A :class:`Case` is one way of computing a tick's command on a recording; every case of one run
is timed in the same process, tick by tick in a rotated order (:func:`run_interleaved`), so
that drifts of the shared machine hit all cases alike, and is reported as medians and ratios
of medians to baselines of the same run (:func:`summarise`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

import shellguide as sg
from benchmarks.scenarios import Recording

__all__ = ["Case", "controller_case", "library_case", "print_table", "run_interleaved", "summarise"]


class Tick(Protocol):
    """Another implementation of the tick: ``step(q, readings, dt)`` returns the command."""

    label: str

    def step(self, q: Any, readings: Any, dt: float) -> Any: ...


@dataclass
class Case:
    """A timed tick: ``step(k)`` runs tick ``k`` of the recording; ``reset()`` starts over."""

    label: str
    step: Callable[[int], object]
    reset: Callable[[], None]
    times_ns: list[int] = field(default_factory=list)

    def stats(self) -> dict[str, float]:
        """Median, p90, p99, min and mean in microseconds."""
        t = np.asarray(self.times_ns, dtype=np.float64) / 1e3
        return {
            "median_us": float(np.median(t)),
            "p90_us": float(np.percentile(t, 90)),
            "p99_us": float(np.percentile(t, 99)),
            "min_us": float(t.min()),
            "mean_us": float(t.mean()),
            "n": int(t.size),
        }


def controller_case(label: str, robot: sg.Robot, rec: Recording, **config: Any) -> Case:
    """A case running ``Controller.step`` on the recording."""
    ctrl = sg.Controller(robot, **config)
    q, readings, dt = rec.q, rec.readings, rec.dt

    def step(k: int) -> object:
        return ctrl.step(q[k], readings[k], dt)

    return Case(label, step, ctrl.reset)


def library_case(tick: Tick, rec: Recording) -> Case:
    """A case running another implementation's tick on the recording (its ``reset`` if any)."""
    q, readings, dt = rec.q, rec.readings, rec.dt
    tick_step = tick.step

    def step(k: int) -> object:
        return tick_step(q[k], readings[k], dt)

    reset: Callable[[], None] = getattr(tick, "reset", lambda: None)
    return Case(tick.label, step, reset)


def run_interleaved(cases: Sequence[Case], n: int, warmup: int) -> None:
    """Warm up every case on the first ``warmup`` ticks, then time ticks ``0..n-1``.

    Each tick runs every case once, in an order rotated by one per tick, so that slow drifts
    of the machine (other load, frequency scaling) hit every case alike.
    """
    perf = time.perf_counter_ns
    for case in cases:
        for k in range(warmup):
            case.step(k)
        case.reset()
        case.times_ns.clear()
    m = len(cases)
    for k in range(n):
        for i in range(m):
            case = cases[(i + k) % m]
            t0 = perf()
            case.step(k)
            case.times_ns.append(perf() - t0)


def summarise(
    cases: Sequence[Case], baseline: str, *references: str | None
) -> list[dict[str, Any]]:
    """Per-case statistics with ratios of medians to ``baseline`` (and each reference)."""
    by_label = {c.label: c.stats() for c in cases}
    rows = []
    for c in cases:
        s = dict(by_label[c.label])
        s["label"] = c.label
        for ref in (baseline, *references):
            if ref is not None and ref in by_label:
                s["vs_" + ref] = s["median_us"] / by_label[ref]["median_us"]
        s["p99_over_median"] = s["p99_us"] / s["median_us"]
        rows.append(s)
    return rows


def print_table(title: str, rows: Sequence[dict[str, Any]], extra: Sequence[str] = ()) -> None:
    """A fixed-width table of the summary rows."""
    ratio_keys = [k for k in rows[0] if k.startswith("vs_")]
    head = f"{'case':34s} {'median':>8s} {'p90':>8s} {'p99':>8s} {'p99/med':>7s}"
    head += "".join(f" {k:>12s}" for k in ratio_keys) + "".join(f" {k:>10s}" for k in extra)
    print(f"\n## {title}  (microseconds per tick)")
    print(head)
    print("-" * len(head))
    for r in rows:
        line = (
            f"{r['label']:34s} {r['median_us']:8.1f} {r['p90_us']:8.1f} {r['p99_us']:8.1f}"
            f" {r['p99_over_median']:7.2f}"
        )
        line += "".join(f" {r.get(k, float('nan')):12.2f}" for k in ratio_keys)
        for k in extra:
            v = r.get(k)
            line += f" {v:10.3g}" if isinstance(v, float) else f" {v!s:>10s}"
        print(line)
