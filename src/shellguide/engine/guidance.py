"""Compiled guidance terms of the default QP, one function per term (docs/guidance.md).

Each function mirrors one Python term and reads its parameters from the packed shell row
(:mod:`shellguide.engine.pack`, filled from the controller's own task objects), so that a
change of a term's formula is a local edit here and the parity test
(``tests/engine/test_parity.py``) is the guard:

* :func:`low_pass`: :class:`shellguide.control.reading_filter.ReadingFilter`;
* :func:`shell_rows`: :class:`shellguide.tasks.shell.ShellTask` (eqs. 23-26, the deadband
  ramp and the direction objective's along/across rows);
* :func:`shell_yield`: :class:`shellguide.tasks.dominance.ShellYield`;
* :func:`axial_rows`: :class:`shellguide.tasks.axial.AxialTask`;
* :func:`relative_damping`: :class:`shellguide.tasks.damping.RelativeDamping`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shellguide.engine import _cache  # noqa: F401  (the cache keyed on every engine file)

# Float fields of a shell row (pack.SHELL_FLOATS long).
S_GAIN_T, S_GAIN_R, S_RANGE_T, S_RANGE_R = 12, 13, 14, 15
S_DEADBAND_T, S_DEADBAND_R, S_RAMP_T, S_RAMP_R = 16, 17, 18, 19
S_WEIGHT_T, S_WEIGHT_R, S_ROW_W0, S_ROW_W1, S_ROW_W2, S_WEIGHT_AXIAL, S_HOLD = (
    20,
    21,
    22,
    23,
    24,
    25,
    26,
)
SHELL_FLOATS = 28
# Int fields of a shell row.
I_PARENT, I_NDOFS, I_MT, I_MR = 0, 1, 2, 3
I_TINDEX, I_RINDEX, I_TROWS, I_RROWS = 4, 7, 10, 13  # three entries each
I_NUNSENSED, I_UNSENSED = 16, 17  # count, three rows
I_SPLIT, I_AXIAL_TASK, I_DAMPING_ROW = 20, 21, 22
I_BIT_ROT, I_BIT_TRANS, I_BIT_AXIAL = 23, 24, 25
SHELL_INTS = 28
#: Row slots of one shell in the stacked rows: translation 0-2, rotation 3-5, axial 6-8.
ROWS_PER_SHELL = 9


@njit(cache=True)
def smoothstep(x: float) -> float:
    """``3 x^2 - 2 x^3`` on [0, 1] (:func:`shellguide.tasks.shaping.smoothstep`)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


@njit(cache=True)
def deadband_ramp(norm: float, deadband: float, width: float) -> tuple[float, float]:
    """``(excess, weight)`` (:func:`shellguide.tasks.shaping.deadband_ramp`)."""
    excess = norm - deadband
    if not excess > 0.0:
        return 0.0, 0.0
    if width <= 0.0:
        return excess, 1.0
    return excess, smoothstep(excess / width)


@njit(cache=True)
def _norm(values: np.ndarray, si: np.ndarray, first: int, count: int) -> float:
    total = 0.0
    for k in range(count):
        v = values[si[first + k]]
        total += v * v
    return math.sqrt(total)


@njit(cache=True)
def low_pass(
    alpha: float,
    present: np.ndarray,
    values: np.ndarray,
    state: np.ndarray,
    has_state: np.ndarray,
    ndofs: np.ndarray,
) -> None:
    """``y += alpha (x - y)`` per present reading, in place; an absent one forgets its state
    (the filter then restarts from neutral)."""
    for k in range(values.shape[0]):
        if not present[k]:
            has_state[k] = 0
            continue
        if not has_state[k]:
            state[k, :] = 0.0
            has_state[k] = 1
        for d in range(ndofs[k]):
            state[k, d] += alpha * (values[k, d] - state[k, d])
            values[k, d] = state[k, d]


