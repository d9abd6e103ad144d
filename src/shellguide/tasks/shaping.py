"""Demand shaping: how a shell reading becomes a continuous task (docs/guidance.md).

Three pieces, each a pure function of one tick's numbers, shared by the QP's tasks and the
closed-form strategies:

* :func:`deadband_ramp`: a part of a reading (translation or rotation) asks
  ``gain * (|r| - deadband)`` along ``r / |r|`` beyond its deadband, nothing within it, and
  its QP weight rises smoothly from 0 at the deadband to full weight ``width`` beyond it. The
  command is then a continuous function of the readings (no term switches on or off).
* :func:`along_across_rows`: the translation error split along the demanded direction and
  across it, so that the two can be weighted separately (a lower weight along lets the QP
  slow the link down along the push rather than turn it when the box binds).
* :func:`unsensed_rows`: the rows of the shell point's linear velocity the shell cannot sense
  (along its link axis for the usual ``tx, ty`` shell), to be kept near zero.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["along_across_rows", "deadband_ramp", "smoothstep", "unsensed_rows"]

Array = NDArray[np.float64]


def smoothstep(x: float) -> float:
    """``3 x^2 - 2 x^3`` on ``[0, 1]``, 0 below, 1 above: C1, flat at both ends."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


def deadband_ramp(norm: float, deadband: float, width: float) -> tuple[float, float]:
    """``(excess, weight)`` of a reading part whose norm is ``norm``.

    ``excess = max(0, norm - deadband)`` is what the demand is proportional to (the demanded
    magnitude is ``gain * excess``); ``weight`` in ``[0, 1]`` scales the part's QP weight:
    ``smoothstep(excess / width)``, or a step at the deadband when ``width == 0``. Both are
    continuous in ``norm`` when ``width > 0`` (and ``weight``'s slope is zero at the
    deadband, so a reading hovering there moves the command by a second-order amount).
    """
    excess = norm - deadband
    if not excess > 0.0:  # also NaN
        return 0.0, 0.0
    if width <= 0.0:
        return excess, 1.0
    return excess, smoothstep(excess / width)


def along_across_rows(
    J_t: Array, direction: tuple[float, float], J_out: Array, rotation: Array | None = None
) -> None:
    """Turn the translation rows ``J_t`` (2 x nv, shell-plane axes) into the demanded
    direction ``d = (d_x, d_y)`` (unit) and its in-plane normal ``n = (-d_y, d_x)``:
    ``J_out[0] = d^T J_t``, ``J_out[1] = n^T J_t``.

    With targets ``[speed, 0]`` and row weights ``[w_along, w_across]`` this is
    ``w_along (d.e)^2 + w_across (n.e)^2`` for the error ``e = J_t qdot - speed d``: the
    translation error along the push and across it, weighted separately. An orthogonal
    change of rows: least squares with equal weights, and every closed form, give the same
    ``qdot`` as with ``J_t``. ``rotation``: a 2 x 2 buffer to reuse (the hot path passes one).
    """
    dx, dy = direction
    R = np.empty((2, 2)) if rotation is None else rotation
    R[0, 0] = dx
    R[0, 1] = dy
    R[1, 0] = -dy
    R[1, 1] = dx
    np.dot(R, J_t, out=J_out)


def unsensed_rows(sensed_translation_rows: NDArray[np.intp]) -> NDArray[np.intp]:
    """Rows (0 = x, 1 = y, 2 = z of the shell frame) of the point's linear velocity that the
    shell does not sense: ``[2]`` (along the link axis) for a ``tx, ty`` shell."""
    sensed = {int(r) for r in sensed_translation_rows}
    return np.array([r for r in range(3) if r not in sensed], dtype=np.intp)
