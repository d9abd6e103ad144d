"""The rate (lead) lead of docs/guidance.md, measured with reading noise (issue 20; not shipped).

    python -m benchmarks.guidance_lead [--rho 0.1]

The readings the controller uses become ``y + T_d z``: ``y`` the default 5 ms low-pass of the
reading, ``z`` the rate of ``y`` (``(y_k - y_{k-1}) / dt``) low-passed again with ``tau_d``
(``0``: unfiltered). Per ``(T_d, tau_d)`` at relative damping ``rho``: trajectories 1-3
(max psi moving, mean psi, mean deflection, share at range, ``jitter_rad_s``) and
``jitter_rad_s`` on trajectory 1 with white reading noise of 1 % of the range (the issue's
noise case, :func:`benchmarks.guidance_targets.noisy_jitter`'s noise).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import shellguide as sg
from benchmarks.guidance_targets import _NoisyController
from shellguide.control.reading_filter import ReadingFilter
from shellguide.scenarios.scenario import Scenario, load_scenario
from shellguide.sim.runner import run_method

ROOT = Path(__file__).resolve().parent.parent
#: ``(T_d, tau_d)`` in seconds: the lead's time and its rate's own low-pass.
SETTINGS = ((0.0, 0.0), (0.01, 0.0), (0.02, 0.0), (0.05, 0.0), (0.05, 0.01), (0.05, 0.02),
            (0.05, 0.05), (0.1, 0.05))  # fmt: skip


class LeadFilter(ReadingFilter):
    """The default low-pass followed by ``y + T_d z`` (module docstring)."""

    def __init__(self, base: ReadingFilter, lead: float, rate_time_constant: float) -> None:
        super().__init__(base._sizes.items(), base.time_constant)
        self.lead = lead
        self.rate_time_constant = rate_time_constant
        self._rate: dict[str, list[float]] = {}

    def reset(self) -> None:
        """Both states back to neutral."""
        super().reset()
        self._rate.clear()

    def apply(self, readings: dict[str, list[float] | None], dt: float) -> None:
        """Low-pass, then add ``T_d`` times the (filtered) rate of the low-passed reading."""
        before = {n: list(self._state.get(n, [0.0] * len(v))) for n, v in readings.items() if v}
        super().apply(readings, dt)
        b = -math.expm1(-dt / self.rate_time_constant) if self.rate_time_constant else 1.0
        for name, y in readings.items():
            if y is None:
                self._rate.pop(name, None)
                continue
            z = self._rate.setdefault(name, [0.0] * len(y))
            prev = before[name]
            for k in range(len(y)):
                z[k] += b * ((y[k] - prev[k]) / dt - z[k])
            readings[name] = [y[k] + self.lead * z[k] for k in range(len(y))]


def _with_lead(ctrl: sg.Controller, lead: float, tau_d: float) -> sg.Controller:
    ctrl.reading_filter = LeadFilter(ctrl.reading_filter, lead, tau_d)
    return ctrl


def measure(
    scenarios: dict[str, Scenario], rho: float, lead: float, tau_d: float
) -> dict[str, Any]:
    """One setting's row (module docstring)."""
    row: dict[str, Any] = {"rho": rho, "lead_s": lead, "rate_time_constant_s": tau_d}
    for name, sc in scenarios.items():
        cfg = replace(sc.method("qp"), relative_damping=rho)
        ctrl = _with_lead(sg.Controller(sc.robot, config=cfg), lead, tau_d)
        s = run_method(sc, "qp", controller=ctrl).summary
        for key in ("max_psi_moving_deg", "mean_psi_deg", "mean_deflection_m"):
            row[f"{name}.{key}"] = s[key]
        row[f"{name}.share_at_range"] = s["share_at_range"]
        row[f"{name}.jitter_rad_s"] = s["jitter_rad_s"]
    t1 = scenarios["paper_trajectory1"]
    cfg = replace(t1.method("qp"), relative_damping=rho)
    sigma = 0.01 * next(iter(t1.robot.shells.values())).range_translation
    noisy = _with_lead(_NoisyController(t1.robot, config=cfg, sigma=sigma), lead, tau_d)
    row["noise_1pct_jitter_rad_s"] = run_method(t1, "qp", controller=noisy).summary["jitter_rad_s"]
    return row


def main(argv: Sequence[str] | None = None) -> int:
    """Print one JSON row per setting."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.guidance_lead")
    parser.add_argument("--rho", type=float, default=0.1)
    args = parser.parse_args(argv)
    scenarios = {
        f"paper_trajectory{k}": load_scenario(ROOT / "scenarios" / f"paper_trajectory{k}.yaml")
        for k in (1, 2, 3)
    }
    for lead, tau_d in SETTINGS:
        print(json.dumps(measure(scenarios, args.rho, lead, tau_d)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
