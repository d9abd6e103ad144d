"""What a person at the shell feels, as numbers (issue 10): how hard they push, how often a
shell sits at its range, how much the joints buzz.

Each function takes a run's per-tick arrays; :func:`shellguide.sim.metrics.summarize` puts
them in every summary and the compare table.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

__all__ = ["JITTER_WINDOW", "jitter", "mean_deflection", "share_at_range"]

Array = NDArray[np.float64]

#: Ticks of the centred moving average :func:`jitter` subtracts (21 ms at 1 kHz).
JITTER_WINDOW = 21


def mean_deflection(deflection: Array) -> float:
    """Mean translational reading (m) of a shell over the run: the spring force the person
    feels, per unit stiffness (``mean_deflection_m``). NaN for an empty run."""
    d = np.asarray(deflection, dtype=np.float64)
    return float(np.mean(d)) if d.size else math.nan


def share_at_range(
    deflection: Mapping[str, Array], ranges: Mapping[str, float], tol: float = 1e-9
) -> float:
    """Share of ticks (0..1) with at least one shell's translation at its range ``p_max``
    (within ``tol`` m): the ticks the person pushes against the shell's mechanical stop
    (``share_at_range``)."""
    at: NDArray[np.bool_] | None = None
    for name, values in deflection.items():
        hit = np.asarray(values, dtype=np.float64) >= ranges[name] - tol
        at = hit if at is None else (at | hit)
    if at is None or at.size == 0:
        return 0.0
    return float(np.mean(at))


def jitter(qdot: Array, window: int = JITTER_WINDOW) -> float:
    """``jitter_rad_s``: the largest, over joints, RMS of ``qdot`` minus its centred
    ``window``-tick moving average (rad/s), over the ticks where the window fits.

    Smooth motion (anything slower than ~1/window ticks) contributes little; a command
    that jumps between bounds every few ticks contributes its full amplitude. 0 for runs
    shorter than the window.
    """
    if window < 1 or window % 2 == 0:
        raise ValueError(f"jitter window must be an odd number of ticks >= 1, got {window}")
    q = np.asarray(qdot, dtype=np.float64)
    n = q.shape[0]
    if n < window:
        return 0.0
    h = window // 2
    c = np.cumsum(np.vstack([np.zeros((1, q.shape[1])), q]), axis=0)
    average = (c[window:] - c[:-window]) / window  # centred on ticks h .. n - h - 1
    residual = q[h : n - h] - average
    return float(np.max(np.sqrt(np.mean(residual * residual, axis=0))))
