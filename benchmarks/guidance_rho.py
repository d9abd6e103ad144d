"""The relative damping's curve: the targets one value of ``rho`` trades (issue 20).

    python -m benchmarks.guidance_rho [--rho 0.1 0.2 0.3 0.33 0.36 0.45]
    python -m benchmarks.guidance_rho --rho 0.1 --braking 0.1 0.2   # the braking prototype

Per ``rho`` (everything else the default QP): the free delivery on the shipped URDF arms,
the share at range on trajectories 1-3, the two-hand soak's largest offset, the stopping time
after letting go and trajectory 1's jitter with 1 % reading noise (the functions of
:mod:`benchmarks.guidance_targets`, the rows of ``guidance_study --issue20``).

``--braking T_b`` (a prototype, not shipped): ``rho`` rises with the joints' speed against
their braking capacity, ``rho_eff = rho + (0.45 - rho) smoothstep(max_j |qdot_prev_j| /
(a_j T_b))`` (``a_j`` joint ``j``'s acceleration limit; the previous tick's command), so a
push from rest is answered at ``0.25 / (0.25 + rho)`` and a link moving faster than it can
shed in ``T_b`` at the default's 0.45.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import replace
from typing import Any

import numpy as np

import shellguide as sg
from benchmarks.guidance_cases import ROOT
from benchmarks.guidance_targets import noisy_jitter, soak_offsets, stopping_time, urdf_arms
from shellguide.scenarios.scenario import Scenario, load_scenario
from shellguide.sim.runner import run_method
from shellguide.tasks import damping
from shellguide.tasks.shaping import smoothstep
from shellguide.tasks.task import TickContext

#: The paper robot's acceleration limits (rad/s^2), which every measured case here uses.
PAPER_ACCELERATION = np.array([22.0, 22.0, 54.0, 54.0, 60.0])
RHO_HIGH = 0.45


@contextmanager
def braking(horizon: float, limits: np.ndarray = PAPER_ACCELERATION) -> Iterator[None]:
    """The braking prototype (module docstring) in effect inside the block."""
    update = damping.RelativeDamping.update

    def braking_update(self: damping.RelativeDamping, ctx: TickContext) -> None:
        rho = getattr(self, "rho_rest", None)
        if rho is None:
            rho = self.rho_rest = self.rho
        qd = np.abs(ctx.qdot_prev)
        h = float(np.max(qd / (limits[: qd.size] * horizon))) if qd.size == limits.size else 0.0
        # the along gain's Woodbury step uses ``self.rho``: the effective value
        self.rho = rho + (RHO_HIGH - rho) * smoothstep(h)
        self.value = self.rho * self.scale(ctx.jacobians)

    damping.RelativeDamping.update = braking_update  # type: ignore[method-assign]
    try:
        yield
    finally:
        damping.RelativeDamping.update = update  # type: ignore[method-assign]


def _with_rho(sc: Scenario, rho: float) -> Scenario:
    configs = dict(sc.configs)
    configs["qp"] = replace(configs["qp"], relative_damping=rho)
    return replace(sc, configs=configs)


def measure(rho: float) -> dict[str, Any]:
    """One row of the curve (module docstring)."""
    row: dict[str, Any] = {"rho": rho}
    for k in (1, 2, 3):
        sc = _with_rho(load_scenario(ROOT / "scenarios" / f"paper_trajectory{k}.yaml"), rho)
        s = run_method(sc, "qp").summary
        row[f"T{k}.share_at_range"] = s["share_at_range"]
        row[f"T{k}.mean_deflection_m"] = s["mean_deflection_m"]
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
    parser.add_argument("--braking", type=float, nargs="*", default=[], help="T_b values (s)")
    args = parser.parse_args(argv)
    for rho in args.rho:
        if not args.braking:
            print(json.dumps(measure(rho)), flush=True)
        for horizon in args.braking:
            with braking(horizon):
                print(json.dumps({"braking_s": horizon, **measure(rho)}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
