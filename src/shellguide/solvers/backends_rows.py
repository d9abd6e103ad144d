"""The direct back-ends' problems with general rows ``G x <= h`` beside the box.

Each direct back-end (:mod:`shellguide.solvers.backends`) keeps its box-only problem as it
was (same calls, same cost) and, on the first tick with rows, sets up a second persistent
problem of this module with ``G`` of its fixed shape (the collision limit's ``max_rows``;
unused rows ``G = 0, h = inf`` bind nothing), updated in place on later ticks with rows.
Infinite ``h`` is passed as each solver's own infinity.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from shellguide.solvers.backend_protocol import QPResult

__all__ = ["DaqpRows", "OsqpRows", "ProxqpRows", "quadprog_rows"]

Array = NDArray[np.float64]

#: What the solvers below take for an unbounded side (each treats |b| >= 1e20 as infinite).
_BIG = 1e20


class DaqpRows:
    """One ``daqp.Model`` with the rows as its constraint matrix (simple bounds first)."""

    def __init__(self, daqp: Any, nv: int, settings: dict[str, Any]) -> None:
        self._daqp, self._nv, self._settings = daqp, nv, settings
        self._model: Any = None
        self._upper = np.zeros(0)
        self._lower = np.zeros(0)

    def solve(self, H: Array, g: Array, lb: Array, ub: Array, G: Array, h: Array) -> QPResult:
        nv, m = self._nv, len(h)
        if len(self._upper) != nv + m:
            self._upper, self._lower, self._model = np.zeros(nv + m), np.zeros(nv + m), None
        upper, lower = self._upper, self._lower
        upper[:nv], lower[:nv] = ub, lb
        np.minimum(h, _BIG, out=upper[nv:])
        lower[nv:] = -_BIG
        model = self._model
        if model is None:
            model = self._daqp.Model()
            flag, _ = model.setup(H, g, G, upper, lower)
            if flag < 0:
                return QPResult(None, f"daqp setup exitflag {flag}")
            model.settings = self._settings
            self._model = model
        else:
            flag = model.update(H=H, f=g, A=G, bupper=upper, blower=lower)
            if flag < 0:
                self._model = None
                return QPResult(None, f"daqp update exitflag {flag}")
        x, _, exitflag, info = model.solve()
        iterations = int(info["iterations"]) if "iterations" in info else None
        if exitflag < 1:
            self._model = None
            return QPResult(None, f"daqp exitflag {exitflag}")
        return QPResult(x, "solved", iterations)


class ProxqpRows:
    """A persistent proxsuite dense problem with the rows as inequalities and the native box,
    with the box-only problem's settings."""

    def __init__(self, proxqp: Any, nv: int, template: Any) -> None:
        self._proxqp, self._nv, self._template = proxqp, nv, template
        self._qp: Any = None
        self._lower = np.zeros(0)
        self._upper = np.zeros(0)

    def _make(self, m: int) -> Any:
        qp = self._proxqp.dense.QP(self._nv, 0, m, True)
        for key in (
            "eps_abs",
            "eps_rel",
            "check_duality_gap",
            "eps_duality_gap_abs",
            "eps_duality_gap_rel",
            "max_iter",
            "verbose",
        ):
            setattr(qp.settings, key, getattr(self._template.settings, key))
        return qp

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, G: Array, h: Array, x0: Array | None
    ) -> QPResult:
        m = len(h)
        fresh = self._qp is None or len(self._upper) != m
        if fresh:
            self._qp = self._make(m)
            self._lower, self._upper = np.full(m, -_BIG), np.zeros(m)
        np.minimum(h, _BIG, out=self._upper)
        qp = self._qp
        if fresh:
            qp.init(H, g, None, None, G, self._lower, self._upper, lb, ub)
            qp.solve()
        else:
            qp.update(H=H, g=g, C=G, l=self._lower, u=self._upper, l_box=lb, u_box=ub)
            qp.solve(x0, None, None) if x0 is not None else qp.solve()
        status = qp.results.info.status
        if status != self._proxqp.QPSolverOutput.PROXQP_SOLVED:
            self._qp = None
            return QPResult(None, f"proxqp {status.name}")
        return QPResult(np.array(qp.results.x), "solved", int(qp.results.info.iter))