@njit(cache=True)
def _copy_rows(
    jl: np.ndarray,
    si: np.ndarray,
    first: int,
    count: int,
    mask: np.ndarray,
    rows: np.ndarray,
    slot: int,
) -> None:
    for k in range(count):
        src = jl[si[first + k]]
        for c in range(jl.shape[1]):
            rows[slot + k, c] = src[c] if mask[c] else 0.0


@njit(cache=True)
def shell_rows(
    sf: np.ndarray,
    si: np.ndarray,
    masks: np.ndarray,
    jl: np.ndarray,
    values: np.ndarray,
    present: bool,
    rows: np.ndarray,
    target: np.ndarray,
    scale: np.ndarray,
    active: np.ndarray,
) -> float:
    """One shell's translation and rotation rows (slots 0-2 and 3-5 of ``rows``), targets,
    row factors and active flags ``active[0]`` (translation), ``active[1]`` (rotation); the
    translation ramp (:class:`shellguide.tasks.shell.ShellTask`)."""
    hold = sf[S_HOLD]
    active[0] = 0
    active[1] = 0
    if not present:
        if hold <= 0.0:
            return 0.0
        values = np.zeros(values.shape[0])
    ramp_t = 0.0
    mt, mr = si[I_MT], si[I_MR]
    if mt > 0:
        norm = _norm(values, si, I_TINDEX, mt)
        excess, ramp = deadband_ramp(norm, sf[S_DEADBAND_T], sf[S_RAMP_T])
        if excess > 0.0 or hold > 0.0:
            active[0] = 1
            ramp_t = hold + ramp * (1.0 - hold)
            split = si[I_SPLIT] == 1
            for k in range(mt):
                w = sf[S_ROW_W0 + k] if split else 1.0
                scale[k] = hold + ramp * (w - hold)
            if excess == 0.0:
                _copy_rows(jl, si, I_TROWS, mt, masks[0], rows, 0)
                target[0:mt] = 0.0
            elif split:
                _copy_rows(jl, si, I_TROWS, mt, masks[0], rows, 0)
                dx = values[si[I_TINDEX]] / norm
                dy = values[si[I_TINDEX + 1]] / norm
                for c in range(rows.shape[1]):
                    r0, r1 = rows[0, c], rows[1, c]
                    rows[0, c] = dx * r0 + dy * r1
                    rows[1, c] = -dy * r0 + dx * r1
                target[0] = sf[S_GAIN_T] * excess
                target[1] = 0.0
            else:
                _copy_rows(jl, si, I_TROWS, mt, masks[0], rows, 0)
                speed = sf[S_GAIN_T] * excess
                for k in range(mt):
                    target[k] = values[si[I_TINDEX + k]] * (speed / norm)
    if mr > 0:
        norm = _norm(values, si, I_RINDEX, mr)
        excess, ramp = deadband_ramp(norm, sf[S_DEADBAND_R], sf[S_RAMP_R])
        if excess > 0.0 or hold > 0.0:
            active[1] = 1
            factor = hold + ramp * (1.0 - hold)
            _copy_rows(jl, si, I_RROWS, mr, masks[1], rows, 3)
            gain = sf[S_GAIN_R] * excess
            for k in range(mr):
                scale[3 + k] = factor
                target[3 + k] = values[si[I_RINDEX + k]] * (gain / norm) if excess > 0.0 else 0.0
    return ramp_t


@njit(cache=True)
def _excess(sf: np.ndarray, si: np.ndarray, values: np.ndarray, present: bool) -> float:
    mt = si[I_MT]
    if not present or mt == 0:
        return 0.0
    norm = _norm(values, si, I_TINDEX, mt)
    return norm - sf[S_DEADBAND_T] if norm > sf[S_DEADBAND_T] else 0.0


