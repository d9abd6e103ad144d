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
``daqp`` (default) is called through its own API: a dual active-set method, exact on this
box-constrained problem and measured fastest here (docs/performance.md). ``proxqp`` keeps one
persistent proxsuite problem with native box constraints and warm-starts from the previous
solution. Every other installed qpsolvers back-end (``osqp``, ``quadprog``, ...) goes through
``qpsolvers.solve_problem`` with tolerances tightened for small decision variables, warm-started
where the solver accepts an initial guess.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from shellguide.tasks import TaskTerm

__all__ = ["BACKENDS", "QPBackend", "QPSolver", "available_backends", "make_backend"]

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
    """DAQP through its own API; box bounds as simple bounds (no constraint rows)."""

    name = "daqp"

    def __init__(self, nv: int, **settings: Any) -> None:
        import daqp

        self._solve = daqp.solve
        self._A = np.zeros((0, nv))
        self._sense = np.zeros(nv, dtype=np.int32)
        self.settings = {"primal_tol": 1e-10, **settings}

    def solve(
        self, H: Array, g: Array, lb: Array, ub: Array, x0: Array | None
    ) -> tuple[Array | None, str]:
        self._sense[:] = 0
        x, _, exitflag, _ = self._solve(H, g, self._A, ub, lb, self._sense, **self.settings)
        if exitflag < 1:
            return None, f"daqp exitflag {exitflag}"
        return np.asarray(x), "solved"


class ProxqpBackend(QPBackend):
    """A persistent proxsuite dense problem with native box constraints, warm-started."""

    name = "proxqp"

    def __init__(self, nv: int, eps_abs: float = 1e-10, **settings: Any) -> None:
        from proxsuite import proxqp

        self._proxqp = proxqp
        self._qp = proxqp.dense.QP(nv, 0, 0, True)
        self._qp.settings.eps_abs = eps_abs
        self._qp.settings.eps_rel = 0.0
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


#: Settings that make qpsolvers back-ends accurate on joint velocities of a few rad/s.
_TIGHT: dict[str, dict[str, Any]] = {
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "max_iter": 20000},
    "proxqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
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
    """QP back-ends usable here: the direct ``daqp``/``proxqp`` ones plus qpsolvers' list."""
    import qpsolvers

    return sorted(set(qpsolvers.available_solvers))


#: Back-ends with a direct (non-qpsolvers) implementation.
BACKENDS = ("daqp", "proxqp")


def make_backend(name: str, nv: int, **settings: Any) -> QPBackend:
    """Build a back-end by name (``daqp``, ``proxqp``, or any qpsolvers solver name).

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

    def build(self, terms: Sequence[TaskTerm]) -> None:
        """Assemble ``H = sum w J^T J + lambda^2 I`` and ``g = -sum w J^T t`` in place."""
        H, g = self.H, self.g
        H[:] = 0.0
        H.flat[:: self.nv + 1] = self.damping
        g[:] = 0.0
        for term in terms:
            term.compute_qp_objective(H, g)

    def solve(
        self, terms: Sequence[TaskTerm], lower: Array, upper: Array, x0: Array | None = None
    ) -> tuple[Array | None, str]:
        """Solve this tick's QP; ``(x, status)`` with ``x=None`` on failure."""
        self.build(terms)
        return self.backend.solve(self.H, self.g, lower, upper, x0)
