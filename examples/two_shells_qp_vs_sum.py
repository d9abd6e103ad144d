"""Measure how well the QP and the closed-form sum of eq. 27 track two pushed shells at once.

For random configurations of the paper's robot and random translation pushes on both shells,
compute the relative twist error sqrt(sum_s ||W_s qdot - t_s||^2 / sum_s ||t_s||^2) of the
QP and of damped least squares summed over shells (eq. 27). Joint limits are lifted so that
only the combination rule differs. Usage: python examples/two_shells_qp_vs_sum.py [damping...]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yaml

import shellguide as sg

ROOT = Path(__file__).resolve().parent.parent


def main(dampings: list[float], samples: int = 1000) -> None:
    data = yaml.safe_load((ROOT / "configs" / "robot_5dof.yaml").read_text())
    for j in data["joints"]:
        j["velocity_limit"], j["acceleration_limit"] = 1e3, 1e6
    robot = sg.robot_from_config(data)
    for lam2 in dampings:
        rng = np.random.default_rng(0)
        ctrls = {n: sg.Controller(robot, solver=n, damping=lam2) for n in ("qp", "dls")}
        errors: dict[str, list[float]] = {n: [] for n in ctrls}
        for _ in range(samples):
            q = rng.uniform(-np.pi, np.pi, 5)
            r = {s: np.r_[rng.normal(0.0, 0.01, 2), 0.0] for s in ("link3", "link5")}
            for name, ctrl in ctrls.items():
                ctrl.reset()
                qd = ctrl.step(q, r, 0.001).qdot
                err = dem = 0.0
                for s in r:
                    shell = robot.shell(s)
                    v = sg.shell_jacobian(robot, q, shell)[:2] @ qd
                    t = shell.gain_translation * r[s][:2]
                    err += float(np.sum((v - t) ** 2))
                    dem += float(np.sum(t**2))
                errors[name].append(np.sqrt(err / dem))
        for name, e in errors.items():
            a = np.array(e)
            print(
                f"damping {lam2:g}  {name:4s} relative twist error: median {np.median(a):.3f}, "
                f"p90 {np.percentile(a, 90):.3f}"
            )


if __name__ == "__main__":
    main([float(x) for x in sys.argv[1:]] or [0.1, 0.01, 1e-4])
