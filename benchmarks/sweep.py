"""Sweep throughput benchmark: ``python -m benchmarks.sweep`` (``make bench-sweep``).

Runs the paper atlas sweep (``sweeps/atlas_paper.yaml``: 1,008 cells of 0.5 s runs on the
paper's robot, closed forms and the QP) through :func:`shellguide.sweep.engine.execute`, in
one process, interleaving the configurations ``--repeats`` times:

1. ``in-process``: ``workers=0``, no Dask (the baseline: what one core does alone);
2. ``1 worker`` and ``2 workers``: a Dask ``LocalCluster`` of single-threaded processes,
   wall time including the cluster's start and the final Parquet table.

Reported: wall time (median over repeats), cells per second, cells per second per core, the
1 -> 2 worker speed-up (ratio of the medians), the workers' busy share (sum of the cells'
run times / (wall x workers): below 1 when the workers wait), cells per CPU-second (the
process CPU time of the cells: less sensitive to other load than wall time) and the load
average before and after each run (the machine is shared: a load above its cores spoils the
scaling measure). Every table is checked bit-identical to the first.
Results: a table on stdout, everything in a JSON file (``--json``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from shellguide import __version__
from shellguide.sweep import store
from shellguide.sweep.engine import ExecOptions, execute
from shellguide.sweep.spec import load_sweep

ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "sweeps" / "atlas_paper.yaml"
CONFIGS: dict[str, ExecOptions] = {
    "in-process": ExecOptions(workers=0, progress=False),
    "1 worker": ExecOptions(workers=1, progress=False),
    "2 workers": ExecOptions(workers=2, progress=False),
}


def _load() -> float:
    return os.getloadavg()[0]


def run_once(sweep: Path, n_cells: int | None, opts: ExecOptions) -> dict[str, Any]:
    """One sweep into a fresh directory; wall time, busy share, table digest."""
    plan = load_sweep(sweep)
    todo = list(range(plan.n_cells if n_cells is None else min(n_cells, plan.n_cells)))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        load0 = _load()
        t0 = time.perf_counter()
        store.start(out, plan, __version__)
        stats = execute(plan, todo, store.PartWriter(out), opts)
        store.consolidate(out, plan)
        wall = time.perf_counter() - t0
        digest = hashlib.sha256((out / store.RESULTS).read_bytes()).hexdigest()
        timing = pq.read_table(out / store.TIMING)
        busy = sum(timing.column("cell_time_s").to_pylist())
        cpu = sum(timing.column("cpu_time_s").to_pylist())
        errors = pq.read_table(out / store.RESULTS).column("error").to_pylist()
    workers = max(stats.workers, 1)
    return {
        "cells": len(todo),
        "wall_s": wall,
        "cells_per_s": len(todo) / wall,
        "cells_per_s_per_core": len(todo) / wall / workers,
        "busy_share": busy / (wall * workers),
        "cell_mean_s": busy / len(todo),
        "cell_cpu_mean_s": cpu / len(todo),
        "cells_per_cpu_s": len(todo) / cpu,
        "workers": workers,
        "errors": sum(e is not None for e in errors),
        "load_before": load0,
        "load_after": _load(),
        "sha256": digest,
    }


def main(argv: list[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", type=Path, default=SWEEP)
    parser.add_argument("--cells", type=int, default=None, help="first N cells (default all)")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    runs: dict[str, list[dict[str, Any]]] = {name: [] for name in args.configs}
    for r in range(args.repeats):
        for name in args.configs:
            res = run_once(args.sweep, args.cells, CONFIGS[name])
            runs[name].append(res)
            print(
                f"[{r + 1}/{args.repeats}] {name:>10}: {res['cells']} cells in "
                f"{res['wall_s']:.1f} s, {res['cells_per_s']:.2f} cells/s, busy "
                f"{res['busy_share']:.0%}, load {res['load_before']:.1f} -> "
                f"{res['load_after']:.1f}",
                flush=True,
            )
    digests = {res["sha256"] for rs in runs.values() for res in rs}
    med = {n: statistics.median(x["wall_s"] for x in rs) for n, rs in runs.items()}
    summary: dict[str, Any] = {"median_wall_s": med, "identical_tables": len(digests) == 1}
    if "1 worker" in med and "2 workers" in med:
        summary["speedup_1_to_2"] = med["1 worker"] / med["2 workers"]
    print(
        "\n| configuration | cells | median wall (s) | cells/s | cells/s/core | busy "
        "| cells per CPU-s |"
    )
    print("|---|---|---|---|---|---|---|")
    for n, rs in runs.items():
        cells = rs[0]["cells"]
        w = rs[0]["workers"]
        busy = statistics.median(x["busy_share"] for x in rs)
        per_cpu = statistics.median(x["cells_per_cpu_s"] for x in rs)
        print(
            f"| {n} | {cells} | {med[n]:.1f} | {cells / med[n]:.2f} | "
            f"{cells / med[n] / w:.2f} | {busy:.0%} | {per_cpu:.2f} |"
        )
    if "speedup_1_to_2" in summary:
        print(f"\nspeed-up 1 -> 2 workers: {summary['speedup_1_to_2']:.2f}x")
    print(f"tables bit-identical across runs: {summary['identical_tables']}")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        meta = {
            "python": sys.version.split()[0],
            "machine": platform.machine(),
            "cpus": os.cpu_count(),
            "shellguide": __version__,
            "sweep": str(args.sweep),
        }
        args.json.write_text(json.dumps({"meta": meta, "runs": runs, **summary}, indent=2))
    return 0 if summary["identical_tables"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
