"""QP back-ends: one interface, direct implementations, a registry with its own import probes.

Every back-end solves ``min 1/2 x^T H x + g^T x, lb <= x <= ub`` (and, on ticks with
collision rows, ``G x <= h``: :mod:`shellguide.solvers.backends_rows`) and returns a
:class:`QPResult`. ``daqp`` (default) is called through its own API, one persistent
``daqp.Model`` updated in place each tick and warm-started from the previous active set: a dual
active-set method, exact on this box-constrained problem and measured fastest here
(docs/performance.md). ``proxqp`` keeps one persistent proxsuite problem with native box
constraints and warm-starts from the previous solution. ``osqp`` keeps one persistent OSQP
problem, updated in place; ``quadprog`` is called directly with its constraint matrix built
once. Every other installed qpsolvers back-end goes through ``qpsolvers.solve_problem`` with
tolerances tightened for small decision variables, warm-started where the solver accepts an
initial guess.

A back-end only solves; whether its answer is used (finite, right shape, inside the box within
tolerance, within the time budget) is decided next to the solve, by
:class:`shellguide.solvers.qp.QPSolver`.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from shellguide.core.errors import BackendNotInstalledError
from shellguide.solvers.backend_protocol import QPBackend, QPResult
from shellguide.solvers.backends_rows import DaqpRows, OsqpRows, ProxqpRows, quadprog_rows

__all__ = [
    "DIRECT_BACKENDS",
    "DaqpBackend",
    "OsqpBackend",
    "ProxqpBackend",
    "QPBackend",
    "QPResult",
    "QpsolversBackend",
    "QuadprogBackend",
    "available_backends",
    "box_constraints_with_equalities",
    "make_backend",
    "register_backend",
]

Array = NDArray[np.float64]
Opt = Array | None


class DaqpBackend(QPBackend):
    """DAQP through its own API; box bounds as simple bounds (no constraint rows).

    One ``daqp.Model`` is set up on the first solve and then updated in place: no workspace
    allocation per tick, and the previous tick's active set warm-starts the next one (an
    active-set method still terminates on the exact optimum; the warm start only saves
    iterations). After a failure the model is set up afresh on the next solve.
    """

    name = "daqp"
    numpy_free = True  # daqp's own update/solve calls and a dict lookup
    reads_x0 = False  # warm-started from its own previous active set
    takes_rows = True

    def __init__(self, nv: int, **settings: Any) -> None:
        import daqp

        self._daqp = daqp
        self._model: Any = None
        self._A = np.zeros((0, nv))
        self.settings = {"primal_tol": 1e-10, **settings}
        self._primal_tol = float(self.settings["primal_tol"])
        self._rows = DaqpRows(daqp, nv, self.settings)

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Opt, G: Opt = None, h: Opt = None
    ) -> QPResult:
        if G is not None and h is not None:  # the rows' own model; the box-only one unchanged
            return self._rows.solve(H, g, lb, ub, G, h)
        model = self._model
        if model is None:
            model = self._daqp.Model()
            flag, _ = model.setup(H, g, self._A, ub, lb)
            if flag < 0:
                return QPResult(None, f"daqp setup exitflag {flag}")
            model.settings = self.settings
            self._model = model
        else:
            flag = model.update(H=H, f=g, bupper=ub, blower=lb)
            if flag < 0:
                self._model = None
                return QPResult(None, f"daqp update exitflag {flag}")
        x, _, exitflag, info = model.solve()
        iterations = int(info["iterations"]) if "iterations" in info else None
        if exitflag < 1:
            self._model = None
            return QPResult(None, f"daqp exitflag {exitflag}")
        # exit flag >= 1: primal feasible to primal_tol (a dual active-set method stops there)
        return QPResult(x, "solved", iterations, within=self._primal_tol)


class ProxqpBackend(QPBackend):
    """A persistent proxsuite dense problem with native box constraints, warm-started."""

    name = "proxqp"
    takes_rows = True

    def __init__(self, nv: int, eps_abs: float = 1e-10, **settings: Any) -> None:
        from proxsuite import proxqp

        self._proxqp = proxqp
        self._qp = proxqp.dense.QP(nv, 0, 0, True)
        self._qp.settings.eps_abs = eps_abs
        self._qp.settings.eps_rel = 0.0
        # Small primal and dual residuals alone let a bound's multiplier sit on an inactive
        # bound: answers off by ~4e-6 rad/s were measured. The duality gap closes that.
        self._qp.settings.check_duality_gap = True
        self._qp.settings.eps_duality_gap_abs = eps_abs
        self._qp.settings.eps_duality_gap_rel = 0.0
        # A tick must end: proxsuite's default iteration cap took 24 s on an infeasible box;
        # the benchmark's ticks take at most 13 iterations (median 7).
        self._qp.settings.max_iter = 200
        self._qp.settings.verbose = False
        for key, value in settings.items():
            setattr(self._qp.settings, key, value)
        self._initialised = False
        self._rows = ProxqpRows(proxqp, nv, self._qp)

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Opt, G: Opt = None, h: Opt = None
    ) -> QPResult:
        if G is not None and h is not None:
            return self._rows.solve(H, g, lb, ub, G, h, x0)
        qp = self._qp
        if not self._initialised:
            qp.init(H, g, None, None, None, None, None, lb, ub)
            self._initialised = True
            qp.solve()
        else:
            qp.update(H=H, g=g, l_box=lb, u_box=ub)
            qp.solve(x0, None, None) if x0 is not None else qp.solve()
        status = qp.results.info.status
        if status != self._proxqp.QPSolverOutput.PROXQP_SOLVED:
            return QPResult(None, f"proxqp {status.name}")
        return QPResult(np.array(qp.results.x), "solved", int(qp.results.info.iter))


class OsqpBackend(QPBackend):
    """A persistent OSQP problem (box as the identity constraint matrix), updated in place and
    warm-started, with tight tolerances.

    At qpsolvers' default settings OSQP's ADMM stops far from the optimum (4e-3 rad/s in the
    benchmark, 0.96 rad/s seen on saturated ticks elsewhere); with ``eps_abs = eps_rel = 1e-10``
    the worst error the benchmark measures is ~3e-9 rad/s. Solution polishing is off: it did
    not improve on that materially (2e-9), and OSQP 1.1 then prints a line to stdout on every
    tick without an active bound, whatever ``verbose`` says.
    """

    name = "osqp"
    takes_rows = True

    def __init__(self, nv: int, **settings: Any) -> None:
        import osqp
        import scipy.sparse as sparse

        self._osqp = osqp
        self._sparse = sparse
        self.nv = nv
        rows, cols = np.triu_indices(nv)
        order = np.lexsort((rows, cols))  # CSC order: by column, then row
        self._rows, self._cols = rows[order], cols[order]
        self.settings = {
            "eps_abs": 1e-10,
            "eps_rel": 1e-10,
            "polishing": False,
            "max_iter": 20000,
            "verbose": False,
            "warm_starting": True,
            **settings,
        }
        self._problem: Any = None
        self._with_rows = OsqpRows(osqp, sparse, nv, self.settings)

    def _setup(self, H: Array, g: Array, lb: Array, ub: Array) -> None:
        sparse = self._sparse
        P = sparse.csc_matrix(
            (H[self._rows, self._cols], (self._rows, self._cols)), shape=(self.nv, self.nv)
        )
        problem = self._osqp.OSQP()
        problem.setup(
            P=P, q=g, A=sparse.identity(self.nv, format="csc"), l=lb, u=ub, **self.settings
        )
        self._problem = problem

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Opt, G: Opt = None, h: Opt = None
    ) -> QPResult:
        if G is not None and h is not None:
            return self._with_rows.solve(H, g, lb, ub, G, h)
        try:
            if self._problem is None:
                self._setup(H, g, lb, ub)
            else:
                self._problem.update(Px=H[self._rows, self._cols], q=g, l=lb, u=ub)
            result = self._problem.solve(raise_error=False)
        except Exception as exc:  # a back-end failure is a status, never a crash
            self._problem = None
            return QPResult(None, f"osqp raised {type(exc).__name__}: {exc}")
        if result.info.status_val != 1 or result.x is None:  # 1: OSQP_SOLVED
            self._problem = None
            return QPResult(None, f"osqp {result.info.status}")
        return QPResult(np.array(result.x, dtype=np.float64), "solved", int(result.info.iter))


class QuadprogBackend(QPBackend):
    """quadprog (Goldfarb-Idnani dual active set, exact) through its own API.

    The box is ``x >= lb`` and ``-x >= -ub`` with the constraint matrix built once; a joint
    whose box collapsed to a point (``lb == ub``, as :class:`~shellguide.limits.LimitSet`
    yields on a conflict) becomes an equality, which quadprog needs (it reports the two
    opposite inequalities as inconsistent).
    """

    name = "quadprog"
    takes_rows = True

    def __init__(self, nv: int, **settings: Any) -> None:
        import quadprog

        if settings:
            raise ValueError(f"quadprog takes no settings, got {sorted(settings)}")
        self._solve_qp = quadprog.solve_qp
        self._C = np.hstack([np.eye(nv), -np.eye(nv)])
        self._b = np.zeros(2 * nv)
        self._a = np.zeros(nv)
        self.nv = nv

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Opt, G: Opt = None, h: Opt = None
    ) -> QPResult:
        if G is not None and h is not None:
            return quadprog_rows(self._solve_qp, H, g, lb, ub, G, h)
        np.negative(g, out=self._a)
        fixed = lb == ub
        if fixed.any():
            C, b, meq = box_constraints_with_equalities(lb, ub, fixed)
        else:
            nv = self.nv
            self._b[:nv] = lb
            np.negative(ub, out=self._b[nv:])
            C, b, meq = self._C, self._b, 0
        try:
            out = self._solve_qp(H, self._a, C, b, meq)
        except ValueError as exc:  # inconsistent constraints or a non-definite H
            return QPResult(None, f"quadprog: {exc}")
        return QPResult(np.asarray(out[0], dtype=np.float64), "solved", int(out[3][0]))


def box_constraints_with_equalities(
    lb: Array, ub: Array, fixed: NDArray[np.bool_]
) -> tuple[Array, Array, int]:
    """quadprog's ``(C, b, meq)`` for ``lb <= x <= ub`` with ``x_j = lb_j`` where ``fixed``:
    the equalities first, then ``x >= lb`` and ``-x >= -ub`` for the other joints."""
    n = len(lb)
    eye = np.eye(n)
    free = ~fixed
    C = np.hstack([eye[:, fixed], eye[:, free], -eye[:, free]])
    b = np.concatenate([lb[fixed], lb[free], -ub[free]])
    return C, b, int(fixed.sum())


#: Settings that make qpsolvers back-ends accurate on joint velocities of a few rad/s.
_TIGHT: dict[str, dict[str, Any]] = {
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 20000},
    "proxqp": {
        "eps_abs": 1e-10,
        "eps_rel": 0.0,
        "check_duality_gap": True,
        "eps_duality_gap_abs": 1e-10,
        "eps_duality_gap_rel": 0.0,
    },
    "clarabel": {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10},
    "piqp": {"eps_abs": 1e-10, "eps_rel": 1e-10},
    "highs": {},
    "quadprog": {},
    "daqp": {"primal_tol": 1e-10},
}


class QpsolversBackend(QPBackend):
    """Any qpsolvers back-end, with tight tolerances and the previous solution as a guess."""

    takes_rows = True

    def __init__(self, solver: str, **settings: Any) -> None:
        import qpsolvers

        self._qpsolvers = qpsolvers
        self.name = solver
        self.settings = {**_TIGHT.get(solver, {}), **settings}

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Opt, G: Opt = None, h: Opt = None
    ) -> QPResult:
        if G is not None and h is not None:
            used = np.isfinite(h)
            G, h = (G[used], h[used]) if used.any() else (None, None)
        problem = self._qpsolvers.Problem(H, g, G=G, h=h, lb=lb, ub=ub)
        try:
            sol = self._qpsolvers.solve_problem(
                problem, solver=self.name, initvals=x0, **self.settings
            )
        except Exception as exc:  # a back-end failure is a status, never a crash
            return QPResult(None, f"{self.name} raised {type(exc).__name__}: {exc}")
        if not sol.found or sol.x is None:
            return QPResult(None, f"{self.name} found no solution")
        return QPResult(np.asarray(sol.x, dtype=np.float64), "solved")


#: Back-ends with a direct (non-qpsolvers) implementation: name -> (factory, module probed).
_REGISTRY: dict[str, tuple[Callable[..., QPBackend], str]] = {
    "daqp": (DaqpBackend, "daqp"),
    "proxqp": (ProxqpBackend, "proxsuite"),
    "osqp": (OsqpBackend, "osqp"),
    "quadprog": (QuadprogBackend, "quadprog"),
}

#: Names of the direct back-ends.
DIRECT_BACKENDS: tuple[str, ...] = tuple(_REGISTRY)

_qpsolvers_names: list[str] | None = None


def register_backend(name: str, factory: Callable[..., QPBackend], module: str) -> None:
    """Make ``backend=name`` build ``factory(nv, **settings)`` when ``module`` is importable."""
    _REGISTRY[name] = (factory, module)


def _installed(module: str) -> bool:
    try:  # a probe: the module is found without importing it
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def _qpsolvers_backends() -> list[str]:
    """qpsolvers' installed solvers (its import is slow: asked once)."""
    global _qpsolvers_names
    if _qpsolvers_names is None:
        if not _installed("qpsolvers"):
            _qpsolvers_names = []
        else:
            import qpsolvers

            _qpsolvers_names = list(qpsolvers.available_solvers)
    return _qpsolvers_names


def available_backends() -> list[str]:
    """Installed QP back-ends: the direct ones whose module imports, and every solver
    qpsolvers finds (``daqp``, ``proxqp``, ``osqp`` and ``quadprog`` always get the direct
    implementation)."""
    names = {n for n, (_, module) in _REGISTRY.items() if _installed(module)}
    return sorted(names | set(_qpsolvers_backends()))


def make_backend(name: str, nv: int, **settings: Any) -> QPBackend:
    """Build a back-end by name.

    Raises
    ------
    BackendNotInstalledError
        If the back-end is not installed, listing those that are (a ``ValueError``).
    """
    entry = _REGISTRY.get(name)
    if entry is not None and _installed(entry[1]):
        return entry[0](nv, **settings)
    if entry is None and name in _qpsolvers_backends():
        return QpsolversBackend(name, **settings)
    raise BackendNotInstalledError(name, available_backends())
