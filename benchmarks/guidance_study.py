"""Issue 10's measurements: the targets table and the direction/tracking trade-off plot.

    python -m benchmarks.guidance_study --json results/guidance_study.json \\
        --plot docs/figures/guidance_tradeoff.png

1. **Targets** on the shipped ``scenarios/paper_trajectory{1,2,3}.yaml``: every method that
   ``shellguide reproduce`` compares (their summaries: ``max_psi_moving_deg``,
   ``max_psi_deg``, ``mean_psi_deg``, ``mean_deflection_m``, ``share_at_range``,
   ``jitter_rad_s``), with the default QP's values against issue 10's targets (relative
   ones against DLS of the same run).
2. **Continuity and axial motion** (:mod:`benchmarks.guidance_cases`): ``jitter_rad_s`` with
   a shell resting near its deadband, ``|delta qdot| / |delta reading|`` at the deadband and
   its largest value over the ramp beyond, and the 7-DOF arm's forearm axial/along ratio.
3. **Trade-off**: one point per setting (damping for DLS, the variably damped SVD, SNS and the
   least-squares QP; the along weight for the default QP, with and without the axial term),
   psi against the mean deflection of the pushed shell, per trajectory.

Not part of ``make test`` (a few minutes on the 2-core machine).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

import shellguide as sg
from benchmarks.guidance_atlas import compare as atlas_compare
from benchmarks.guidance_cases import axial_ratio, deadband_slope, near_deadband_jitter
from benchmarks.guidance_issue20 import checks as issue20_checks
from benchmarks.guidance_issue20 import measure as issue20_measure
from benchmarks.guidance_plot import plot_tradeoff
from shellguide.scenarios.scenario import Scenario, load_scenario
from shellguide.sim.runner import run_method

ROOT = Path(__file__).resolve().parent.parent
TRAJECTORIES = ("paper_trajectory1", "paper_trajectory2", "paper_trajectory3")
KEYS = (
    "max_psi_moving_deg",
    "max_psi_deg",
    "mean_psi_deg",
    "mean_deflection_m",
    "share_at_range",
    "jitter_rad_s",
)
#: Offsets (m) beyond the deadband where the slope is measured: 0 and across the 1 mm ramp.
SLOPE_OFFSETS = [0.0, *np.arange(0.05e-3, 2.05e-3, 0.1e-3).tolist()]


def _summary(scenario: Scenario, method: str, cfg: sg.ControllerConfig) -> dict[str, Any]:
    run = run_method(scenario, method, controller=sg.Controller(scenario.robot, config=cfg))
    return {k: run.summary.get(k) for k in KEYS}


def targets(scenarios: dict[str, Scenario]) -> dict[str, dict[str, dict[str, Any]]]:
    """``{trajectory: {method: summary subset}}`` for every shipped method."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for name, sc in scenarios.items():
        out[name] = {m: _summary(sc, m, sc.method(m)) for m in sc.methods}
        print(f"  {name}: {', '.join(sc.methods)}", file=sys.stderr)
    return out


def check_targets(table: dict[str, dict[str, dict[str, Any]]]) -> list[dict[str, Any]]:
    """Issue 10's trajectory targets for the default QP: rows of (trajectory, metric,
    measured, target, met)."""
    rows = []
    for traj, methods in table.items():
        qp, dls = methods["qp"], methods["dls"]
        checks = (
            ("max_psi_moving_deg", qp["max_psi_moving_deg"], 15.0),
            ("max_psi_deg", qp["max_psi_deg"], 30.0),
            ("mean_psi_deg", qp["mean_psi_deg"], dls["mean_psi_deg"]),
            ("mean_deflection_m", qp["mean_deflection_m"], 1.25 * dls["mean_deflection_m"]),
            ("share_at_range", qp["share_at_range"], dls["share_at_range"] + 0.05),
        )
        for metric, value, bound in checks:
            rows.append(
                {
                    "trajectory": traj,
                    "metric": metric,
                    "measured": value,
                    "target_at_most": bound,
                    "met": value is not None and value <= bound,
                }
            )
    return rows


def _factories() -> dict[str, Callable[[sg.Robot], sg.Controller]]:
    return {
        "dls": lambda r: sg.Controller(r, solver="dls"),
        "sns": lambda r: sg.Controller(r, solver="sns"),
        "qp_least_squares": lambda r: sg.Controller(r, objective="least_squares"),
        "qp": lambda r: sg.Controller(r),
    }


def cases() -> dict[str, dict[str, float]]:
    """Continuity and axial numbers per method."""
    out: dict[str, dict[str, float]] = {}
    for name, make in _factories().items():
        slopes = deadband_slope(make, SLOPE_OFFSETS)
        along, axial = axial_ratio(make)
        out[name] = {
            "near_deadband_jitter_rad_s": near_deadband_jitter(make),
            "near_deadband_jitter_noisy_rad_s": near_deadband_jitter(make, noise=0.02),
            "slope_at_deadband": slopes[0],
            "slope_max_over_ramp": max(slopes),
            "slope_max_offset_m": SLOPE_OFFSETS[int(np.argmax(slopes))],
            "axial_along_m": along,
            "axial_axial_m": axial,
            "axial_ratio": axial / abs(along),
        }
        print(f"  cases: {name}", file=sys.stderr)
    return out