@njit(cache=True)
def shell_yield(
    high: float,
    low: float,
    sf: np.ndarray,
    si: np.ndarray,
    values: np.ndarray,
    present: np.ndarray,
    ramps: np.ndarray,
    scale: np.ndarray,
    active: np.ndarray,
    excess: np.ndarray,
) -> None:
    """Each shell's weights and ramp times its dominance factor ``f_i``
    (:class:`shellguide.tasks.dominance.ShellYield`)."""
    ns = sf.shape[0]
    for k in range(ns):
        excess[k] = _excess(sf[k], si[k], values[k], present[k] != 0)
    largest = excess[:ns].max()
    for k in range(ns):
        e = excess[k]
        other = largest
        if not e < largest:
            other = 0.0
            for m in range(ns):
                if m != k and excess[m] > other:
                    other = excess[m]
        f = 1.0
        if sf[k, S_HOLD] <= 0.0 and other > 0.0:
            f = smoothstep((e / other - low) / (high - low))
        if f == 1.0:
            continue
        ramps[k] *= f
        if active[k, 1]:
            for r in range(si[k, I_MR]):
                scale[k, 3 + r] *= f
        if active[k, 0]:
            for r in range(si[k, I_MT]):
                scale[k, r] *= f


@njit(cache=True)
def axial_rows(
    k: int,
    sf: np.ndarray,
    si: np.ndarray,
    jl: np.ndarray,
    ramps: np.ndarray,
    rows: np.ndarray,
    scale: np.ndarray,
) -> bool:
    """Shell ``k``'s unsensed rows (slots 6-8), following its ramp and yielding to the
    others' (:class:`shellguide.tasks.axial.AxialTask`); whether the term is active."""
    ramp = ramps[k]
    for m in range(ramps.shape[0]):
        if m != k:
            ramp *= 1.0 - ramps[m]
    n = si[k, I_NUNSENSED]
    if not (ramp > 0.0 and sf[k, S_WEIGHT_AXIAL] > 0.0 and n > 0):
        return False
    for r in range(n):
        rows[6 + r, :] = jl[si[k, I_UNSENSED + r]]
        scale[6 + r] = ramp
    return True


@njit(cache=True)
def _dot(a: np.ndarray, b: np.ndarray) -> float:
    total = 0.0
    for c in range(a.shape[0]):
        total += a[c] * b[c]
    return total


@njit(cache=True)
def _along_gain(
    rho: float, sf: np.ndarray, si: np.ndarray, jl: np.ndarray, rows: np.ndarray, scale: np.ndarray
) -> float:
    g, n = rows[0], rows[1]
    gg, gn, nn = _dot(g, g), _dot(g, n), _dot(n, n)
    if gg <= 0.0:
        return gg
    axial = si[I_DAMPING_ROW]
    gg_p = gg
    if axial >= 0:
        u = jl[axial]
        gu, nu, uu = _dot(g, u), _dot(n, u), _dot(u, u)
        uu += 1e-6 * gg
        gg_p, gn, nn = gg - gu * gu / uu, gn - gu * nu / uu, nn - nu * nu / uu
    w_n = sf[S_WEIGHT_T] * scale[1]
    floor = 0.1 * gg
    h = gg_p
    for _ in range(2):
        h = gg_p - w_n * gn * gn / (rho * max(h, floor) + w_n * nn)
    return max(h, floor)


@njit(cache=True)
def relative_damping(
    rho: float,
    sf: np.ndarray,
    si: np.ndarray,
    jl: np.ndarray,
    rows: np.ndarray,
    scale: np.ndarray,
    active: np.ndarray,
    ramps: np.ndarray,
) -> float:
    """``lambda^2 = rho sum_i c_i a_i^2`` (:class:`shellguide.tasks.damping.RelativeDamping`)."""
    total = 0.0
    for k in range(sf.shape[0]):
        c = ramps[k]
        if not active[k, 0] or c <= 0.0:
            continue
        block = rows[k * ROWS_PER_SHELL : k * ROWS_PER_SHELL + 3]
        if si[k, I_SPLIT] == 1:
            total += c * _along_gain(rho, sf[k], si[k], jl[k], block, scale[k])
        else:
            mt = si[k, I_MT]
            sq = 0.0
            for r in range(mt):
                sq += _dot(block[r], block[r])
            total += c * sq / mt
    return rho * total
