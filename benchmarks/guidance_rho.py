"""The relative damping's curve: the targets one value of ``rho`` trades (issue 20).

    python -m benchmarks.guidance_rho [--rho 0.1 0.2 0.3 0.33 0.36 0.45]

Per ``rho`` (everything else the default QP): the free delivery on the shipped URDF arms,
the share at range on trajectories 1-3, the two-hand soak's largest offset, the stopping time
after letting go and trajectory 1's jitter with 1 % reading noise (the functions of
:mod:`benchmarks.guidance_targets`, the rows of ``guidance_study --issue20``).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import shellguide as sg
from benchmarks.guidance_cases import ROOT
from benchmarks.guidance_targets import noisy_jitter, soak_offsets, stopping_time, urdf_arms
from shellguide.scenarios.scenario import Scenario, load_scenario
from shellguide.sim.runner import run_method


def _with_rho(sc: Scenario, rho: float) -> Scenario:
    configs = dict(sc.configs)
    configs["qp"] = replace(configs["qp"], relative_damping=rho)
    return replace(sc, configs=configs)


def measure(rho: float) -> dict[str, Any]:
    """One row of the curve (module docstring)."""
    row: dict[str, Any] = {"rho": rho}
    for k in (1, 2, 3):
        sc = _with_rho(load_scenario(ROOT / "scenarios" / f"paper_trajectory{k}.yaml"), rho)
        row[f"T{k}.share_at_range"] = run_method(sc, "qp").summary["share_at_range"]
        if k == 1:
            row["noise_1pct_jitter_rad_s"] = noisy_jitter(sc, "qp")

    def make(robot: sg.Robot) -> sg.Controller:
        return sg.Controller(robot, relative_damping=rho)

    row["delivery"] = {arm: v["delivery"] for arm, v in urdf_arms(make).items()}
    row["soak_max_offset_m"] = max(soak_offsets({"relative_damping": rho}).values())
    row["stopping_time_s"] = stopping_time(make)
    return row


def main(argv: Sequence[str] | None = None) -> int:
    """Print one JSON row per value."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.guidance_rho")
    parser.add_argument("--rho", type=float, nargs="+", default=[0.1, 0.2, 0.3, 0.33, 0.36, 0.45])
    args = parser.parse_args(argv)
    for rho in args.rho:
        print(json.dumps(measure(rho)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
