"""Measure the compiled position box against shellguide's NumPy one (issue 12, item 3).

``python benchmarks/prototype/measure.py`` builds position_box.pyx with Cython in place
(needs ``pip install cython`` and a C compiler; not a shellguide dependency), checks it
bit for bit against ``PositionLimit.compute_bounds`` on random states (joints inside, near
and beyond their limits, varying dt), and times both interleaved.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def build() -> float:
    """Build the extension in place; the build time in seconds."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cython", "-3", "position_box.pyx"], cwd=HERE, check=True)
    import sysconfig

    inc = sysconfig.get_paths()["include"]
    ext = sysconfig.get_config_var("EXT_SUFFIX")
    subprocess.run(
        [
            "cc",
            "-O2",
            "-shared",
            "-fPIC",
            f"-I{inc}",
            "position_box.c",
            "-o",
            f"position_box{ext}",
            "-lm",
        ],
        cwd=HERE,
        check=True,
    )
    return time.perf_counter() - t0


def main() -> None:
    seconds = build()
    sys.path.insert(0, str(HERE))
    import position_box  # type: ignore[import-not-found]

    import shellguide as sg
    from shellguide.limits import PositionLimit

    robot = sg.load_robot(HERE.parent.parent / "tests" / "data" / "robot_iiwa7.yaml")
    lo_lim, hi_lim, a = robot.position_lower, robot.position_upper, robot.acceleration_limit
    lim = PositionLimit(lo_lim, hi_lim, a, 0.5)
    rng = np.random.default_rng(0)
    lower, upper = np.zeros(robot.nv), np.zeros(robot.nv)
    worst = 0
    for _ in range(20000):
        q = rng.uniform(lo_lim - 0.3, hi_lim + 0.3)
        qp = rng.uniform(-3, 3, robot.nv)
        dt = float(rng.choice([1e-4, 1e-3, 1e-2, 0.05]))
        lim.compute_bounds(q, qp, dt)
        position_box.position_box(
            q, qp, dt, lim.q_min, lim.q_max, lim.a_max, 0.5, False, lower, upper
        )
        worst += int(not (np.array_equal(lower, lim.lower) and np.array_equal(upper, lim.upper)))
    q, qp, dt = (lo_lim + hi_lim) / 2 + 0.9 * (hi_lim - lo_lim) / 2, np.zeros(robot.nv), 0.001
    fns = {
        "numpy PositionLimit.compute_bounds": lambda: lim.compute_bounds(q, qp, dt),
        "compiled position_box": lambda: position_box.position_box(
            q, qp, dt, lim.q_min, lim.q_max, lim.a_max, 0.5, False, lower, upper
        ),
    }
    best = dict.fromkeys(fns, 1e9)
    for _ in range(300):
        for k, f in fns.items():
            t0 = time.perf_counter_ns()
            for _ in range(50):
                f()
            best[k] = min(best[k], (time.perf_counter_ns() - t0) / 50 / 1e3)
    print(f"build (cython + cc): {seconds:.1f} s; mismatching states: {worst} of 20000")
    for k, v in best.items():
        print(f"{v:7.2f} us  {k}")


if __name__ == "__main__":
    main()
