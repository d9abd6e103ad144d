"""The headline ratios of issue 12: a fixed case set on two robots (docs/performance.md).

For each robot, five cases run interleaved in one process on the same recorded inputs
(Table 3 trajectory 2, recorded in closed loop by the default controller):

* ``qp/daqp``: ``Controller.step`` with the default QP (every check, limit and diagnostic) on
  the default engine, the compiled one (:mod:`shellguide.engine`, issue 24);
* ``qp/daqp python``: the same on the Python engine (the reference);
* ``dls``: ``Controller.step`` with closed-form damped least squares (eq. 9);
* ``mink.solve_ik`` and ``pink.solve_ik`` on the same problem
  (:mod:`benchmarks.baselines`; with their ``ConfigurationLimit`` where the robot has
  position limits);
* the floor: a hand-written Pinocchio + daqp tick with no checks (:mod:`benchmarks.floor`),
  checked to command the same as ``qp/daqp`` on the recording.

Robots: the paper's 5-DOF robot (velocity and acceleration limits, no position limits) and the
position-limited 7-DOF iiwa7 URDF arm of ``tests/data/robot_iiwa7.yaml``. The set is fixed
because the ratios move with which cases are interleaved (each case's data is evicted from the
caches by the others between two of its ticks). The load average is recorded around each run.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import shellguide as sg
from benchmarks.baselines import MinkTick, PinkTick, within_range
from benchmarks.cases import Case, controller_case, library_case, run_interleaved, summarise
from benchmarks.floor import FloorTick, floor_agreement
from benchmarks.scenarios import PAPER_ROBOT, Q0, ROOT, TABLE3, Recording, record

__all__ = ["HEADLINE_CASES", "IIWA_ROBOT", "ROBOTS", "headline", "headline_cases", "recording"]

IIWA_ROBOT = ROOT / "tests" / "data" / "robot_iiwa7.yaml"


def _near_upper_limits(robot: sg.Robot) -> Any:
    """0.2 rad below every upper position limit: the position box is evaluated on every tick
    of trajectory 2 from there and binds on about half of them."""
    assert robot.position_upper is not None
    return robot.position_upper - 0.2


#: (key, robot file, initial configuration: an array, None for neutral + 0.3 rad, or a
#: function of the robot). The targets are on the first two; the third shows the cost of the
#: position box where it cannot be skipped (no fast path: joints near their limits).
ROBOTS: tuple[tuple[str, Path, Any], ...] = (
    ("paper5", PAPER_ROBOT, Q0),
    ("iiwa7", IIWA_ROBOT, None),
    ("iiwa7-near", IIWA_ROBOT, _near_upper_limits),
)

QP, DLS, MINK, PINK, FLOOR = "qp/daqp", "dls", MinkTick.label, PinkTick.label, FloorTick.label
QP_PYTHON = "qp/daqp python"
#: The fixed case set, in this order.
HEADLINE_CASES = (QP, QP_PYTHON, DLS, MINK, PINK, FLOOR)


def recording(robot: sg.Robot, q0: Any, n: int) -> Recording:
    """Trajectory 2 recorded in closed loop (the readings stay within the shells' range)."""
    if callable(q0):
        q0 = q0(robot)
    rec = record(robot, "trajectory2", *TABLE3["trajectory2"], n, q0=q0)
    assert all(
        within_range(robot.shell(name), r)
        for rd in rec.readings
        for name, r in rd.items()
        if r is not None
    ), "recorded readings must be within the shells' range"
    return rec


def headline_cases(robot: sg.Robot, rec: Recording) -> list[Case]:
    """The six cases of :data:`HEADLINE_CASES` on ``rec``."""
    return [
        controller_case(QP, robot, rec, engine="compiled"),
        controller_case(QP_PYTHON, robot, rec, engine="python"),
        controller_case(DLS, robot, rec, solver="dls"),
        library_case(MinkTick(robot), rec),
        library_case(PinkTick(robot), rec),
        library_case(FloorTick(robot), rec),
    ]


def _share_saturated(robot: sg.Robot, rec: Recording) -> dict[str, float]:
    """Shares of ticks on which the QP's command touches any bound, a position bound, and on
    which every limit was evaluated (none skipped by a fast path)."""
    ctrl = sg.Controller(robot)
    touched = position = evaluated = 0
    for q, readings in zip(rec.q, rec.readings, strict=True):
        bounds = ctrl.step(q, readings, rec.dt).info.active_limits
        touched += bool(bounds)
        position += any(b.limit == "position" for b in bounds)
        evaluated += len(ctrl.limits.evaluated) == len(ctrl.limits.limits)
    n = len(rec)
    return {
        "saturated_share": touched / n,
        "position_bound_share": position / n,
        "all_limits_evaluated_share": evaluated / n,
    }


def headline(
    ticks: int, warmup: int, robots: Sequence[tuple[str, Path, Any]] = ROBOTS
) -> list[dict[str, Any]]:
    """Run the fixed case set on each robot; one result per robot (rows, ratios, load)."""
    out = []
    for key, path, q0 in robots:
        robot = sg.load_robot(path)
        rec = recording(robot, q0, ticks + warmup)
        cases = headline_cases(robot, rec)
        load_before = os.getloadavg()
        run_interleaved(cases, ticks, warmup)
        load_after = os.getloadavg()
        rows = summarise(cases, QP, FLOOR, MINK)
        median = {r["label"]: r["median_us"] for r in rows}
        out.append(
            {
                "robot": key,
                "file": str(path.relative_to(ROOT)),
                "nv": robot.nv,
                "position_limits": robot.has_position_limits,
                "load_average_before": load_before,
                "load_average_after": load_after,
                "rows": rows,
                "qp_over_floor": median[QP] / median[FLOOR],
                "mink_over_qp": median[MINK] / median[QP],
                "pink_over_qp": median[PINK] / median[QP],
                "qp_over_dls": median[QP] / median[DLS],
                "python_over_compiled": median[QP_PYTHON] / median[QP],
                **floor_agreement(robot, rec),
                **_share_saturated(robot, rec),
            }
        )
    return out


def print_headline(results: Sequence[dict[str, Any]]) -> None:
    """The headline table: per robot, each case's median and the three ratios."""
    print("\n## headline (fixed case set, interleaved; median us, ratios of medians)")
    print(
        f"{'robot':10s} {'load':>10s} "
        + " ".join(f"{c.split()[0].split(':')[0]:>10s}" for c in HEADLINE_CASES)
        + f" {'QP/floor':>9s} {'mink/QP':>8s} {'pink/QP':>8s} {'floor err':>10s}"
        + f" {'saturated':>9s} {'pos.bound':>9s} {'pos.box':>8s}"
    )
    for res in results:
        median = {r["label"]: r["median_us"] for r in res["rows"]}
        load = f"{res['load_average_before'][0]:.1f}-{res['load_average_after'][0]:.1f}"
        print(
            f"{res['robot']:10s} {load:>10s} "
            + " ".join(f"{median[c]:10.1f}" for c in HEADLINE_CASES)
            + f" {res['qp_over_floor']:9.2f} {res['mink_over_qp']:8.2f}"
            f" {res['pink_over_qp']:8.2f} {res['floor_worst_difference_rad_s']:10.1e}"
            f" {res['saturated_share']:9.0%} {res['position_bound_share']:9.0%}"
            f" {res['all_limits_evaluated_share'] if res['position_limits'] else 0.0:8.0%}"
        )


if __name__ == "__main__":  # quick look: python -m benchmarks.headline [ticks]
    import sys

    import mink  # noqa: F401 - native libraries loaded before limiting BLAS threads
    import pink  # noqa: F401
    import threadpoolctl

    n = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    with threadpoolctl.threadpool_limits(1):
        results = headline(n, 300)
    print_headline(results)
    print(
        {
            r["robot"]: np.round(
                [r["qp_over_floor"], r["mink_over_qp"], r["python_over_compiled"]], 2
            )
            for r in results
        }
    )
