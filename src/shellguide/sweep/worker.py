"""Running cells: what a worker process executes (in-process, on a LocalCluster or a cluster).

A cell is validated by the scenario schema
(:func:`shellguide.scenarios.scenario.scenario_from_mapping`)
and simulated with its ``simulation`` model (:func:`shellguide.results.dispatch.simulate`:
the kinematic plant, or MuJoCo for ``simulation: physics``, whose rows then carry the force
and energy columns too, no frames rendered); its row holds the parameters and
every summary metric (nested mappings flattened to ``name.key`` columns). A cell that raises
is recorded with its ``error`` and no metrics. Timing (wall time, solve times) differs from run
to run, so it goes to a separate row: the result rows are bit-identical wherever they run.

Robots are memoised per thread and per sweep: cells of the same robot file and shell
overrides share one loaded model.
"""

from __future__ import annotations

import os
import socket
import threading
import time
import traceback
from collections.abc import Mapping, Sequence
from typing import Any

from shellguide.core.errors import ConfigError
from shellguide.results.dispatch import check, simulate
from shellguide.scenarios.scenario import RobotMemo, scenario_from_mapping
from shellguide.sweep.plan import SweepPlan

__all__ = ["TIMING_METRICS", "describe_error", "flatten_summary", "run_cell", "run_chunk"]

#: Summary entries that measure time: stored in the timing table, not the result table.
TIMING_METRICS = ("wall_time_s", "median_solve_time_us", "p99_solve_time_us")

_LOCAL = threading.local()
Row = dict[str, Any]


def _memo(digest: str) -> RobotMemo:
    """This thread's robot memo for the sweep ``digest`` (a new sweep starts a new memo)."""
    if getattr(_LOCAL, "digest", None) != digest:
        _LOCAL.digest = digest
        _LOCAL.robots = {}
    robots: RobotMemo = _LOCAL.robots
    return robots


def flatten_summary(summary: Mapping[str, Any]) -> Row:
    """Summary to columns: scalars as they are, mappings as ``name.key`` (one level)."""
    out: Row = {}
    for key, value in summary.items():
        if key in TIMING_METRICS:
            continue
        if isinstance(value, Mapping):
            for sub, v in value.items():
                out[f"{key}.{sub}"] = v
        else:
            out[key] = value
    return out


def describe_error(exc: BaseException) -> str:
    """One line: the exception type, its message and (not for config errors) where it rose."""
    if isinstance(exc, ConfigError):
        return "ConfigError: " + "; ".join(f"{f}: {m}" for f, m in exc.problems)
    text = " ".join(str(exc).split()) or repr(exc)
    frames = traceback.extract_tb(exc.__traceback__)
    where = ""
    if frames:
        last = frames[-1]
        where = f" (at {os.path.basename(last.filename)}:{last.lineno} in {last.name})"
    return f"{type(exc).__name__}: {text}{where}"


def run_cell(plan: SweepPlan, index: int, robots: RobotMemo | None = None) -> tuple[Row, Row]:
    """Run cell ``index``; returns its result row and its timing row."""
    worker = f"{socket.gethostname()}:{os.getpid()}"
    t0, c0 = time.perf_counter(), time.process_time()
    cell = plan.cell(index)
    row: Row = {"cell": index, **cell.params}
    timing: Row = {"cell": index, "worker": worker}
    try:
        scenario = scenario_from_mapping(
            cell.mapping, plan.scenario_file, robots=robots, max_ticks=plan.max_ticks
        )
        check(scenario)  # a physics cell: MuJoCo installed, the physics block valid
        result = simulate(scenario, cell.method, frames=0)
    except Exception as exc:  # recorded, the sweep goes on
        row["error"] = describe_error(exc)
    else:
        row.update(flatten_summary(result.summary))
        row["error"] = None
        timing.update({k: result.summary.get(k) for k in TIMING_METRICS})
    timing["cell_time_s"] = time.perf_counter() - t0
    timing["cpu_time_s"] = time.process_time() - c0  # the whole process: with its threads
    return row, timing


def run_chunk(plan: SweepPlan, indices: Sequence[int]) -> list[tuple[Row, Row]]:
    """Run consecutive cells with this thread's robot memo (the unit a Dask task runs)."""
    robots = _memo(plan.digest)
    return [run_cell(plan, i, robots) for i in indices]
