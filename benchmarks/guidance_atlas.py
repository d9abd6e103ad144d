"""Issue 20's atlas targets from a sweep's results (``sweeps/atlas_paper.yaml``).

    shellguide sweep sweeps/atlas_paper.yaml --out results/atlas_paper --force
    python -m benchmarks.guidance_atlas results/atlas_paper [--method qp --against dls]

Pairs every cell of ``method`` with the cell of ``against`` at the same pose and push and
prints: the share of cells where ``method``'s first-stroke psi is no worse (within 1e-9 deg),
both medians and 90th percentiles, and the share of cells where its mean deflection is no
larger (targets: >= 90 %, medians and p90 below, >= 90 %).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq

PSI = "max_psi_first_stroke_deg"
DEFLECTION = "mean_deflection_m"


def _cells(path: Path, method: str) -> dict[tuple[Any, ...], dict[str, float]]:
    table = pq.read_table(path / "results.parquet").to_pylist()
    keys = [k for k in table[0] if k.startswith(("q0.", "push"))]
    out = {}
    for row in table:
        if row.get("method") == method:
            out[tuple(row[k] for k in keys)] = {PSI: row[PSI], DEFLECTION: row[DEFLECTION]}
    return out


def compare(path: Path, method: str = "qp", against: str = "dls") -> dict[str, float]:
    """The atlas targets' numbers for ``method`` against ``against``."""
    a, b = _cells(path, method), _cells(path, against)
    common = sorted(set(a) & set(b))
    psi_a = np.array([a[k][PSI] for k in common], dtype=float)
    psi_b = np.array([b[k][PSI] for k in common], dtype=float)
    def_a = np.array([a[k][DEFLECTION] for k in common], dtype=float)
    def_b = np.array([b[k][DEFLECTION] for k in common], dtype=float)
    # psi is undefined (NaN) in a cell where the link never moves fast enough: such a cell
    # counts for neither the share nor the percentiles.
    both = np.isfinite(psi_a) & np.isfinite(psi_b)
    return {
        "cells": float(len(common)),
        "cells_with_psi": float(np.sum(both)),
        "psi_no_worse_share": float(np.mean(psi_a[both] <= psi_b[both] + 1e-9)),
        f"{method}_psi_median_deg": float(np.median(psi_a[both])),
        f"{against}_psi_median_deg": float(np.median(psi_b[both])),
        f"{method}_psi_p90_deg": float(np.percentile(psi_a[both], 90)),
        f"{against}_psi_p90_deg": float(np.percentile(psi_b[both], 90)),
        "deflection_no_larger_share": float(np.mean(def_a <= def_b + 1e-12)),
        f"{method}_deflection_mean_m": float(np.mean(def_a)),
        f"{against}_deflection_mean_m": float(np.mean(def_b)),
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Print the comparison as JSON."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.guidance_atlas")
    parser.add_argument("results", type=Path)
    parser.add_argument("--method", default="qp")
    parser.add_argument("--against", default="dls")
    args = parser.parse_args(argv)
    print(json.dumps(compare(args.results, args.method, args.against), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
