"""Where a ``Controller.step`` spends its time, part by part.

``python -m benchmarks.profile_tick [ticks] [out.json]``.

Each part of one controller is wrapped in a timer (a Python call layer of ~0.1 µs each, so
the instrumented tick is slower than the plain one; the shares are of the instrumented tick)
and the recording is replayed. Parts:

* ``input gate``: ``InputGate.admit`` (argument checks, reading sanitising, clock);
* ``limit box``: ``LimitSet.compute`` (acceleration, velocity, position boxes intersected);
* ``kinematics``: ``Configuration.update`` (``computeJointJacobians``, frame Jacobians);
* ``task update``: every task's update from its Jacobian and reading;
* ``QP build``: ``QPSolver.build`` (``H`` and ``g``);
* ``QP back-end``: the back-end's ``solve`` (daqp's update and solve, its result wrapper);
* ``QP acceptance``: the rest of ``QPSolver.solve`` (result checks, clip into the box);
* ``active-limit scan``: ``LimitSet.active``; ``labels``: the diagnostic label caches;
* ``step's own lines``: the remainder (clip, flags, ``StepInfo``/``StepResult``).

The median of each part over the ticks is reported, with its share of the sum of medians.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import shellguide as sg
from benchmarks.headline import ROBOTS, recording
from shellguide.solvers.strategy import QPStrategy

__all__ = ["profile_controller"]

PARTS = (
    "input gate",
    "limit box",
    "kinematics",
    "task update",
    "QP build",
    "QP back-end",
    "QP acceptance",
    "active-limit scan",
    "labels",
    "step's own lines",
)


def _timed(fn: Callable[..., Any], acc: dict[str, int], label: str) -> Callable[..., Any]:
    perf = time.perf_counter_ns

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = perf()
        try:
            return fn(*args, **kwargs)
        finally:
            acc[label] += perf() - t0

    return wrapper


def _instrument(ctrl: sg.Controller, acc: dict[str, int]) -> None:
    """Wrap the parts of ``ctrl`` (instance attributes shadow the methods)."""
    ctrl.gate.admit = _timed(ctrl.gate.admit, acc, "input gate")  # type: ignore[method-assign]
    ctrl.limits.compute = _timed(ctrl.limits.compute, acc, "limit box")  # type: ignore[method-assign]
    ctrl.limits.active = _timed(ctrl.limits.active, acc, "active-limit scan")  # type: ignore[method-assign]
    ctrl.kinematics.update = _timed(ctrl.kinematics.update, acc, "kinematics")  # type: ignore[method-assign]
    labels = ctrl._labels
    labels.active_bounds = _timed(labels.active_bounds, acc, "labels")  # type: ignore[method-assign]
    labels.active_tasks = _timed(labels.active_tasks, acc, "labels")  # type: ignore[method-assign]
    ctrl._shell_updates = [
        (_timed(update, acc, "task update"), jacobian, name)
        for update, jacobian, name in ctrl._shell_updates
    ]
    for task in ctrl._other_tasks:
        task.update = _timed(task.update, acc, "task update")  # type: ignore[method-assign]
    strategy = ctrl.strategy
    assert isinstance(strategy, QPStrategy)
    qp = strategy.qp
    qp.build = _timed(qp.build, acc, "QP build")  # type: ignore[method-assign]
    qp.backend.solve = _timed(qp.backend.solve, acc, "QP back-end")  # type: ignore[method-assign]
    qp.solve = _timed(qp.solve, acc, "QP solve")  # type: ignore[method-assign]


def profile_controller(robot: sg.Robot, rec: Any, repeats: int = 3) -> dict[str, Any]:
    """Per-part medians (µs) of the default QP controller replaying ``rec`` ``repeats`` times."""
    ctrl = sg.Controller(robot)
    plain = sg.Controller(robot)
    acc = dict.fromkeys((*PARTS, "QP solve", "total"), 0)
    _instrument(ctrl, acc)
    per_tick: dict[str, list[int]] = {k: [] for k in (*PARTS, "total", "plain")}
    perf = time.perf_counter_ns
    for _ in range(repeats):
        ctrl.reset()
        plain.reset()
        for q, readings in zip(rec.q, rec.readings, strict=True):
            for k in acc:
                acc[k] = 0
            t0 = perf()
            ctrl.step(q, readings, rec.dt)
            total = perf() - t0
            t1 = perf()
            plain.step(q, readings, rec.dt)
            per_tick["plain"].append(perf() - t1)
            acc["QP acceptance"] = acc["QP solve"] - acc["QP build"] - acc["QP back-end"]
            acc["step's own lines"] = total - sum(acc[p] for p in PARTS[:-1])
            for p in PARTS:
                per_tick[p].append(acc[p])
            per_tick["total"].append(total)
    med = {k: float(np.median(v)) / 1e3 for k, v in per_tick.items()}
    parts_sum = sum(med[p] for p in PARTS)
    return {
        "parts_us": {p: med[p] for p in PARTS},
        "shares": {p: med[p] / parts_sum for p in PARTS},
        "instrumented_total_us": med["total"],
        "plain_tick_us": med["plain"],
    }


def main() -> int:
    """Profile both headline robots and print the parts."""
    import threadpoolctl

    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    out: dict[str, Any] = {}
    with threadpoolctl.threadpool_limits(1):
        for key, path, q0 in ROBOTS:
            robot = sg.load_robot(path)
            res = out[key] = profile_controller(robot, recording(robot, q0, n))
            print(
                f"\n## {key}: plain tick {res['plain_tick_us']:.1f} µs, instrumented"
                f" {res['instrumented_total_us']:.1f} µs (medians)"
            )
            for p in PARTS:
                print(f"  {p:20s} {res['parts_us'][p]:6.2f} µs  {100 * res['shares'][p]:5.1f} %")
    if len(sys.argv) > 2:  # a JSON file for the record
        Path(sys.argv[2]).write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
