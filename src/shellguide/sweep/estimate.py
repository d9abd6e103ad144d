"""``--dry-run``: the number of cells and an estimate of the time, calibrated on this machine.

The estimate times a short run (``CALIBRATION_TICKS`` ticks) of every method on the first
cell of that method, in this process, and scales it by the ticks of each cell (read from a
sample of cells: ``duration / dt`` may itself be an axis). It assumes the cluster's cores are
as fast as this one and that the workers scale linearly (docs/sweeps.md measures how far
they do).
"""

from __future__ import annotations

import os
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any

from shellguide.config import parse_number
from shellguide.overrides import apply_overrides
from shellguide.scenario import RobotMemo, scenario_from_mapping
from shellguide.sim.runner import run_method
from shellguide.sweep.plan import SweepPlan

__all__ = ["CALIBRATION_TICKS", "Estimate", "estimate", "format_estimate"]

CALIBRATION_TICKS = 200
SAMPLE = 256


@dataclass(frozen=True)
class Estimate:
    """Cells, mean ticks per cell, per-method cost per tick and the total on one core."""

    n_cells: int
    axes: tuple[tuple[str, int], ...]
    mean_ticks: float
    tick_cost_s: dict[str, float]
    cell_overhead_s: float
    core_seconds: float


def _ticks(mapping: dict[str, Any]) -> int:
    dt = float(parse_number(mapping["dt"]))
    return max(1, round(float(parse_number(mapping["duration"])) / dt))


def estimate(plan: SweepPlan) -> Estimate:
    """Time one short run per method here and extrapolate to every cell."""
    n = plan.n_cells
    step = max(1, n // SAMPLE)
    sample = [plan.cell(i) for i in range(0, n, step)]
    methods = Counter(c.method for c in sample)
    mean_ticks = sum(_ticks(c.mapping) for c in sample) / len(sample)
    robots: RobotMemo = {}
    cost: dict[str, float] = {}
    overhead = []
    for method in methods:
        cell = next(c for c in sample if c.method == method)
        dt = float(parse_number(cell.mapping["dt"]))
        short = apply_overrides(cell.mapping, {"duration": CALIBRATION_TICKS * dt})
        try:  # warm-up: first-call costs (imports, solver set-up) are not per tick
            warm = apply_overrides(cell.mapping, {"duration": 10 * dt})
            warm_scenario = scenario_from_mapping(warm, plan.scenario_file, robots=robots)
            run_method(warm_scenario, method)
        except Exception:
            pass
        t0 = time.perf_counter()
        try:
            scenario = scenario_from_mapping(short, plan.scenario_file, robots=robots)
            t1 = time.perf_counter()
            run_method(scenario, method)
        except Exception:  # the sweep will record it; cost it as a cheap cell
            cost[method] = 0.0
            continue
        t2 = time.perf_counter()
        overhead.append(t1 - t0)
        cost[method] = (t2 - t1) / CALIBRATION_TICKS
    per_cell = sum(cost[m] * k for m, k in methods.items()) / len(sample) * mean_ticks
    cell_overhead = min(overhead) if overhead else 0.0
    return Estimate(
        n,
        tuple((a.name, len(a)) for a in plan.axes),
        mean_ticks,
        cost,
        cell_overhead,
        n * (per_cell + cell_overhead),
    )


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


def format_estimate(est: Estimate, workers: int | None) -> str:
    """The dry run's report."""
    w = workers or os.cpu_count() or 1
    axes = " x ".join(f"{name} ({k})" for name, k in est.axes)
    costs = ", ".join(f"{m} {c * 1e6:.0f} us" for m, c in est.tick_cost_s.items())
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return "\n".join(
        [
            f"cells: {est.n_cells} = {axes}",
            f"ticks per cell: {est.mean_ticks:.0f} (mean)",
            f"cost per tick here: {costs}; per cell setup {est.cell_overhead_s * 1e3:.1f} ms",
            f"estimate: {_duration(est.core_seconds)} on one core, "
            f"{_duration(est.core_seconds / w)} on {w} workers "
            f"(calibrated with {CALIBRATION_TICKS} ticks per method; load average {load:.2f})",
        ]
    )
