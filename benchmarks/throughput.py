"""Closed-loop simulation throughput and the scaling of the tick with joints and shells."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import shellguide as sg
from benchmarks.accuracy import DEFAULT_BACKEND
from benchmarks.baselines import MinkTick
from benchmarks.cases import controller_case, library_case, run_interleaved, summarise
from benchmarks.scenarios import TABLE3, chain_config, record

__all__ = ["scaling", "simulation_throughput"]


def simulation_throughput() -> list[dict[str, Any]]:
    """Ticks per second of ``shellguide reproduce``'s simulation: every method of the three
    Table 3 scenarios (``scenarios/paper_trajectory{1,2,3}.yaml``) through
    :func:`shellguide.sim.runner.run_method` (eqs. 30-33 person model, ``Controller.step``,
    integration, per-tick metrics), without writing files."""
    from shellguide.scenarios.scenario import load_scenario
    from shellguide.sim.runner import run_method

    root = Path(__file__).resolve().parent.parent / "scenarios"
    rows = []
    for k in (1, 2, 3):
        scenario = load_scenario(root / f"paper_trajectory{k}.yaml")
        dt = float(scenario.spec.dt)
        for method in scenario.methods:
            t0 = time.perf_counter()
            result = run_method(scenario, method)
            elapsed = time.perf_counter() - t0
            n = len(result.t)
            rows.append(
                {
                    "trajectory": f"trajectory{k}",
                    "solver": method,
                    "ticks": n,
                    "ticks_per_s": n / elapsed,
                    "realtime_factor": n * dt / elapsed,
                }
            )
    return rows


# ---------------------------------------------------------------- scaling
def scaling(
    n_ticks: int,
    warmup: int,
    joints: Sequence[int],
    shells: Sequence[int],
    shell_chain: int,
    with_mink: bool,
) -> list[dict[str, Any]]:
    """Tick time against the number of joints (2 shells) and of shells (on one chain)."""
    rows: list[dict[str, Any]] = []
    configs = [(n, 2, "joints") for n in joints] + [(shell_chain, s, "shells") for s in shells]
    for n_joints, n_shells, axis in configs:
        robot = sg.robot_from_config(chain_config(n_joints, n_shells))
        rec = record(robot, f"chain{n_joints}", *TABLE3["trajectory2"], n_ticks + warmup)
        cases = [
            controller_case(f"qp/{DEFAULT_BACKEND}", robot, rec),
            controller_case("dls", robot, rec, solver="dls"),
        ]
        if with_mink:
            cases.append(library_case(MinkTick(robot), rec))
        run_interleaved(cases, n_ticks, warmup)
        for s in summarise(cases, "dls", "mink.solve_ik" if with_mink else None):
            rows.append({"axis": axis, "joints": n_joints, "shells": n_shells, **s})
    return rows
