"""``--dry-run``: the number of cells and an estimate of the time, calibrated where the sweep
will run (issue 22 item 8: 3 s estimated for a 20.5 s sweep, 108 s for 218 s).

The estimate runs, where the cells will run, a short piece (``CALIBRATION_TICKS`` ticks) of
up to ``CELLS_PER_METHOD`` cells of every method, spread over the sweep (a method's cost per
tick varies with the pose and the push), after a warm-up run. With Dask (the default) it
starts the cluster the sweep would start and times the pieces on every worker at once, so the
estimate includes what the real run pays besides the ticks: starting the workers, importing
shellguide and loading the robot in each, stopping them, and the workers' contention for this
machine's cores (its current load). ``--workers 0`` times them in this process. Each piece
runs as its cell will (:func:`~shellguide.results.dispatch.simulate`: MuJoCo for a
``simulation: physics`` sweep).
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from shellguide.model.robot_file import parse_number
from shellguide.results.dispatch import simulate
from shellguide.scenarios.overrides import apply_overrides
from shellguide.scenarios.scenario import RobotMemo, scenario_from_mapping
from shellguide.sweep.plan import Cell, SweepPlan

__all__ = [
    "CALIBRATION_TICKS",
    "CELLS_PER_METHOD",
    "Calibration",
    "Estimate",
    "calibrate",
    "estimate",
    "format_estimate",
]

CALIBRATION_TICKS = 200
CELLS_PER_METHOD = 3
SAMPLE = 256


@dataclass(frozen=True)
class Calibration:
    """What one process measured: seconds per tick per method, per cell set-up, first load."""

    tick_cost_s: dict[str, float]
    cell_overhead_s: float
    first_load_s: float


@dataclass(frozen=True)
class Estimate:
    """Cells, mean ticks per cell, the calibration and the fixed costs (seconds)."""

    n_cells: int
    axes: tuple[tuple[str, int], ...]
    mean_ticks: float
    tick_cost_s: dict[str, float]
    cell_overhead_s: float
    core_seconds: float
    workers: int
    fixed_s: dict[str, float]
    where: str

    @property
    def wall_s(self) -> float:
        """The estimated wall time of the run on ``workers`` workers."""
        return sum(self.fixed_s.values()) + self.core_seconds / max(1, self.workers)


def _ticks(mapping: dict[str, Any]) -> int:
    dt = float(parse_number(mapping["dt"]))
    return max(1, round(float(parse_number(mapping["duration"])) / dt))


def _short(cell: Cell, ticks: int) -> dict[str, Any]:
    dt = float(parse_number(cell.mapping["dt"]))
    return apply_overrides(cell.mapping, {"duration": ticks * dt})


def calibrate(plan: SweepPlan, cells: Mapping[str, Sequence[int]]) -> Calibration:
    """Time ``CALIBRATION_TICKS`` ticks of the cells of every method (indices per method)."""
    robots: RobotMemo = {}
    t0 = time.perf_counter()
    first = plan.cell(next(iter(cells.values()))[0])
    try:  # warm-up: imports, the robot, solver set-up are not per tick
        scenario = scenario_from_mapping(_short(first, 10), plan.scenario_file, robots=robots)
        simulate(scenario, first.method, frames=0)
    except Exception:
        pass
    first_load = time.perf_counter() - t0
    cost: dict[str, float] = {}
    overhead = []
    for method, indices in cells.items():
        per_tick = []
        for index in indices:
            cell = plan.cell(index)
            t1 = time.perf_counter()
            try:
                scenario = scenario_from_mapping(
                    _short(cell, CALIBRATION_TICKS), plan.scenario_file, robots=robots
                )
                t2 = time.perf_counter()
                simulate(scenario, method, frames=0)  # MuJoCo for a physics cell
            except Exception:  # the sweep will record it; cost it as a cheap cell
                continue
            overhead.append(t2 - t1)
            per_tick.append((time.perf_counter() - t2) / CALIBRATION_TICKS)
        cost[method] = sum(per_tick) / len(per_tick) if per_tick else 0.0
    return Calibration(cost, min(overhead) if overhead else 0.0, first_load)


def _sample(plan: SweepPlan) -> tuple[list[Cell], dict[str, list[int]]]:
    """Cells spread over the sweep, and up to ``CELLS_PER_METHOD`` of them per method."""
    n = plan.n_cells
    step = max(1, n // SAMPLE)
    sample = [plan.cell(i) for i in range(0, n, step)]
    per_method: dict[str, list[int]] = {}
    for cell in sample:
        per_method.setdefault(cell.method, []).append(cell.index)
    for method, indices in per_method.items():
        k = max(1, len(indices) // CELLS_PER_METHOD)
        per_method[method] = indices[::k][:CELLS_PER_METHOD]
    return sample, per_method


def _on_workers(
    plan: SweepPlan, cells: dict[str, list[int]], opts: Any
) -> tuple[list[Calibration], int, dict[str, float]]:
    """Start the run's cluster, calibrate on every worker at once, stop it; time each step."""
    from shellguide.sweep.engine import _check_workers, _client, _n_workers

    t0 = time.perf_counter()
    with _client(opts) as client:
        t1 = time.perf_counter()
        _check_workers(client, plan)  # each worker imports shellguide here, as in the run
        t2 = time.perf_counter()
        workers = list(client.scheduler_info().get("workers", {}))
        futures = [client.submit(calibrate, plan, cells, workers=[w], pure=False) for w in workers]
        results = client.gather(futures)
        n = _n_workers(client)
        t3 = time.perf_counter()
    t4 = time.perf_counter()
    first_load = max(r.first_load_s for r in results)
    fixed = {"start": t1 - t0, "worker set-up": t2 - t1 + first_load, "stop": t4 - t3}
    return results, n, fixed


