"""The compiled tick against the Python path and the bare Jacobians + daqp solve (issue 24).

Interleaved in one process: per round, the same readings go to the compiled controller, the
Python one and the bare floor (Pinocchio's ``computeJointJacobians`` and two
``getFrameJacobian``, one persistent ``daqp`` box solve of the Python tick's ``H, g``);
medians over the rounds. ``python -m benchmarks.engine_tick``.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from shellguide import Controller, load_robot

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = {
    "paper 5-DOF": ROOT / "src" / "shellguide" / "resources" / "configs" / "robot_5dof.yaml",
    "iiwa7 (URDF)": ROOT / "tests" / "data" / "robot_iiwa7.yaml",
}


def _time(fn, n: int = 50) -> float:  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def measure(path: Path, rounds: int = 200) -> dict[str, float]:
    robot = load_robot(path)
    t0 = time.perf_counter()
    fast = Controller(robot, engine="compiled")
    q = robot.neutral() + 0.3
    readings = {n: np.array([0.01, 0.004, 0.05])[: s.n_dofs] for n, s in robot.shells.items()}
    fast.step(q, readings, 0.001)
    first = time.perf_counter() - t0
    ref = Controller(robot, engine="python")
    ref.step(q, readings, 0.001)
    model, data = robot.model, robot.model.createData()
    fids = [s.frame_id for s in robot.shells.values()]
    qp = ref.strategy.qp  # type: ignore[attr-defined]
    backend = qp.backend
    lb, ub = ref.limits.lower.copy(), ref.limits.upper.copy()

    def floor() -> None:
        pin.computeJointJacobians(model, data, q)
        for fid in fids:
            pin.getFrameJacobian(model, data, fid, pin.LOCAL)
        backend.solve(qp.H, qp.g, lb, ub, None)

    out: dict[str, list[float]] = {"compiled": [], "python": [], "floor": []}
    for _ in range(rounds):
        out["compiled"].append(_time(lambda: fast.step(q, readings, 0.001)))
        out["python"].append(_time(lambda: ref.step(q, readings, 0.001)))
        out["floor"].append(_time(floor))
    med = {k: statistics.median(v) * 1e6 for k, v in out.items()}
    med["first_step_s"] = first
    return med


def main() -> None:
    print(
        "robot          compiled us  python us  floor us  python/compiled  compiled/floor  "
        "first step s"
    )
    for name, path in ROBOTS.items():
        m = measure(path)
        print(
            f"{name:14s} {m['compiled']:10.2f} {m['python']:10.2f} {m['floor']:9.2f} "
            f"{m['python'] / m['compiled']:16.2f} {m['compiled'] / m['floor']:15.2f} "
            f"{m['first_step_s']:12.2f}"
        )


if __name__ == "__main__":
    main()
