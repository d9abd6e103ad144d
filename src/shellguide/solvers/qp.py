"""The whole-body QP: every shell term, damping and the hard limits in one problem per tick.

.. math::

    \\min_{\\dot q}\\; \\sum_{\\text{terms}} w \\,\\lVert J \\dot q - t \\rVert^2
    + \\lambda^2 \\lVert \\dot q \\rVert^2
    \\quad \\text{s.t.}\\quad l \\le \\dot q \\le u

with ``l, u`` the intersection of the acceleration, velocity and position boxes
(:class:`shellguide.limits.LimitSet`). Written as ``min 1/2 x^T H x + g^T x`` with
``H = sum w J^T J + lambda^2 I`` and ``g = -sum w J^T t``; only box constraints, so every
back-end gets them as bounds, not as inequality rows.

Back-ends
---------
``daqp`` (default) is called through its own API, one persistent ``daqp.Model`` updated in
place each tick and warm-started from the previous active set: a dual active-set method, exact
on this box-constrained problem and measured fastest here (docs/performance.md). ``proxqp``
keeps one persistent proxsuite problem with native box constraints and warm-starts from the previous
solution. ``osqp`` keeps one persistent OSQP problem, updated in place; ``quadprog``
is called directly with its constraint matrix built once. Every other installed qpsolvers
back-end goes through ``qpsolvers.solve_problem`` with tolerances tightened for small decision
variables, warm-started where the solver accepts an initial guess.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from shellguide.tasks import TaskTerm, TermStack

__all__ = [
    "BACKENDS",
    "DaqpBackend",
    "OsqpBackend",
    "ProxqpBackend",
    "QPBackend",
    "QPSolver",
    "QpsolversBackend",
    "QuadprogBackend",
    "available_backends",
    "box_constraints_with_equalities",
    "make_backend",
]

Array = NDArray[np.float64]

#: Minimum diagonal regularisation of H, so that the QP stays strictly convex with zero damping.
MIN_REGULARISATION = 1e-9


class QPBackend(ABC):
    """A QP solver for ``min 1/2 x^T H x + g^T x, lb <= x <= ub``."""

    name: str

    @abstractmethod
    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Array | None
    ) -> tuple[Array | None, str]:
        """Return ``(x, status)``; ``x`` is ``None`` when the solver failed."""


class DaqpBackend(QPBackend):
    """DAQP through its own API; box bounds as simple bounds (no constraint rows).

    One ``daqp.Model`` is set up on the first solve and then updated in place: no workspace
    allocation per tick, and the previous tick's active set warm-starts the next one (an
    active-set method still terminates on the exact optimum; the warm start only saves
    iterations). After a failure the model is set up afresh on the next solve.
    """

    name = "daqp"

    def __init__(self, nv: int, **settings: Any) -> None:
        import daqp

        self._daqp = daqp
        self._model: Any = None
        self._A = np.zeros((0, nv))
        self.settings = {"primal_tol": 1e-10, **settings}

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Array | None
    ) -> tuple[Array | None, str]:
        model = self._model
        if model is None:
            model = self._daqp.Model()
            flag, _ = model.setup(H, g, self._A, ub, lb)
            if flag < 0:
                return None, f"daqp setup exitflag {flag}"
            model.settings = self.settings
            self._model = model
        else:
            flag = model.update(H=H, f=g, bupper=ub, blower=lb)
            if flag < 0:
                self._model = None
                return None, f"daqp update exitflag {flag}"
        x, _, exitflag, _ = model.solve()
        if exitflag < 1:
            self._model = None
            return None, f"daqp exitflag {exitflag}"
        return x, "solved"


class ProxqpBackend(QPBackend):
    """A persistent proxsuite dense problem with native box constraints, warm-started."""

    name = "proxqp"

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

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Array | None
    ) -> tuple[Array | None, str]:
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
            return None, f"proxqp {status.name}"
        return np.array(qp.results.x), "solved"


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
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Array | None
    ) -> tuple[Array | None, str]:
        try:
            if self._problem is None:
                self._setup(H, g, lb, ub)
            else:
                self._problem.update(Px=H[self._rows, self._cols], q=g, l=lb, u=ub)
            result = self._problem.solve(raise_error=False)
        except Exception as exc:  # a back-end failure is a status, never a crash
            self._problem = None
            return None, f"osqp raised {type(exc).__name__}: {exc}"
        if result.info.status_val != 1 or result.x is None:  # 1: OSQP_SOLVED
            self._problem = None
            return None, f"osqp {result.info.status}"
        return np.array(result.x, dtype=np.float64), "solved"


class QuadprogBackend(QPBackend):
    """quadprog (Goldfarb-Idnani dual active set, exact) through its own API.

    The box is ``x >= lb`` and ``-x >= -ub`` with the constraint matrix built once; a joint
    whose box collapsed to a point (``lb == ub``, as :class:`~shellguide.limits.LimitSet`
    yields on a conflict) becomes an equality, which quadprog needs (it reports the two
    opposite inequalities as inconsistent).
    """

    name = "quadprog"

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
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Array | None
    ) -> tuple[Array | None, str]:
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
            x = self._solve_qp(H, self._a, C, b, meq)[0]
        except ValueError as exc:  # inconsistent constraints or a non-definite H
            return None, f"quadprog: {exc}"
        return np.asarray(x, dtype=np.float64), "solved"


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

    def __init__(self, solver: str, **settings: Any) -> None:
        import qpsolvers

        self._qpsolvers = qpsolvers
        self.name = solver
        self.settings = {**_TIGHT.get(solver, {}), **settings}

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Array | None
    ) -> tuple[Array | None, str]:
        problem = self._qpsolvers.Problem(H, g, lb=lb, ub=ub)
        try:
            sol = self._qpsolvers.solve_problem(
                problem, solver=self.name, initvals=x0, **self.settings
            )
        except Exception as exc:  # a back-end failure is a status, never a crash
            return None, f"{self.name} raised {type(exc).__name__}: {exc}"
        if not sol.found or sol.x is None:
            return None, f"{self.name} found no solution"
        return np.asarray(sol.x, dtype=np.float64), "solved"


def available_backends() -> list[str]:
    """Installed QP back-ends, by qpsolvers' names (``daqp``, ``proxqp``, ``osqp`` and
    ``quadprog`` get shellguide's direct back-ends, the others go through qpsolvers)."""
    import qpsolvers

    return sorted(set(qpsolvers.available_solvers))


