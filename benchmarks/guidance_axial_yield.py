"""Prototype (not shipped): the axial term yields where refusing axial motion costs direction.

    python -m benchmarks.guidance_axial_yield [--pushes 0 90 180 270]

docs/guidance.md section 0 measured that every atlas cell the default loses on psi is one
where the best axial-free motion of the link-3 point is further from the push than DLS's
(:mod:`benchmarks.guidance_atlas_cause`). This prototype multiplies each shell's axial weight by

    f = 1 - smoothstep((s_free - s_all - LOW) / (HIGH - LOW))

with ``s = sin^2`` of the angle between the push ``d`` and the damped least-squares velocity
``v = M (M + mu I)^{-1} d`` (``M = J J^T`` of the point's 3 linear rows, ``mu = 1e-3 tr M``),
``s_free`` with ``J`` restricted to joint velocities without axial velocity
(``J (I - u u^T / (u.u + eps))``, ``u`` the axial row) and ``s_all`` with all of them; the
relative damping's along gain is blended the same way (``f`` times the gain without the axial
component plus ``1 - f`` times the gain with it). Continuous in ``q`` and the readings, and
``f`` does not depend on the axial weight. It prints the atlas targets over the cells with
the given pushes (``sweeps/atlas_paper.yaml``, dls and qp) and trajectories 1-3, with and
without the prototype.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
from numpy.typing import NDArray

from benchmarks.guidance_cases import ROOT
from shellguide.results.dispatch import simulate
from shellguide.scenarios.scenario import RobotMemo, load_scenario, scenario_from_mapping
from shellguide.sim.runner import run_method
from shellguide.sweep.spec import load_sweep
from shellguide.tasks import axial, damping
from shellguide.tasks.shaping import smoothstep

LOW, HIGH = 0.02, 0.1
Array = NDArray[np.float64]


def _sin2(J3: Array, d: Array) -> float:
    M = J3 @ J3.T
    mu = 1e-3 * float(np.trace(M)) + 1e-12
    v = M @ np.linalg.solve(M + mu * np.eye(3), d)
    vv, along = float(v @ v), float(v @ d)
    return (vv - along * along) / (vv + 1e-18)


def yield_factor(task: axial.AxialTask, J_local: Array) -> float:
    """``f`` of the module docstring for this tick (1 where the term is off)."""
    st = task.shell_task
    if not task.terms[0].active or not st.split or task.rows.size != 1:
        return 1.0
    J3 = J_local[:3]
    rows = st.shell.translation_rows
    dd = np.linalg.lstsq(J3[rows].T, st.translation.jacobian[0], rcond=None)[0]
    norm = float(np.linalg.norm(dd))
    if norm == 0.0:
        return 1.0
    d = np.zeros(3)
    d[rows] = dd / norm
    u = J3[int(task.rows[0])]
    eps = 1e-9 * float(np.vdot(J3, J3)) + 1e-18
    P = np.eye(J3.shape[1]) - np.outer(u, u) / (float(u @ u) + eps)
    gap = _sin2(J3 @ P, d) - _sin2(J3, d)
    return 1.0 - smoothstep((gap - LOW) / (HIGH - LOW))


@contextmanager
def patched() -> Iterator[None]:
    """The prototype in effect (AxialTask and RelativeDamping patched) inside the block."""
    factors: dict[str, float] = {}
    update, along = axial.AxialTask.update_from, damping.RelativeDamping._along_gain

    def update_from(self: axial.AxialTask, J_local: Array) -> None:
        update(self, J_local)
        f = factors[self.shell_task.name] = yield_factor(self, J_local)
        if self.terms[0].row_scale is not None:
            self.terms[0].row_scale *= f

    def along_gain(self: damping.RelativeDamping, task: Any, jac: dict[str, Array]) -> float:
        f = factors.get(task.name, 1.0)
        if f >= 1.0 or task.name not in self._axial_rows:
            return along(self, task, jac)
        saved = self._axial_rows.pop(task.name)
        try:
            full = along(self, task, jac)
        finally:
            self._axial_rows[task.name] = saved
        return f * along(self, task, jac) + (1.0 - f) * full

    axial.AxialTask.update_from = update_from  # type: ignore[method-assign]
    damping.RelativeDamping._along_gain = along_gain  # type: ignore[method-assign]
    try:
        yield
    finally:
        axial.AxialTask.update_from = update  # type: ignore[method-assign]
        damping.RelativeDamping._along_gain = along  # type: ignore[method-assign]


def atlas_subset(pushes: Sequence[float]) -> dict[str, float]:
    """The atlas targets over the cells with these pushes (first-stroke psi, deflection)."""
    plan = load_sweep(ROOT / "sweeps" / "atlas_paper.yaml")
    robots: RobotMemo = {}
    cells: dict[str, dict[tuple[float, ...], tuple[float, float]]] = {"dls": {}, "qp": {}}
    for i in range(plan.n_cells):
        cell = plan.cell(i)
        p = cell.params
        if cell.method not in cells or not any(abs(p["push_deg"] - a) < 1e-9 for a in pushes):
            continue
        sc = scenario_from_mapping(cell.mapping, plan.scenario_file, robots=robots)
        s = simulate(sc, cell.method, frames=0).summary
        key = (p["q0.joint2"], p["q0.joint3"], p["push_deg"])
        psi = s["max_psi_first_stroke_deg"]
        cells[cell.method][key] = (np.nan if psi is None else psi, s["mean_deflection_m"])
    keys = sorted(cells["qp"])
    a = np.array([cells["qp"][k] for k in keys], dtype=float)
    b = np.array([cells["dls"][k] for k in keys], dtype=float)
    ok = np.isfinite(a[:, 0]) & np.isfinite(b[:, 0])
    return {
        "cells": float(len(keys)),
        "psi_no_worse_share": float(np.mean(a[ok, 0] <= b[ok, 0] + 1e-9)),
        "qp_psi_median_deg": float(np.median(a[ok, 0])),
        "dls_psi_median_deg": float(np.median(b[ok, 0])),
        "qp_psi_p90_deg": float(np.percentile(a[ok, 0], 90)),
        "dls_psi_p90_deg": float(np.percentile(b[ok, 0], 90)),
        "deflection_no_larger_share": float(np.mean(a[:, 1] <= b[:, 1] + 1e-12)),
    }


def trajectories() -> dict[str, dict[str, float]]:
    """The default QP's trajectory 1-3 summaries (psi, deflection, share at range, jitter)."""
    keys = ("max_psi_moving_deg", "mean_psi_deg", "mean_deflection_m", "share_at_range")
    out = {}
    for k in (1, 2, 3):
        sc = load_scenario(ROOT / "scenarios" / f"paper_trajectory{k}.yaml")
        s = run_method(sc, "qp").summary
        out[f"T{k}"] = {key: s[key] for key in (*keys, "jitter_rad_s")}
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Print both variants as JSON."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.guidance_axial_yield")
    parser.add_argument("--pushes", type=float, nargs="+", default=[0.0, 90.0, 180.0, 270.0])
    args = parser.parse_args(argv)
    result = {"default": {"atlas": atlas_subset(args.pushes), **trajectories()}}
    with patched():
        result["axial_yield"] = {"atlas": atlas_subset(args.pushes), **trajectories()}
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