class OsqpRows:
    """A persistent OSQP problem with constraint matrix ``[I; G]`` (``G`` stored dense, so
    the sparsity pattern is fixed and ``Ax`` is updated in place)."""

    def __init__(self, osqp: Any, sparse: Any, nv: int, settings: dict[str, Any]) -> None:
        self._osqp, self._sparse, self._nv, self._settings = osqp, sparse, nv, settings
        self._problem: Any = None
        self._m = -1
        rows, cols = np.triu_indices(nv)
        order = np.lexsort((rows, cols))
        self._P_rows, self._P_cols = rows[order], cols[order]

    def _setup(self, H: Array, g: Array, G: Array, lower: Array, upper: Array) -> None:
        nv, m, sparse = self._nv, len(G), self._sparse
        P = sparse.csc_matrix(
            (H[self._P_rows, self._P_cols], (self._P_rows, self._P_cols)), shape=(nv, nv)
        )
        # column j: the identity's 1 at row j, then G[:, j] (every entry, zeros included)
        data = np.empty((nv, 1 + m))
        data[:, 0] = 1.0
        data[:, 1:] = G.T
        indices = np.empty((nv, 1 + m), dtype=np.int64)
        indices[:, 0] = np.arange(nv)
        indices[:, 1:] = nv + np.arange(m)
        indptr = np.arange(0, nv * (1 + m) + 1, 1 + m)
        A = sparse.csc_matrix((data.ravel(), indices.ravel(), indptr), shape=(nv + m, nv))
        problem = self._osqp.OSQP()
        problem.setup(P=P, q=g, A=A, l=lower, u=upper, **self._settings)
        self._problem, self._m = problem, m
        self._data = data

    def solve(self, H: Array, g: Array, lb: Array, ub: Array, G: Array, h: Array) -> QPResult:
        m = len(h)
        lower = np.concatenate([lb, np.full(m, -np.inf)])
        upper = np.concatenate([ub, np.minimum(h, _BIG)])
        try:
            if self._problem is None or self._m != m:
                self._setup(H, g, G, lower, upper)
            else:
                self._data[:, 1:] = G.T
                self._problem.update(
                    Px=H[self._P_rows, self._P_cols], Ax=self._data.ravel(), q=g, l=lower, u=upper
                )
            result = self._problem.solve(raise_error=False)
        except Exception as exc:  # a back-end failure is a status, never a crash
            self._problem = None
            return QPResult(None, f"osqp raised {type(exc).__name__}: {exc}")
        if result.info.status_val != 1 or result.x is None:
            self._problem = None
            return QPResult(None, f"osqp {result.info.status}")
        return QPResult(np.array(result.x, dtype=np.float64), "solved", int(result.info.iter))


def quadprog_rows(
    solve_qp: Any, H: Array, g: Array, lb: Array, ub: Array, G: Array, h: Array
) -> QPResult:
    """quadprog with ``x >= lb``, ``-x >= -ub`` and ``-G x >= -h`` for the finite rows."""
    used = np.isfinite(h)
    n = len(lb)
    eye = np.eye(n)
    fixed = lb == ub
    free = ~fixed
    C = np.hstack([eye[:, fixed], eye[:, free], -eye[:, free], -G[used].T])
    b = np.concatenate([lb[fixed], lb[free], -ub[free], -h[used]])
    try:
        out = solve_qp(H, -g, C, b, int(fixed.sum()))
    except ValueError as exc:
        return QPResult(None, f"quadprog: {exc}")
    return QPResult(np.asarray(out[0], dtype=np.float64), "solved", int(out[3][0]))
