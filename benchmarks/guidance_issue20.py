"""Issue 20's targets in one table: DLS, SNS, the least-squares QP, today's and the new default.

    python -m benchmarks.guidance_study --issue20 [--physics] [--atlas results/atlas_paper] \
        --json results/guidance_issue20.json

Rows (every number measured in the same run; docs/guidance.md section 0):

* trajectories 1-3 (``scenarios/paper_trajectory{1,2,3}.yaml``): max psi moving, mean psi,
  mean deflection, share at range, ``jitter_rad_s``;
* trajectory 1 with white reading noise of 1 % of the range: ``jitter_rad_s``;
* the two-shell case with the link-5 shell resting near its deadband: ``jitter_rad_s``;
* the shipped URDF arms (UR5, iiwa7, Panda with ``tip_link``): free delivery, psi, the
  forearm's axial slide;
* the safety soak's two-hand guidance: largest shell offset;
* stopping time after the person lets go;
* ``--physics``: mean hand force on trajectories 1-3 with the sleeves' mass at 0.5, 1, 2 x;
* the tick cost of each method over today's default QP, interleaved in the same run;
* ``--atlas``: the paper atlas's four targets (:mod:`benchmarks.guidance_atlas`).

:func:`checks` turns them into one row per target of issue 20, met or missed.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import shellguide as sg
from benchmarks.guidance_cases import near_deadband_jitter
from benchmarks.guidance_targets import (
    noisy_jitter,
    physics_forces,
    soak_offsets,
    stopping_time,
    tick_cost,
    urdf_arms,
)
from shellguide.scenarios.scenario import Scenario
from shellguide.sim.runner import run_method

#: Today's default before issue 20: absolute damping, no low-pass, no yield, axial weight 30.
PREVIOUS: dict[str, Any] = {
    "relative_damping": 0.0,
    "reading_time_constant": 0.0,
    "shell_yield": 0.0,
}
PREVIOUS_AXIAL = 30.0
#: (row label, scenario method, ControllerConfig overrides) of the compared methods.
METHODS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("dls", "dls", {}),
    ("sns", "sns", {}),
    ("qp_least_squares", "qp_least_squares", {}),
    ("qp_previous", "qp", PREVIOUS),
    ("qp", "qp", {}),
)
TRAJECTORY_KEYS = (
    "max_psi_moving_deg",
    "mean_psi_deg",
    "mean_deflection_m",
    "share_at_range",
    "jitter_rad_s",
)


def _overrides(robot: sg.Robot, label: str, over: dict[str, Any]) -> dict[str, Any]:
    if label != "qp_previous":
        return over
    return {**over, "weights": {s: {"axial": PREVIOUS_AXIAL} for s in robot.shells}}


def _config(
    scenario: Scenario, label: str, method: str, over: dict[str, Any]
) -> sg.ControllerConfig:
    return replace(scenario.method(method), **_overrides(scenario.robot, label, over))


def _factory(
    label: str, method: str, over: dict[str, Any], base: Scenario
) -> Callable[[sg.Robot], sg.Controller]:
    cfg = base.method(method)

    def make(robot: sg.Robot) -> sg.Controller:
        return sg.Controller(robot, config=replace(cfg, **_overrides(robot, label, over)))

    return make


def measure(scenarios: dict[str, Scenario], physics: bool = False) -> dict[str, dict[str, Any]]:
    """``{method label: {row: value}}`` for every row of the module docstring."""
    first = next(iter(scenarios.values()))
    out: dict[str, dict[str, Any]] = {}
    baseline = _factory("qp_previous", "qp", PREVIOUS, first)
    for label, method, over in METHODS:
        row: dict[str, Any] = {}
        for name, sc in scenarios.items():
            ctrl = sg.Controller(sc.robot, config=_config(sc, label, method, over))
            summary = run_method(sc, method, controller=ctrl).summary
            for key in TRAJECTORY_KEYS:
                row[f"{name}.{key}"] = summary.get(key)
        make = _factory(label, method, over, first)
        t1 = scenarios["paper_trajectory1"]
        row["noise_1pct_jitter_rad_s"] = _noisy(t1, label, method, over)
        row["near_deadband_jitter_rad_s"] = near_deadband_jitter(make)
        for arm, values in urdf_arms(make).items():
            for key, value in values.items():
                row[f"{arm}.{key}"] = value
        offsets = soak_offsets(_soak_overrides(first.robot, label, method, over))
        row["soak_max_offset_m"] = max(offsets.values())
        row["stopping_time_s"] = stopping_time(make)
        if physics:
            for name, sc in scenarios.items():
                for mass in (0.5, 1.0, 2.0):
                    if label in ("qp_previous",) and mass != 1.0:
                        continue
                    f = physics_forces(_with_method(sc, label, method, over), method, mass)
                    row[f"{name}.force_mass{mass}_n"] = f["hand_force_mean_n"]
                    row[f"{name}.physics_jitter_mass{mass}_rad_s"] = f["jitter_rad_s"]
        row["tick_cost_vs_previous"] = tick_cost(make, baseline)
        out[label] = row
        print(f"  issue 20: {label}", file=sys.stderr)
    return out


def _noisy(scenario: Scenario, label: str, method: str, over: dict[str, Any]) -> float:
    return noisy_jitter(_with_method(scenario, label, method, over), method)


def _with_method(sc: Scenario, label: str, method: str, over: dict[str, Any]) -> Scenario:
    """``sc`` with ``method``'s configuration replaced by the row's."""
    configs = dict(sc.configs)
    configs[method] = _config(sc, label, method, over)
    return replace(sc, configs=configs)


def _soak_overrides(
    robot: sg.Robot, label: str, method: str, over: dict[str, Any]
) -> dict[str, Any]:
    solver = {"dls": {"solver": "dls"}, "sns": {"solver": "sns"}}.get(method, {})
    if method == "qp_least_squares":
        solver = {"objective": "least_squares"}
    return {**solver, **_overrides(robot, label, over)}


def checks(
    table: dict[str, dict[str, Any]], atlas: dict[str, float] | None = None
) -> list[tuple[str, float, float, bool]]:
    """Issue 20's targets for the new default: ``(target, measured, bound, met)``; with
    ``atlas`` (:func:`benchmarks.guidance_atlas.compare` of a ``[dls, qp]`` sweep of
    ``sweeps/atlas_paper.yaml``) its four targets too. An "at least" target is negated."""
    qp, dls = table["qp"], table["dls"]
    t = "paper_trajectory"
    rows: list[tuple[str, float, float]] = [
        ("T1 max psi moving [deg]", qp[f"{t}1.max_psi_moving_deg"], 2.0),
        ("T1 mean psi [deg]", qp[f"{t}1.mean_psi_deg"], 0.5),
        ("T1 mean deflection [m]", qp[f"{t}1.mean_deflection_m"], dls[f"{t}1.mean_deflection_m"]),
        ("T1 share at range", qp[f"{t}1.share_at_range"], 0.0),
        ("T2 max psi moving [deg]", qp[f"{t}2.max_psi_moving_deg"], 5.0),
        ("T2 mean psi [deg]", qp[f"{t}2.mean_psi_deg"], 1.0),
        ("T2 mean deflection [m]", qp[f"{t}2.mean_deflection_m"], dls[f"{t}2.mean_deflection_m"]),
        ("T2 share at range", qp[f"{t}2.share_at_range"], dls[f"{t}2.share_at_range"] + 0.02),
        (
            "T3 max psi moving [deg]",
            qp[f"{t}3.max_psi_moving_deg"],
            dls[f"{t}3.max_psi_moving_deg"],
        ),
        ("T3 mean psi [deg]", qp[f"{t}3.mean_psi_deg"], dls[f"{t}3.mean_psi_deg"]),
        (
            "T3 mean deflection [m]",
            qp[f"{t}3.mean_deflection_m"],
            dls[f"{t}3.mean_deflection_m"] + 3e-4,
        ),
        ("T3 share at range", qp[f"{t}3.share_at_range"], dls[f"{t}3.share_at_range"] + 0.01),
        ("T1 jitter [rad/s]", qp[f"{t}1.jitter_rad_s"], 0.015),
        ("T2 jitter [rad/s]", qp[f"{t}2.jitter_rad_s"], 0.015),
        ("T3 jitter [rad/s]", qp[f"{t}3.jitter_rad_s"], dls[f"{t}3.jitter_rad_s"]),
        ("near-deadband jitter [rad/s]", qp["near_deadband_jitter_rad_s"], 0.015),
        ("T1 1 % noise jitter [rad/s]", qp["noise_1pct_jitter_rad_s"], 0.020),
        ("soak max offset [m]", qp["soak_max_offset_m"], 0.025),
        ("stopping time [s]", qp["stopping_time_s"], 1.5 * dls["stopping_time_s"]),
        ("tick cost / previous default", qp["tick_cost_vs_previous"], 1.1),
    ]
    for arm in ("ur5", "iiwa7", "panda"):
        rows.append((f"{arm} delivery (at least)", -qp[f"{arm}.delivery"], -0.7))
        rows.append((f"{arm} psi [deg]", qp[f"{arm}.psi_deg"], 5.0))
        rows.append((f"{arm} axial slide", qp[f"{arm}.axial_slide"], 0.02))
    if atlas is not None:
        rows += [
            ("atlas psi no worse than DLS, share (at least)", -atlas["psi_no_worse_share"], -0.9),
            ("atlas psi median [deg]", atlas["qp_psi_median_deg"], atlas["dls_psi_median_deg"]),
            ("atlas psi p90 [deg]", atlas["qp_psi_p90_deg"], atlas["dls_psi_p90_deg"]),
            (
                "atlas deflection no larger, share (at least)",
                -atlas["deflection_no_larger_share"],
                -0.9,
            ),
        ]
    for key in [k for k in qp if ".force_mass" in k]:  # against DLS at the same sleeve mass
        rows.append((f"{key} [N]", qp[key], dls[key]))
    return [(name, value, bound, value <= bound) for name, value, bound in rows]
