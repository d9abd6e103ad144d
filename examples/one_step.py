"""One controller step on the paper's robot: the library use in ten lines."""

from pathlib import Path

import numpy as np

import shellguide as sg

robot = sg.load_robot(Path(__file__).resolve().parent.parent / "configs" / "robot_5dof.yaml")
ctrl = sg.Controller(robot, solver="qp")
q = np.array([0.0, np.pi / 2, 0.0, 0.0, 0.0])
out = ctrl.step(q, {"link3": np.array([0.01, 0.0, 0.0]), "link5": np.zeros(3)}, dt=0.001)
print("qdot [rad/s]:", np.array2string(out.qdot, precision=5))
print("info:", out.info)