#: Back-ends with a direct (non-qpsolvers) implementation.
BACKENDS = ("daqp", "proxqp", "osqp", "quadprog")


def make_backend(name: str, nv: int, **settings: Any) -> QPBackend:
    """Build a back-end by name (``daqp``, ``proxqp``, ``osqp``, ``quadprog`` have direct
    implementations; any other qpsolvers solver name goes through qpsolvers).

    Raises
    ------
    ValueError
        If the back-end is not installed, listing those that are.
    """
    available = available_backends()
    if name not in available:
        raise ValueError(f"QP back-end {name!r} is not installed; available: {available}")
    if name == "daqp":
        return DaqpBackend(nv, **settings)
    if name == "proxqp":
        return ProxqpBackend(nv, **settings)
    if name == "osqp":
        return OsqpBackend(nv, **settings)
    if name == "quadprog":
        return QuadprogBackend(nv, **settings)
    return QpsolversBackend(name, **settings)


class QPSolver:
    """Builds ``H`` and ``g`` in place from the task terms and solves with one back-end.

    Parameters
    ----------
    nv
        Number of joint velocities.
    backend
        A :class:`QPBackend` or a back-end name.
    damping
        ``lambda^2``: the regularisation ``lambda^2 ||qdot||^2`` (at least 1e-9).
    """

    def __init__(self, nv: int, backend: QPBackend | str, damping: float) -> None:
        self.nv = nv
        self.backend = make_backend(backend, nv) if isinstance(backend, str) else backend
        self.damping = max(float(damping), MIN_REGULARISATION)
        self.H = np.zeros((nv, nv))
        self.g = np.zeros(nv)
        self._H_diagonal = self.H.reshape(-1)[:: nv + 1]  # a view of H's diagonal
        self._weighted_jacobian = np.zeros((0, nv))
        self._weighted_target = np.zeros(0)

    def build(self, terms: Sequence[TaskTerm]) -> None:
        """Assemble ``H = sum w J^T J + lambda^2 I`` and ``g = -sum w J^T t`` in place.

        With a :class:`~shellguide.tasks.TermStack` this is ``A = sqrt(w) J`` (row-scaled),
        ``H = A^T A + lambda^2 I`` and ``g = A^T (-sqrt(w) t)``: five NumPy calls into
        preallocated arrays whatever the number of terms (``H`` exactly symmetric).
        """
        H, g = self.H, self.g
        if isinstance(terms, TermStack):
            terms.refresh_weights()
            A, b = self._weighted_jacobian, self._weighted_target
            if A.shape != terms.jacobian.shape:
                A = self._weighted_jacobian = np.zeros(terms.jacobian.shape)
                b = self._weighted_target = np.zeros(terms.target.shape)
            np.multiply(terms.jacobian, terms.row_sqrt_weight_column, out=A)
            np.multiply(terms.target, terms.row_negative_sqrt_weight, out=b)
            np.dot(A.T, A, out=H)
            np.add(self._H_diagonal, self.damping, out=self._H_diagonal)
            np.dot(A.T, b, out=g)
            return
        H[:] = 0.0
        self._H_diagonal[:] = self.damping
        g[:] = 0.0
        for term in terms:
            term.compute_qp_objective(H, g)

    def solve(
        self, terms: Sequence[TaskTerm], lower: Array, upper: Array, x0: Array | None = None
    ) -> tuple[Array | None, str]:
        """Solve this tick's QP; ``(x, status)`` with ``x=None`` on failure."""
        self.build(terms)
        return self.backend.solve(self.H, self.g, lower, upper, x0)
