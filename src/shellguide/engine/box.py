"""Compiled limit box: acceleration, velocity and position limits intersected by priority.

Mirrors :class:`shellguide.limits.LimitSet` over the default limits (acceleration, then
velocity, then position with the sampled-time braking bound of
:meth:`shellguide.limits.PositionLimit.compute_bounds`): each limit's box is clipped into the
current one, a gap above :data:`~shellguide.limits.intersection.CONFLICT_TOLERANCE` is a
conflict flagged per joint, and :func:`active_bounds` is :meth:`LimitSet.active`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shellguide.engine import _cache  # noqa: F401  (the cache keyed on every engine file)

# Rows of the limit parameters (pack): v_max, a_max, q_min, q_max, the position a_max.
L_VMAX, L_AMAX, L_QMIN, L_QMAX, L_PAMAX = 0, 1, 2, 3, 4


@njit(cache=True)
def _nmax(a: float, b: float) -> float:
    """``np.maximum`` (NaN propagates)."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


@njit(cache=True)
def _nmin(a: float, b: float) -> float:
    """``np.minimum`` (NaN propagates)."""
    if a != a or b != b:
        return math.nan
    return a if a <= b else b


@njit(cache=True)
def position_bounds(
    lim: np.ndarray,
    q: np.ndarray,
    qprev: np.ndarray,
    dt: float,
    gain: float,
    hold_time: float,
    return_inside: bool,
    out: np.ndarray,
) -> bool:
    """The position limit's ``[lower; upper]`` into ``out`` (2, nv); whether it may be
    inverted (a joint beyond a limit, without one, or with an unknown ``q``)."""
    inside_all = True
    horizon = max(dt, hold_time)
    for j in range(q.shape[0]):
        a = lim[L_PAMAX, j]
        a_dt, a_h = a * dt, a * horizon
        two_a = 2.0 * a
        for side in range(2):
            if side == 0:
                w = lim[L_QMAX, j] - q[j]
                r = qprev[j] - a_dt
            else:
                w = -(lim[L_QMIN, j] - q[j])
                r = -qprev[j] - a_dt
            b = _nmax(w, 0.0)
            b = math.sqrt(two_a * b)
            b = math.hypot(a_h, b) - a_h
            if not b >= 0.0:  # np.fmax(b, 0): NaN gives 0
                b = 0.0
            t = w * gain / dt
            if w >= 0.0:
                t = _nmax(t, r)
            else:
                inside_all = False
            t = _nmin(t, b)
            if side == 0:
                out[1, j] = t
            else:
                out[0, j] = -t
    if not inside_all:
        for j in range(q.shape[0]):
            lo, hi, x = out[0, j], out[1, j], q[j]
            if x > lim[L_QMAX, j]:
                lo = _nmin(lo, hi)
            if x < lim[L_QMIN, j]:
                hi = _nmax(hi, lo)
            if not return_inside:
                if x > lim[L_QMAX, j]:
                    hi = _nmax(hi, 0.0)
                if x < lim[L_QMIN, j]:
                    lo = _nmin(lo, 0.0)
            unknown = not math.isfinite(x)
            if unknown or not math.isfinite(lim[L_QMAX, j]):
                hi = math.inf
            if unknown or not math.isfinite(lim[L_QMIN, j]):
                lo = -math.inf
            out[0, j], out[1, j] = lo, hi
    return not inside_all


@njit(cache=True)
def _intersect(
    bounds: np.ndarray, box: np.ndarray, limit: int, tol: float, flags: np.ndarray
) -> None:
    """Clip ``bounds`` into ``box`` in place of ``box``; each joint whose gap exceeds ``tol``
    is appended to ``flags`` as an unreachable flag of ``limit`` (code 7)."""
    for j in range(box.shape[1]):
        lo, hi = box[0, j], box[1, j]
        if bounds[0, j] - hi > tol or lo - bounds[1, j] > tol:
            n = flags[0]
            flags[1 + 3 * n], flags[2 + 3 * n], flags[3 + 3 * n] = 7, j, limit
            flags[0] = n + 1
        box[0, j] = _nmin(_nmax(bounds[0, j], lo), hi)
        box[1, j] = _nmin(_nmax(bounds[1, j], lo), hi)


@njit(cache=True)
def limit_box(
    lim: np.ndarray,
    cfg: np.ndarray,
    has_position: bool,
    q: np.ndarray,
    qprev: np.ndarray,
    dt: float,
    each: np.ndarray,
    box: np.ndarray,
    flags: np.ndarray,
    tol: float,
) -> None:
    """This tick's box into ``box`` (2, nv); each limit's own box into ``each`` (3, 2, nv)."""
    nv = q.shape[0]
    for j in range(nv):
        step = lim[L_AMAX, j] * dt
        each[0, 0, j] = qprev[j] + -step
        each[0, 1, j] = qprev[j] + step
        each[1, 0, j] = -lim[L_VMAX, j]
        each[1, 1, j] = lim[L_VMAX, j]
    box[:, :] = each[0]
    _intersect(each[1], box, 1, tol, flags)
    if has_position:
        position_bounds(lim, q, qprev, dt, cfg[0], cfg[1], cfg[2] > 0.0, each[2])
        _intersect(each[2], box, 2, tol, flags)


@njit(cache=True)
def active_bounds(
    x: np.ndarray, box: np.ndarray, each: np.ndarray, n_limits: int, out: np.ndarray
) -> None:
    """``(joint, limit, side)`` (side 0 lower, 1 upper) of each bound ``x`` touches within
    1e-9, as :meth:`shellguide.limits.LimitSet.active`; ``out[0]`` is their number."""
    tol = 1e-9
    n = 0
    for j in range(x.shape[0]):
        v = x[j]
        if not (v <= box[0, j] + tol or v >= box[1, j] - tol):
            continue
        for k in range(n_limits):
            side = -1
            if abs(v - each[k, 1, j]) <= tol:
                side = 1
            elif abs(v - each[k, 0, j]) <= tol:
                side = 0
            if side >= 0:
                out[1 + 3 * n], out[2 + 3 * n], out[3 + 3 * n] = j, k, side
                n += 1
    out[0] = n
