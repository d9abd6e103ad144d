"""Why the default QP loses atlas cells to DLS: the kinematic floors of each cell (issue 20).

    shellguide sweep <atlas_paper.yaml with method: [dls, qp]> --out results/atlas_paper
    python -m benchmarks.guidance_atlas_cause results/atlas_paper

For every cell of ``sweeps/atlas_paper.yaml`` (the paper robot's link-3 shell, the pose and
push of the cell) at the cell's initial configuration:

* ``psi_floor_deg``: the angle between the push ``d`` and the best velocity any controller
  can give the shell point (``d`` projected on the range of the point's Jacobian ``J``);
* ``psi_axial_free_deg``: the same for a controller that refuses the point's axial velocity
  (``d`` projected on ``J N``, ``N`` a basis of the joint velocities with no axial velocity;
  90 deg where that range is orthogonal to ``d``): psi counts the axial motion, so this is
  the floor of any controller that meets the URDF arms' axial-slide target (<= 2 %);
* ``dls_delivery``: DLS's free delivery along ``d`` at the paper's ``lambda^2``,
  ``d^T A (A + lambda^2 I)^{-1} d`` with ``A = J_s J_s^T`` over the sensed rows, against the
  default QP's ``w_along / (w_along + rho)``.

It then counts, over the cells where both methods' first-stroke psi is defined: the cells
the QP loses on psi, and how many of them have an axial-free floor above DLS's measured psi
(no axial-refusing controller can match DLS there at the stroke's start); and the cells the
QP loses on mean deflection, how many of them have a DLS delivery above the QP's (the
delivery ceiling), how many an axial-free floor more than 1 deg above the least-squares floor
(refusing the axial motion costs direction, hence speed along the push), and either.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

import shellguide as sg
from benchmarks.guidance_atlas import DEFLECTION, PSI, _cells
from benchmarks.guidance_cases import PAPER_ROBOT
from shellguide.control.guidance_defaults import RELATIVE_DAMPING

#: The paper's damping (lambda^2, m^2) and the default's along weight.
DLS_DAMPING = 0.1
WEIGHT_ALONG = 0.25


def _projection_psi(basis: np.ndarray, d: np.ndarray) -> float:
    """Angle (deg) between ``d`` and its projection on the column space of ``basis``."""
    U, S, _ = np.linalg.svd(basis)
    rank = int(np.sum(1e-6 * max(float(S[0]), 1e-12) < S)) if S.size else 0
    p = U[:, :rank] @ (U[:, :rank].T @ d)
    if float(np.linalg.norm(p)) < 1e-9:
        return 90.0
    return math.degrees(math.atan2(float(np.linalg.norm(d - p)), abs(float(p @ d))))


def floors(q: np.ndarray, push_deg: float, robot: sg.Robot) -> dict[str, float]:
    """The cell's kinematic floors and DLS's delivery (module docstring)."""
    shell = robot.shell("link3")
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    J = pin.getFrameJacobian(model, data, shell.frame_id, pin.LOCAL)[:3]
    a = math.radians(push_deg)
    d = np.array([math.cos(a), math.sin(a), 0.0])
    null_axial = np.linalg.svd(J[2][None, :])[2][1:].T  # qdot with no axial velocity
    sensed = J[:2]
    A = sensed @ sensed.T
    delivery = float(d[:2] @ A @ np.linalg.solve(A + DLS_DAMPING * np.eye(2), d[:2]))
    return {
        "psi_floor_deg": _projection_psi(J, d),
        "psi_axial_free_deg": _projection_psi(J @ null_axial, d),
        "dls_delivery": delivery,
    }


def diagnose(path: Path, method: str = "qp", against: str = "dls") -> dict[str, float]:
    """The counts of the module docstring from a sweep's results."""
    robot = sg.load_robot(PAPER_ROBOT)
    a, b = _cells(path, method), _cells(path, against)
    qp_delivery = WEIGHT_ALONG / (WEIGHT_ALONG + RELATIVE_DAMPING)
    n = lose_psi = lose_psi_floor = floor_above = 0
    lose_def = lose_def_delivery = lose_def_refusal = lose_def_either = cells = 0
    for key in sorted(set(a) & set(b)):
        params = dict(zip(("q0.joint2", "q0.joint3", "push_deg"), key, strict=True))
        q = np.array([0.0, params["q0.joint2"], params["q0.joint3"], math.pi / 2, 0.0])
        f = floors(q, float(params["push_deg"]), robot)
        cells += 1
        if a[key][DEFLECTION] > b[key][DEFLECTION] + 1e-12:
            lose_def += 1
            ceiling = f["dls_delivery"] > qp_delivery
            refusal = f["psi_axial_free_deg"] > f["psi_floor_deg"] + 1.0
            lose_def_delivery += ceiling
            lose_def_refusal += refusal
            lose_def_either += ceiling or refusal
        pa, pb = a[key][PSI], b[key][PSI]
        if pa is None or pb is None or not (math.isfinite(pa) and math.isfinite(pb)):
            continue
        n += 1
        above = f["psi_axial_free_deg"] > pb + 1e-9
        floor_above += above
        if pa > pb + 1e-9:
            lose_psi += 1
            lose_psi_floor += above
    return {
        "cells": float(cells),
        "cells_with_psi": float(n),
        "psi_lost": float(lose_psi),
        "psi_lost_with_axial_free_floor_above_dls": float(lose_psi_floor),
        "axial_free_floor_above_dls": float(floor_above),
        "deflection_lost": float(lose_def),
        "deflection_lost_with_dls_delivery_above_qp": float(lose_def_delivery),
        "deflection_lost_where_refusal_costs_direction": float(lose_def_refusal),
        "deflection_lost_with_either": float(lose_def_either),
        "qp_free_delivery": qp_delivery,
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Print the counts as JSON."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.guidance_atlas_cause")
    parser.add_argument("results", type=Path)
    args = parser.parse_args(argv)
    print(json.dumps(diagnose(args.results), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
