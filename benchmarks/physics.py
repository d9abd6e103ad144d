"""Cost of the physics simulation against the kinematic one, same scenarios, same process.

Runs the paper's three trajectories (Table 3) with the four methods of ``reproduce`` in both
models, ``--repeat`` times, and reports per (trajectory, method) the median wall time of one
2 s run and the ratio physics / kinematic, plus the total of one ``reproduce --physics`` pass
(simulation only: no plots, no files). The machine's load average is printed with it: the
development machine is shared.

    python -m benchmarks.physics [--repeat 3] [--json results/bench_physics.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

from shellguide.cli import PAPER_SCENARIOS
from shellguide.physics.physics_runner import run_physics
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import run_method

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    """Run the benchmark and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    rows = []
    for name in PAPER_SCENARIOS:
        sc = load_scenario(ROOT / "scenarios" / name)
        for m in sc.methods:
            kin, phys = [], []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                run_method(sc, m)
                kin.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                run_physics(sc, m)
                phys.append(time.perf_counter() - t0)
            k, p = statistics.median(kin), statistics.median(phys)
            rows.append({"scenario": sc.name, "method": m, "kinematic_s": k, "physics_s": p})
    load = os.getloadavg()
    print(f"load average: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (2 cores, shared)")
    print(f"{'scenario':<20} {'method':<22} {'kinematic [s]':>14} {'physics [s]':>12} {'ratio':>6}")
    for r in rows:
        print(
            f"{r['scenario']:<20} {r['method']:<22} {r['kinematic_s']:>14.3f} "
            f"{r['physics_s']:>12.3f} {r['physics_s'] / r['kinematic_s']:>6.2f}"
        )
    total_k = sum(r["kinematic_s"] for r in rows)
    total_p = sum(r["physics_s"] for r in rows)
    print(
        f"one reproduce pass (simulation only): kinematic {total_k:.1f} s, physics {total_p:.1f} s"
    )
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"load": load, "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
