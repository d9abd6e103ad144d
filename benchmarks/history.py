"""Per-tick cost of the growing history (issue 9, item 8) against pre-allocated arrays.

The kinematic runner's bookkeeping, alone and in one process: every tick writes the same
rows as :func:`shellguide.sim.runner.run_method` (q, qdot, t, speed, flags, solve time and,
per driven shell, psi, rotation psi, hand move, deflection, rotation, force, clamps and the
reading) either into arrays allocated for all ticks up front (the runner before issue 9) or
through :class:`shellguide.sim.history.History`. Both variants run ``--repeat`` times,
interleaved; the table gives the median ns per tick of each, their difference and that
difference as a share of one simulated tick of ``run_method`` (trajectory 1, dls, measured
here too). The machine's load average is printed with it: the development machine is shared.

    python -m benchmarks.history [--ticks 100000] [--repeat 7] [--json results/bench_history.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import numpy as np

from shellguide.cli import PAPER_SCENARIOS
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.history import History
from shellguide.sim.runner import run_method

ROOT = Path(__file__).resolve().parent.parent
SHELLS = ("link3", "link5")
NQ = 5


def preallocated(n: int) -> float:
    """Seconds for ``n`` ticks of writes into arrays of ``n`` rows allocated first."""
    row = np.ones(NQ)
    t0 = time.perf_counter()
    q, qdot, t, speed = np.empty((n, NQ)), np.empty((n, NQ)), np.empty(n), np.empty(n)
    flag, count, solve = np.zeros(n, bool), np.zeros(n, np.int64), np.empty(n)
    per = [{s: np.empty(n) for s in SHELLS} for _ in range(5)]
    moves = {s: np.zeros((n, 3)) for s in SHELLS}
    seen = {s: np.empty((n, 3)) for s in SHELLS}
    clamps = {s: np.zeros(n, np.int64) for s in SHELLS}
    names: list[str] = [""] * n
    for k in range(n):
        t[k] = 0.001 * (k + 1)
        q[k] = row
        qdot[k] = row
        speed[k] = 1.0
        for s in SHELLS:
            for series in per:
                series[s][k] = 1.0
            moves[s][k] = row[:3]
            seen[s][k] = row[:3]
            clamps[s][k] = 0
        flag[k], count[k], solve[k] = True, 1, 1e-5
        names[k] = "dls"
    return time.perf_counter() - t0


def grown(n: int) -> float:
    """Seconds for ``n`` ticks of the same writes through :class:`History`."""
    row = np.ones(NQ)
    t0 = time.perf_counter()
    hist = History(n)
    cols = hist.column("t")
    hist.column("q", (NQ,))
    hist.column("qdot", (NQ,))
    hist.column("speed")
    hist.column("flag", dtype=bool, fill=0)
    hist.column("count", dtype=np.int64, fill=0)
    hist.column("solve")
    per = [hist.group(SHELLS) for _ in range(5)]
    moves = hist.group({s: (3,) for s in SHELLS}, fill=0)
    seen = hist.group({s: (3,) for s in SHELLS})
    clamps = hist.group(SHELLS, dtype=np.int64, fill=0)
    names: list[str] = []
    for k in range(n):
        hist.reserve(k)
        cols["t"][k] = 0.001 * (k + 1)
        cols["q"][k] = row
        cols["qdot"][k] = row
        cols["speed"][k] = 1.0
        for s in SHELLS:
            for series in per:
                series[s][k] = 1.0
            moves[s][k] = row[:3]
            seen[s][k] = row[:3]
            clamps[s][k] = 0
        cols["flag"][k], cols["count"][k], cols["solve"][k] = True, 1, 1e-5
        names.append("dls")
    hist.trim(n)
    return time.perf_counter() - t0


def main() -> None:
    """Run the benchmark and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    n = args.ticks
    times: dict[str, list[float]] = {"preallocated": [], "history": []}
    for _ in range(args.repeat):  # interleaved: the machine's load drifts
        times["preallocated"].append(preallocated(n))
        times["history"].append(grown(n))
    ns = {k: 1e9 * statistics.median(v) / n for k, v in times.items()}
    sc = load_scenario(ROOT / "scenarios" / PAPER_SCENARIOS[0])
    tick = [run_method(sc, "dls").wall_time / sc.n_ticks for _ in range(3)]
    tick_ns = 1e9 * statistics.median(tick)
    diff = ns["history"] - ns["preallocated"]
    out = {
        "ticks": n,
        "repeat": args.repeat,
        "load_average": os.getloadavg(),
        "preallocated_ns_per_tick": ns["preallocated"],
        "history_ns_per_tick": ns["history"],
        "difference_ns_per_tick": diff,
        "run_method_ns_per_tick": tick_ns,
        "difference_share_of_tick": diff / tick_ns,
    }
    print(f"load average {out['load_average']}")
    print(f"bookkeeping, pre-allocated  {ns['preallocated']:8.0f} ns/tick")
    print(f"bookkeeping, History        {ns['history']:8.0f} ns/tick")
    print(f"difference                  {diff:8.0f} ns/tick")
    print(f"run_method (traj. 1, dls)   {tick_ns:8.0f} ns/tick  -> {100 * diff / tick_ns:.2f} %")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