def estimate(plan: SweepPlan, opts: Any = None) -> Estimate:
    """Calibrate where ``opts`` (an :class:`~shellguide.sweep.engine.ExecOptions`) runs the
    cells (``None`` or ``workers=0``: this process) and extrapolate to every cell."""
    sample, cells = _sample(plan)
    methods = Counter(c.method for c in sample)
    mean_ticks = sum(_ticks(c.mapping) for c in sample) / len(sample)
    fixed: dict[str, float] = {}
    if opts is None or (opts.workers == 0 and opts.scheduler is None):
        results, workers, where = [calibrate(plan, cells)], 1, "this process"
    else:
        results, workers, fixed = _on_workers(plan, cells, opts)
        where = f"{workers} workers at once"
    cost = {m: sum(r.tick_cost_s[m] for r in results) / len(results) for m in cells}
    overhead = sum(r.cell_overhead_s for r in results) / len(results)
    per_cell = sum(cost[m] * k for m, k in methods.items()) / len(sample) * mean_ticks
    return Estimate(
        plan.n_cells,
        tuple((a.name, len(a)) for a in plan.axes),
        mean_ticks,
        cost,
        overhead,
        plan.n_cells * (per_cell + overhead),
        workers,
        fixed,
        where,
    )


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


def format_estimate(est: Estimate) -> str:
    """The dry run's report."""
    import os

    axes = " x ".join(f"{name} ({k})" for name, k in est.axes)
    costs = ", ".join(f"{m} {c * 1e6:.0f} us" for m, c in est.tick_cost_s.items())
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines = [
        f"cells: {est.n_cells} = {axes}",
        f"ticks per cell: {est.mean_ticks:.0f} (mean)",
        f"cost per tick in {est.where}: {costs}; per cell setup {est.cell_overhead_s * 1e3:.1f} "
        f"ms (up to {CELLS_PER_METHOD} cells per method, {CALIBRATION_TICKS} ticks each)",
    ]
    if est.fixed_s:
        parts = ", ".join(f"{k} {v:.1f} s" for k, v in est.fixed_s.items())
        lines.append(f"fixed costs measured now: {parts}")
    lines.append(
        f"estimate: {_duration(est.core_seconds)} on one core, {_duration(est.wall_s)} on "
        f"{est.workers} workers (load average {load:.2f})"
    )
    return "\n".join(lines)