def settings(robot: sg.Robot) -> list[tuple[str, str, dict[str, Any]]]:
    """``(plot label, scenario method, ControllerConfig overrides)`` of the sweep."""
    out: list[tuple[str, str, dict[str, Any]]] = []
    for damping in (0.03, 0.1, 0.3, 1.0):
        for method in ("dls", "variable_damping_svd", "sns", "qp_least_squares"):
            out.append((method, method, {"damping": damping}))
    out.append(("jacobian_transpose", "jacobian_transpose", {}))
    for along in (1.0, 0.75, 0.5, 0.25, 0.1, 0.03):
        weights = {s: {"along": along} for s in robot.shells}
        out.append(("qp (direction, axial)", "qp", {"weights": weights}))
        if along in (1.0, 0.5, 0.25, 0.1):
            out.append(("qp (direction, no axial)", "qp", {"weights": weights, "axial": False}))
    return out


def sweep(scenarios: dict[str, Scenario]) -> list[dict[str, Any]]:
    """One row per setting: the summary subset on every trajectory."""
    robot = next(iter(scenarios.values())).robot
    rows = []
    for label, method, over in settings(robot):
        row: dict[str, Any] = {"method": label, "setting": _plain(over)}
        for name, sc in scenarios.items():
            row[name] = _summary(sc, method, replace(sc.method(method), **over))
        rows.append(row)
        print(f"  sweep: {label} {row['setting']}", file=sys.stderr)
    return rows


def _plain(over: dict[str, Any]) -> dict[str, Any]:
    """The setting as the plot/JSON label: the along weight instead of the weights map."""
    out = {k: v for k, v in over.items() if k != "weights"}
    if "weights" in over:
        out["along"] = next(iter(over["weights"].values()))["along"]
    return out


def _fmt(v: Any) -> str:
    return "n/a" if v is None else f"{v:.4g}"


def main(argv: Sequence[str] | None = None) -> int:
    """Run everything; print the targets, write the JSON and the plot."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.guidance_study")
    parser.add_argument("--json", type=Path, default=Path("results/guidance_study.json"))
    parser.add_argument("--plot", type=Path, default=Path("results/guidance_tradeoff.png"))
    parser.add_argument("--skip-sweep", action="store_true", help="targets and cases only")
    parser.add_argument(
        "--issue20", action="store_true", help="only issue 20's table (guidance_issue20)"
    )
    parser.add_argument("--physics", action="store_true", help="with --issue20: MuJoCo forces")
    parser.add_argument(
        "--atlas",
        type=Path,
        default=None,
        help="with --issue20: a [dls, qp] sweep of sweeps/atlas_paper.yaml (its out directory)",
    )
    args = parser.parse_args(argv)
    scenarios = {t: load_scenario(ROOT / "scenarios" / f"{t}.yaml") for t in TRAJECTORIES}
    if args.issue20:
        return issue20_main(scenarios, args.json, args.physics, args.atlas)
    result: dict[str, Any] = {"targets": targets(scenarios)}
    result["checks"] = check_targets(result["targets"])
    result["cases"] = cases()
    if not args.skip_sweep:
        result["sweep"] = sweep(scenarios)
        args.plot.parent.mkdir(parents=True, exist_ok=True)
        plot_tradeoff(result["sweep"], TRAJECTORIES, args.plot, reference_setting={"damping": 0.1})
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=1))
    for traj, methods in result["targets"].items():
        print(f"\n{traj}")
        print("method".ljust(22) + "".join(k.ljust(20) for k in KEYS))
        for m, s in methods.items():
            print(m.ljust(22) + "".join(_fmt(s[k]).ljust(20) for k in KEYS))
    print("\ndefault QP against issue 10's targets")
    for row in result["checks"]:
        mark = "met" if row["met"] else "MISSED"
        print(
            f"  {row['trajectory']:18s} {row['metric']:20s} {_fmt(row['measured']):>10s} "
            f"<= {_fmt(row['target_at_most']):>10s}  {mark}"
        )
    print("\ncontinuity and axial motion")
    for name, c in result["cases"].items():
        print(f"  {name:18s} " + "  ".join(f"{k} {_fmt(v)}" for k, v in c.items()))
    return 0


def issue20_main(
    scenarios: dict[str, Scenario], out: Path, physics: bool, atlas_results: Path | None = None
) -> int:
    """Issue 20's table: one row per measurement, one column per method; then every target
    of the issue as one row, met or missed (the atlas's four with ``atlas_results``)."""
    atlas = atlas_compare(atlas_results) if atlas_results is not None else None
    table = issue20_measure(scenarios, physics=physics)
    rows = issue20_checks(table, atlas)
    out.parent.mkdir(parents=True, exist_ok=True)
    result = {"table": table, "atlas": atlas, "checks": [list(r) for r in rows]}
    out.write_text(json.dumps(result, indent=1))
    methods = list(table)
    print("measurement".ljust(44) + "".join(m.ljust(18) for m in methods))
    for key in table["qp"]:
        print(key.ljust(44) + "".join(_fmt(table[m].get(key)).ljust(18) for m in methods))
    print("\nthe default against issue 20's targets (an 'at least' target shown as its size)")
    for name, value, bound, met in rows:
        print(
            f"  {name:44s} {_fmt(abs(value)):>10s} vs {_fmt(abs(bound)):>10s}  "
            f"{'met' if met else 'MISSED'}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
