"""How close ``shellguide sweep --dry-run``'s estimate comes to the run (issue 22 item 8):
``python -m benchmarks.sweep_estimate [SWEEP.yaml ...] [--workers N]``.

For each sweep file: the estimate (:func:`shellguide.sweep.estimate.estimate`, calibrated on
the cluster the run starts), then the run itself through
:func:`shellguide.sweep.engine.execute` into a temporary directory, timed from the cluster's
start to its stop and the final table (what ``shellguide sweep`` spends after loading the
file). Printed: estimate, real wall time, their ratio and the load average before and after.
Default sweeps: ``sweeps/minimal.yaml`` and a 180-cell slice of ``sweeps/atlas_paper.yaml``
(joint 2 at 3 of its 7 values, joint 3 = 0, all 12 pushes, every method).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import yaml

from shellguide.sweep import store
from shellguide.sweep.engine import ExecOptions, execute
from shellguide.sweep.estimate import estimate
from shellguide.sweep.spec import load_sweep
from shellguide.sweep.todo import Todo

ROOT = Path(__file__).resolve().parents[1]


def atlas_slice(tmp: Path) -> Path:
    """The 180-cell slice of the paper atlas, written into ``tmp``."""
    data = yaml.safe_load((ROOT / "sweeps" / "atlas_paper.yaml").read_text())
    data["name"] = "atlas_slice"
    data["scenario"] = str(ROOT / "scenarios" / "paper_trajectory1.yaml")
    data["axes"]["pose"]["grid"] = {"joint2": {"linear": ["pi/2", "3*pi/2"], "n": 3}, "joint3": [0]}
    path = tmp / "atlas_slice.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def measure(sweep: Path, workers: int | None) -> tuple[float, float, float, float]:
    """(estimate s, real s, load before, load after) of one sweep file."""
    plan = load_sweep(sweep)
    opts = ExecOptions(workers=workers, progress=False)
    load0 = os.getloadavg()[0]
    guess = estimate(plan, opts).wall_s
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        store.start(out, plan, "bench")
        t0 = time.perf_counter()
        execute(plan, Todo(plan.n_cells), store.PartWriter(out), opts)
        store.consolidate(out, plan)
        real = time.perf_counter() - t0
    return guess, real, load0, os.getloadavg()[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweeps", nargs="*", type=Path, help="sweep files (default: see above)")
    parser.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        sweeps = args.sweeps or [ROOT / "sweeps" / "minimal.yaml", atlas_slice(Path(tmp))]
        print("| sweep | estimate (s) | real (s) | real / estimate | load before -> after |")
        print("|---|---|---|---|---|")
        for sweep in sweeps:
            guess, real, l0, l1 = measure(sweep, args.workers)
            print(f"| {sweep.name} | {guess:.1f} | {real:.1f} | {real / guess:.2f} | "
                  f"{l0:.1f} -> {l1:.1f} |")  # fmt: skip


if __name__ == "__main__":
    main()
