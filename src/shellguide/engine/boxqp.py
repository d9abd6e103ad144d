"""Compiled solvers: an exact warm-started primal active-set box QP and damped least squares.

:func:`solve_box_qp` solves ``min 1/2 x^T H x + g^T x, lower <= x <= upper`` (``H``
symmetric positive definite: the controller's ``H`` carries at least 1e-9 on its diagonal,
:data:`shellguide.solvers.qp.MIN_REGULARISATION`). A primal active-set method: from the
previous tick's working set (each joint free, at its lower or at its upper bound) and a
feasible point, each iteration solves the equality-constrained problem on the free joints
(a Cholesky factorisation of ``H_FF``), steps to the nearest blocking bound if the step
leaves the box, and otherwise frees the bound whose multiplier has the wrong sign; it stops
on the exact optimum of the box QP (all multipliers of the right sign, a finite number of
steps). A joint whose box is a point stays fixed. :func:`dls` is eq. 9, the fallback.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shellguide.engine import _cache  # noqa: F401  (the cache keyed on every engine file)


@njit(cache=True)
def _cholesky_solve(
    H: np.ndarray, free: np.ndarray, nf: int, rhs: np.ndarray, L: np.ndarray
) -> bool:
    """Solve ``H[free][:, free] z = rhs`` (in place of ``rhs[:nf]``); ``False`` if not
    positive definite."""
    for i in range(nf):
        for k in range(i + 1):
            s = H[free[i], free[k]]
            for m in range(k):
                s -= L[i, m] * L[k, m]
            if i == k:
                if not s > 0.0:
                    return False
                L[i, i] = math.sqrt(s)
            else:
                L[i, k] = s / L[k, k]
    for i in range(nf):
        s = rhs[i]
        for m in range(i):
            s -= L[i, m] * rhs[m]
        rhs[i] = s / L[i, i]
    for i in range(nf - 1, -1, -1):
        s = rhs[i]
        for m in range(i + 1, nf):
            s -= L[m, i] * rhs[m]
        rhs[i] = s / L[i, i]
    return True


@njit(cache=True)
def _refine(
    H: np.ndarray,
    g: np.ndarray,
    x: np.ndarray,
    free: np.ndarray,
    nf: int,
    rhs: np.ndarray,
    L: np.ndarray,
) -> None:
    """One step of iterative refinement of the free joints' solve (the residual of
    ``H_FF x_F = -(g_F + H_FW x_W)`` solved with the same factor)."""
    for i in range(nf):
        s = -g[free[i]]
        for j in range(x.shape[0]):
            s -= H[free[i], j] * x[j]
        rhs[i] = s
    for i in range(nf):
        s = rhs[i]
        for m in range(i):
            s -= L[i, m] * rhs[m]
        rhs[i] = s / L[i, i]
    for i in range(nf - 1, -1, -1):
        s = rhs[i]
        for m in range(i + 1, nf):
            s -= L[m, i] * rhs[m]
        rhs[i] = s / L[i, i]
    for i in range(nf):
        x[free[i]] += rhs[i]


@njit(cache=True)
def _start(lower: np.ndarray, upper: np.ndarray, x: np.ndarray, working: np.ndarray) -> None:
    """The warm start: a joint whose box is a point is fixed; each fixed joint on its bound,
    each free one clipped into the box."""
    for j in range(x.shape[0]):
        lo, hi = lower[j], upper[j]
        if lo == hi:
            working[j] = -1
        if working[j] == -1:
            x[j] = lo
        elif working[j] == 1:
            x[j] = hi
        else:
            x[j] = min(max(x[j], lo), hi)


@njit(cache=True)
def _step_to_block(
    lower: np.ndarray,
    upper: np.ndarray,
    x: np.ndarray,
    working: np.ndarray,
    free: np.ndarray,
    nf: int,
    rhs: np.ndarray,
) -> bool:
    """If the step to the free joints' solution ``rhs`` leaves the box: step to the nearest
    blocking bound and fix that joint there (``True``)."""
    alpha, block = 1.0, -1
    for i in range(nf):
        j = free[i]
        p = rhs[i] - x[j]
        if p < 0.0 and rhs[i] < lower[j]:
            a = (lower[j] - x[j]) / p
            if a < alpha:
                alpha, block = a, j
        elif p > 0.0 and rhs[i] > upper[j]:
            a = (upper[j] - x[j]) / p
            if a < alpha:
                alpha, block = a, j
    if block < 0:
        return False
    side = 1
    for i in range(nf):
        if free[i] == block and rhs[i] < x[block]:
            side = -1
    step = max(alpha, 0.0)
    for i in range(nf):
        j = free[i]
        x[j] = min(max(x[j] + step * (rhs[i] - x[j]), lower[j]), upper[j])
    working[block] = side
    x[block] = lower[block] if side == -1 else upper[block]
    return True


@njit(cache=True)
def _wrong_multiplier(
    H: np.ndarray,
    g: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    x: np.ndarray,
    working: np.ndarray,
) -> int:
    """The fixed joint whose multiplier has the wrong sign by the most (its gradient pulls
    it into the box beyond the rounding of its own row), or -1 (optimal)."""
    worst, release = 0.0, -1
    for j in range(x.shape[0]):
        if working[j] == 0 or lower[j] == upper[j]:
            continue
        grad, size = g[j], abs(g[j])
        for k in range(x.shape[0]):
            grad += H[j, k] * x[k]
            size += abs(H[j, k] * x[k])
        wrong = (-grad if working[j] == -1 else grad) - 1e-13 * size
        if wrong > worst:
            worst, release = wrong, j
    return release


@njit(cache=True)
def solve_box_qp(
    H: np.ndarray,
    g: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    x: np.ndarray,
    working: np.ndarray,
    work: np.ndarray,
) -> int:
    """The box QP's optimum into ``x`` (its entry: a guess, clipped into the box first);
    ``working`` (nv, ints: -1 at lower, 1 at upper, 0 free) is the warm start in and the
    final working set out. Returns the iterations, or -1 (not positive definite, not
    finite, or no convergence within ``4 nv + 20`` iterations)."""
    n = g.shape[0]
    free = np.empty(n, dtype=np.int64)
    rhs = work[0:n]
    L = work[n : n + n * n].reshape(n, n)
    _start(lower, upper, x, working)
    for it in range(4 * n + 20):
        nf = 0
        for j in range(n):
            if working[j] == 0:
                free[nf] = j
                nf += 1
        for i in range(nf):
            s = -g[free[i]]
            for j in range(n):
                if working[j] != 0:
                    s -= H[free[i], j] * x[j]
            rhs[i] = s
        if not _cholesky_solve(H, free, nf, rhs, L):
            return -1
        if _step_to_block(lower, upper, x, working, free, nf, rhs):
            continue
        for i in range(nf):
            x[free[i]] = rhs[i]
        _refine(H, g, x, free, nf, rhs, L)
        release = _wrong_multiplier(H, g, lower, upper, x, working)
        if release < 0:
            for j in range(n):
                if not math.isfinite(x[j]):
                    return -1
            return it + 1
        working[release] = 0
    return -1


@njit(cache=True)
def _gauss_solve(A: np.ndarray, b: np.ndarray) -> bool:
    """Solve ``A y = b`` in place of ``b`` (partial pivoting); ``False`` if singular."""
    n = b.shape[0]
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[p, c]):
                p = r
        if not abs(A[p, c]) > 0.0:
            return False
        if p != c:
            for k in range(n):
                A[c, k], A[p, k] = A[p, k], A[c, k]
            b[c], b[p] = b[p], b[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            for k in range(c, n):
                A[r, k] -= f * A[c, k]
            b[r] -= f * b[c]
    for r in range(n - 1, -1, -1):
        s = b[r]
        for k in range(r + 1, n):
            s -= A[r, k] * b[k]
        b[r] = s / A[r, r]
    return True


@njit(cache=True)
def dls(W: np.ndarray, t: np.ndarray, damping: float, cols: np.ndarray, out: np.ndarray) -> bool:
    """Eq. 9 on the columns ``cols`` of ``W`` (m x nv): ``out[cols] += W^T (W W^T +
    lambda^2 I)^{-1} t`` (or the k x k form when ``m >= k``,
    :func:`shellguide.solvers.closed_form.damped_least_squares`); ``False`` if singular."""
    m, k = W.shape[0], cols.shape[0]
    if m < k:
        A = np.empty((m, m))
        for r in range(m):
            for c in range(m):
                s = 0.0
                for j in range(k):
                    s += W[r, cols[j]] * W[c, cols[j]]
                A[r, c] = s
            A[r, r] += damping
        y = t.copy()
        if not _gauss_solve(A, y):
            return False
        for j in range(k):
            s = 0.0
            for r in range(m):
                s += W[r, cols[j]] * y[r]
            out[cols[j]] += s
        return True
    A = np.empty((k, k))
    y = np.empty(k)
    for a in range(k):
        for b in range(k):
            s = 0.0
            for r in range(m):
                s += W[r, cols[a]] * W[r, cols[b]]
            A[a, b] = s
        A[a, a] += damping
        s = 0.0
        for r in range(m):
            s += W[r, cols[a]] * t[r]
        y[a] = s
    if not _gauss_solve(A, y):
        return False
    for a in range(k):
        out[cols[a]] += y[a]
    return True
