"""Inputs of the benchmarks: robots and recorded shell-reading trajectories.

Trajectories follow the quasi-Cartesian procedure of the paper (eqs. 30-33, Table 3): each
tick the shell is pushed along a direction ``u_d`` fixed in the shell frame by
``d(t_k) - d(t_{k-1})`` with ``d = D sin(2 pi f t)`` (eq. 30), the robot responds, and the
shell, which stays put in space while the link moves, is projected back onto its feasible set
(the plane perpendicular to the link axis, within its range ``p_max``). The reading a
controller sees is that projected displacement, in the shell frame.

The benchmark's shell tasks are both shells of the paper's robot, each pushed along its own
direction (link 3 along ``tx``, link 5 along ``ty``, a quarter period apart), with a small
harmonic twist ``rz`` on each, so that every translation and rotation term is active.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

import shellguide as sg

Array = NDArray[np.float64]

ROOT = Path(__file__).resolve().parent.parent
PAPER_ROBOT = ROOT / "configs" / "robot_5dof.yaml"

#: Table 3: (D in m, f in Hz) of the three trajectories of eq. 30.
TABLE3: dict[str, tuple[float, float]] = {
    "trajectory1": (0.100, 1.0),
    "trajectory2": (0.500, 1.0),
    "trajectory3": (0.100, 3.0),
}

#: Initial configuration of the benchmark: a generic pose near the paper's (theta_2 = pi/2
#: puts link 3 perpendicular to link 1; docs/reproduction.md derives theta_2 = pi for Fig. 2).
Q0 = np.array([0.0, math.pi / 2, 0.0, 0.3, 0.2])

#: Amplitude (rad) and frequency of the harmonic twist reading on each shell.
TWIST = (0.05, 0.5)


@dataclass
class Recording:
    """Inputs of ``n`` ticks recorded in closed loop: ``q[k]`` and ``readings[k]``."""

    name: str
    dt: float
    q: list[Array]
    readings: list[dict[str, Array | None]]

    def __len__(self) -> int:
        return len(self.q)


class ShellPusher:
    """The eq. 30-33 input model for one shell: push along ``u_d``, then project.

    Parameters
    ----------
    robot
        The robot.
    shell
        Shell name.
    amplitude, frequency
        ``D`` (m) and ``f`` (Hz) of eq. 30.
    direction
        ``u_d`` in the shell frame's (tx, ty) plane.
    phase
        Phase offset of eq. 30 (rad).
    """

    def __init__(
        self,
        robot: sg.Robot,
        shell: str,
        amplitude: float,
        frequency: float,
        direction: tuple[float, float],
        phase: float = 0.0,
    ) -> None:
        self.robot = robot
        self.shell = robot.shell(shell)
        self.data = robot.model.createData()
        self.D, self.f, self.phase = amplitude, frequency, phase
        u = np.asarray(direction, dtype=np.float64)
        self.u = u / np.linalg.norm(u)
        self.offset = np.zeros(2)  # shell displacement in the shell frame's (tx, ty)
        self.world: Array | None = None  # shell position in the world

    def _frame(self, q: Array) -> pin.SE3:
        pin.framesForwardKinematics(self.robot.model, self.data, q)
        return self.data.oMf[self.shell.frame_id]

    def reading(self, q: Array, t: float, dt: float) -> Array:
        """Project the shell onto its feasible set at ``q`` (eq. 33), push it, read it."""
        frame = self._frame(q)
        if self.world is not None:
            local = frame.rotation.T @ (self.world - frame.translation)
            self.offset = local[:2].copy()  # projection onto the plane perpendicular to z
        w = 2.0 * math.pi * self.f
        d = self.D * (math.sin(w * t + self.phase) - math.sin(w * (t - dt) + self.phase))
        self.offset = self.offset + d * self.u
        p_max = self.shell.range_translation
        norm = float(np.linalg.norm(self.offset))
        if norm > p_max:  # the shell's mechanical range (a hair inside, against rounding)
            self.offset *= p_max / norm * (1.0 - 1e-12)
        self.world = frame.translation + frame.rotation[:, :2] @ self.offset
        twist = TWIST[0] * math.sin(2.0 * math.pi * TWIST[1] * t + self.phase)
        return np.array([self.offset[0], self.offset[1], twist])


def pushers(robot: sg.Robot, amplitude: float, frequency: float) -> list[ShellPusher]:
    """The benchmark's two pushed shells (see the module docstring)."""
    names = list(robot.shells)
    out = [ShellPusher(robot, names[0], amplitude, frequency, (1.0, 0.0))]
    for k, name in enumerate(names[1:], start=1):
        direction = (0.0, 1.0) if k % 2 else (1.0, 0.0)
        out.append(ShellPusher(robot, name, amplitude, frequency, direction, math.pi * k / 2))
    return out


def record(
    robot: sg.Robot,
    name: str,
    amplitude: float,
    frequency: float,
    n: int,
    dt: float = 0.001,
    q0: Array | None = None,
    **controller: Any,
) -> Recording:
    """Run the closed loop (default QP controller) and record every tick's inputs."""
    ctrl = sg.Controller(robot, **controller)
    q = (robot.neutral() + 0.3) if q0 is None else np.array(q0, dtype=np.float64)
    shells = pushers(robot, amplitude, frequency)
    qs: list[Array] = []
    readings: list[dict[str, Array | None]] = []
    for k in range(n):
        t = (k + 1) * dt
        reading: dict[str, Array | None] = {p.shell.name: p.reading(q, t, dt) for p in shells}
        qs.append(q.copy())
        readings.append(reading)
        q = q + ctrl.step(q, reading, dt).qdot * dt
    return Recording(name, dt, qs, readings)


def chain_config(n_joints: int, n_shells: int = 2) -> dict[str, Any]:
    """A generated serial chain of ``n_joints`` revolute joints (DH rows) with shells.

    Alternating ``alpha = +-pi/2`` with link lengths of 0.1-0.3 m, the paper's Table 2 limits
    cycled, and ``n_shells`` 3-DOF shells spread over the links from the last one down.
    """
    rows = [
        {"a": 0.0, "b": 0.1 + 0.2 * ((i * 7) % 5) / 4.0, "alpha": math.pi / 2 * (-1) ** i}
        for i in range(n_joints)
    ]
    vel = [4 * math.pi / 3, 4 * math.pi / 3, 4 * math.pi / 3, 4 * math.pi / 3, 2 * math.pi]
    acc = [22.0, 22.0, 54.0, 54.0, 60.0]
    joints = [
        {"name": f"joint{i + 1}", "velocity_limit": vel[i % 5], "acceleration_limit": acc[i % 5]}
        for i in range(n_joints)
    ]
    if not 1 <= n_shells <= n_joints:
        raise ValueError(f"n_shells must be in [1, {n_joints}], got {n_shells}")
    links = sorted({n_joints - 1 - round(k * (n_joints - 1) / n_shells) for k in range(n_shells)})
    if len(links) < n_shells:  # rounding collisions: take the last free links
        links = list(range(n_joints - n_shells, n_joints))
    shells = [
        {"name": f"shell{i + 1}", "link": f"link{i + 1}", "dofs": ["tx", "ty", "rz"]} for i in links
    ]
    return {"name": f"chain{n_joints}_{n_shells}", "dh": rows, "joints": joints, "shells": shells}
