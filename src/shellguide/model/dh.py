"""Denavit-Hartenberg kinematics in the paper's distal convention (Table 1).

Frame ``i`` to frame ``i+1`` is

.. math:: T_i = R_z(\\theta_i)\\, T_z(b_i)\\, T_x(a_i)\\, R_x(\\alpha_i),
          \\qquad \\theta_i = q_i + \\theta_{0,i}.

Joint ``i`` rotates about ``z_i``; link ``i`` is the body frame ``F_i R_z(theta_i)``, which is
exactly Pinocchio's frame of joint ``i`` when joint ``i`` is placed at
``T_z(b_{i-1}) T_x(a_{i-1}) R_x(alpha_{i-1}) R_z(theta_{0,i})`` in its parent.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

__all__ = ["DHParameters", "build_dh_model", "dh_forward", "dh_transform"]


@dataclass(frozen=True, slots=True)
class DHParameters:
    """One row of Table 1 (metres and radians)."""

    a: float
    b: float
    alpha: float
    theta_offset: float = 0.0


def _rot_z(t: float) -> NDArray[np.float64]:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_x(t: float) -> NDArray[np.float64]:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def dh_transform(row: DHParameters, theta: float) -> NDArray[np.float64]:
    """Homogeneous transform ``Rz(theta) Tz(b) Tx(a) Rx(alpha)`` (4x4), theta includes offset."""
    T = np.eye(4)
    Rz = _rot_z(theta)
    T[:3, :3] = Rz @ _rot_x(row.alpha)
    T[:3, 3] = Rz @ np.array([row.a, 0.0, row.b])
    return T


def dh_forward(rows: Sequence[DHParameters], q: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """Independent product of the DH matrices, for checking the Pinocchio model.

    Returns the 4x4 pose of every link body frame ``F_i Rz(theta_i)`` (i = 1..n) followed by the
    distal frame ``F_{n+1}``.
    """
    poses: list[NDArray[np.float64]] = []
    F = np.eye(4)
    for row, qi in zip(rows, q, strict=True):
        theta = float(qi) + row.theta_offset
        body = F.copy()
        body[:3, :3] = F[:3, :3] @ _rot_z(theta)
        poses.append(body)
        F = F @ dh_transform(row, theta)
    poses.append(F)
    return poses


def _link_inertia(row: DHParameters) -> pin.Inertia:
    """A slender-rod inertia along the link, only so that the model is well formed."""
    length = max(float(np.hypot(row.a, row.b)), 0.05)
    mass = 1.0
    com = np.array([row.a / 2.0, 0.0, row.b / 2.0])
    Ixx = mass * length**2 / 12.0
    return pin.Inertia(mass, com, np.diag([Ixx, Ixx, 1e-4]))


def build_dh_model(
    rows: Sequence[DHParameters],
    joint_names: Sequence[str],
    link_names: Sequence[str],
    *,
    lower: NDArray[np.float64] | None = None,
    upper: NDArray[np.float64] | None = None,
    velocity: NDArray[np.float64] | None = None,
    name: str = "robot",
) -> pin.Model:
    """Build a serial Pinocchio model of revolute joints from DH rows.

    A body frame named after each link sits on its joint's frame, and a frame ``flange`` at the
    distal frame ``F_{n+1}`` of the last row.
    """
    n = len(rows)
    if not (len(joint_names) == len(link_names) == n):
        raise ValueError("rows, joint_names and link_names must have the same length")
    model = pin.Model()
    model.name = name
    parent = 0
    previous = pin.SE3.Identity()
    inf = np.full(1, np.inf)
    for i, row in enumerate(rows):
        placement = previous * pin.SE3(_rot_z(row.theta_offset), np.zeros(3))
        lo = np.full(1, -np.inf) if lower is None else np.array([lower[i]])
        hi = inf if upper is None else np.array([upper[i]])
        vel = inf if velocity is None else np.array([velocity[i]])
        jid = model.addJoint(
            parent, pin.JointModelRZ(), placement, joint_names[i], inf, vel, lo, hi
        )
        model.appendBodyToJoint(jid, _link_inertia(row), pin.SE3.Identity())
        model.addJointFrame(jid, -1)
        model.addBodyFrame(link_names[i], jid, pin.SE3.Identity(), -1)
        T = dh_transform(DHParameters(row.a, row.b, row.alpha), 0.0)
        previous = pin.SE3(T[:3, :3], T[:3, 3])
        parent = jid
    model.addFrame(pin.Frame("flange", parent, previous, pin.FrameType.OP_FRAME))
    return model
