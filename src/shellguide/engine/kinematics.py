"""Compiled kinematics of a serial chain: joint placements and shell-frame Jacobians (eq. 20).

The Pinocchio model is flattened (:mod:`shellguide.engine.pack`) into one row per joint:
its placement in its parent joint's frame (``R`` row-major, ``p``), its axis, its kind
(revolute or prismatic, any axis) and its parent. Continuous joints reach the engine as
revolute joints without limits (:mod:`shellguide.model.urdf`), locked joints and fixed
links as fixed offsets folded into the placements by Pinocchio's reduced model. The
operations follow Pinocchio's (``oMi = oMi[parent] * placement * joint(q)``, the world
column ``oMj.act(S_j)``, the frame's LOCAL column ``oMf.actInv(.)``), so the Jacobians agree
with :meth:`shellguide.model.kinematics.Configuration.update` to rounding (~1e-16).
Twists are [linear; angular].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shellguide.engine import _cache  # noqa: F401  (the cache keyed on every engine file)

__all__ = ["forward_placements", "frame_jacobian"]

#: Joint kinds in the engine's joint rows.
REVOLUTE = 0
PRISMATIC = 1
#: Floats per joint row: R (9), p (3), axis (3).
JOINT_FLOATS = 15


@njit(cache=True)
def _joint_rotation(axis: np.ndarray, c: float, s: float, out: np.ndarray) -> None:
    """Rotation by the angle ``(c, s)`` about the unit ``axis`` (Pinocchio's
    ``toRotationMatrix``): ``c I + s [a]x + (1 - c) a a^T``."""
    x, y, z = axis[0], axis[1], axis[2]
    c1 = 1.0 - c
    out[0] = c1 * x * x + c
    out[1] = c1 * x * y - s * z
    out[2] = c1 * x * z + s * y
    out[3] = c1 * x * y + s * z
    out[4] = c1 * y * y + c
    out[5] = c1 * y * z - s * x
    out[6] = c1 * x * z - s * y
    out[7] = c1 * y * z + s * x
    out[8] = c1 * z * z + c


@njit(cache=True)
def forward_placements(
    joints: np.ndarray, joint_ints: np.ndarray, q: np.ndarray, omi: np.ndarray
) -> None:
    """World placement ``oMi`` of every joint (rows of 12: R row-major, p) at ``q``.

    ``joints`` (nj, 15): placement in the parent joint's frame and axis; ``joint_ints``
    (nj, 3): parent row (-1: the world), kind, velocity index.
    """
    local = np.empty(9)
    m = np.empty(12)
    for j in range(joints.shape[0]):
        row = joints[j]
        kind, iv, parent = joint_ints[j, 1], joint_ints[j, 2], joint_ints[j, 0]
        axis = row[12:15]
        # liMi = placement * joint(q)
        if kind == REVOLUTE:
            _joint_rotation(axis, math.cos(q[iv]), math.sin(q[iv]), local)
            for r in range(3):
                for k in range(3):
                    m[3 * r + k] = (row[3 * r] * local[k] + row[3 * r + 1] * local[3 + k]) + row[
                        3 * r + 2
                    ] * local[6 + k]
            m[9], m[10], m[11] = row[9], row[10], row[11]
        else:
            m[:9] = row[:9]
            d0, d1, d2 = axis[0] * q[iv], axis[1] * q[iv], axis[2] * q[iv]
            for r in range(3):
                m[9 + r] = row[9 + r] + (
                    (row[3 * r] * d0 + row[3 * r + 1] * d1) + row[3 * r + 2] * d2
                )
        out = omi[j]
        if parent < 0:
            out[:] = m
            continue
        _compose(omi[parent], m, out)


@njit(cache=True)
def _compose(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = a * b`` for placements stored as (R row-major, p)."""
    for r in range(3):
        for k in range(3):
            out[3 * r + k] = (a[3 * r] * b[k] + a[3 * r + 1] * b[3 + k]) + a[3 * r + 2] * b[6 + k]
        out[9 + r] = a[9 + r] + ((a[3 * r] * b[9] + a[3 * r + 1] * b[10]) + a[3 * r + 2] * b[11])


@njit(cache=True)
def frame_jacobian(
    joints: np.ndarray,
    joint_ints: np.ndarray,
    omi: np.ndarray,
    parent: int,
    placement: np.ndarray,
    out: np.ndarray,
) -> None:
    """LOCAL Jacobian (6 x nv, [linear; angular]) of a frame fixed to joint row ``parent``
    at ``placement`` (12: R row-major, p), from this tick's :func:`forward_placements`."""
    out[:, :] = 0.0
    f = np.empty(12)
    _compose(omi[parent], placement, f)
    j = parent
    while j >= 0:
        o = omi[j]
        axis = joints[j, 12:15]
        # the joint's axis in world axes
        a0 = (o[0] * axis[0] + o[1] * axis[1]) + o[2] * axis[2]
        a1 = (o[3] * axis[0] + o[4] * axis[1]) + o[5] * axis[2]
        a2 = (o[6] * axis[0] + o[7] * axis[1]) + o[8] * axis[2]
        iv = joint_ints[j, 2]
        if joint_ints[j, 1] == REVOLUTE:
            # world column: w = a, v = p_j x w; LOCAL: R_f^T w, R_f^T (v - p_f x w)
            v0 = o[10] * a2 - o[11] * a1
            v1 = o[11] * a0 - o[9] * a2
            v2 = o[9] * a1 - o[10] * a0
            v0 -= f[10] * a2 - f[11] * a1
            v1 -= f[11] * a0 - f[9] * a2
            v2 -= f[9] * a1 - f[10] * a0
            for r in range(3):
                out[r, iv] = (f[r] * v0 + f[3 + r] * v1) + f[6 + r] * v2
                out[3 + r, iv] = (f[r] * a0 + f[3 + r] * a1) + f[6 + r] * a2
        else:
            for r in range(3):
                out[r, iv] = (f[r] * a0 + f[3 + r] * a1) + f[6 + r] * a2
        j = joint_ints[j, 0]
