"""The whole-body QP: every task term, damping and the hard limits in one problem per tick.

.. math::

    \\min_{\\dot q}\\; \\sum_{\\text{terms}} w \\,\\lVert J \\dot q - t \\rVert^2
    + \\lambda^2 \\lVert \\dot q \\rVert^2
    \\quad \\text{s.t.}\\quad l \\le \\dot q \\le u

with ``l, u`` the intersection of the acceleration, velocity and position boxes
(:class:`shellguide.limits.LimitSet`). Written as ``min 1/2 x^T H x + g^T x`` with
``H = sum w J^T J + lambda^2 I`` and ``g = -sum w J^T t``, plus what tasks with their own
objective add (:meth:`shellguide.tasks.Task.add_objective`). The box goes to every back-end
(:mod:`shellguide.solvers.backends`) as bounds; a collision limit's rows ``G qdot <= h``
(:mod:`shellguide.limits.collision`), on the ticks that have some, as general inequalities.

:meth:`QPSolver.solve` also decides whether the back-end's answer may be commanded: it must be
finite, of shape (nv,), within ``bound_tolerance`` of the box (it is then clipped into it
exactly) and, if a time budget is set, in time. A back-end that raises is a rejected answer.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from shellguide.limits.collision import LinearRows
from shellguide.solvers.backends import (
    DIRECT_BACKENDS,
    DaqpBackend,
    OsqpBackend,
    ProxqpBackend,
    QPBackend,
    QPResult,
    QpsolversBackend,
    QuadprogBackend,
    available_backends,
    box_constraints_with_equalities,
    make_backend,
)
from shellguide.tasks import Task, TermStack

__all__ = [
    "BACKENDS",
    "DaqpBackend",
    "OsqpBackend",
    "ProxqpBackend",
    "QPBackend",
    "QPResult",
    "QPSolver",
    "QpsolversBackend",
    "QuadprogBackend",
    "available_backends",
    "box_constraints_with_equalities",
    "make_backend",
]

Array = NDArray[np.float64]

#: Back-ends with a direct (non-qpsolvers) implementation.
BACKENDS = DIRECT_BACKENDS

_F64 = np.dtype(np.float64)

#: Minimum diagonal regularisation of H, so that the QP stays strictly convex with zero damping.
MIN_REGULARISATION = 1e-9


class QPSolver:
    """Builds ``H`` and ``g`` in place from the stacked task terms, solves with one back-end
    and accepts or rejects the answer.

    Parameters
    ----------
    nv
        Number of joint velocities.
    backend
        A :class:`QPBackend` instance or a back-end name.
    damping
        ``lambda^2``: the regularisation ``lambda^2 ||qdot||^2`` (at least 1e-9).
    bound_tolerance
        An answer within this of the box (rad/s) is accepted, then clipped into it.
    time_budget
        Optional: an answer that took longer (s) is rejected.
    objective_tasks
        Tasks whose :meth:`~shellguide.tasks.Task.add_objective` adds to ``H`` and ``g``.
    """

    def __init__(
        self,
        nv: int,
        backend: QPBackend | str,
        damping: float,
        *,
        bound_tolerance: float = 1e-6,
        time_budget: float | None = None,
        objective_tasks: Sequence[Task] = (),
    ) -> None:
        self.nv = nv
        self.backend = make_backend(backend, nv) if isinstance(backend, str) else backend
        self.label = f"qp/{getattr(self.backend, 'name', type(self.backend).__name__)}"
        self.damping = max(float(damping), MIN_REGULARISATION)
        self.bound_tolerance = float(bound_tolerance)
        self.time_budget = time_budget
        self.objective_tasks = tuple(objective_tasks)
        self.H = np.zeros((nv, nv))
        self.g = np.zeros(nv)
        self._H_diagonal = self.H.reshape(-1)[:: nv + 1]  # a view of H's diagonal
        self._weighted_jacobian = np.zeros((0, nv))
        self._weighted_target = np.zeros(0)
        self._slack = np.zeros(nv)
        self._slack_upper = np.zeros(nv)
        # What the back-end receives: copies of the box and of x0, so that a back-end writing
        # into its arguments cannot widen the box the answer is then checked and clipped to.
        self._box = np.zeros((2, nv))
        self._lb = self._box[0]
        self._ub = self._box[1]
        self._x0 = np.zeros(nv)
        self._G = np.zeros((0, nv))
        self._h = np.zeros(0)

    def build(self, stack: TermStack) -> None:
        """Assemble ``H = sum w J^T J + lambda^2 I`` and ``g = -sum w J^T t`` in place.

        ``A = sqrt(w) J`` (row-scaled), ``H = A^T A + lambda^2 I`` and ``g = A^T (-sqrt(w) t)``:
        five NumPy calls into preallocated arrays whatever the number of terms (``H`` exactly
        symmetric); then each objective task adds its own blocks.
        """
        H, g = self.H, self.g
        stack.refresh_weights()
        A, b = self._weighted_jacobian, self._weighted_target
        if A.shape != stack.jacobian.shape:
            A = self._weighted_jacobian = np.zeros(stack.jacobian.shape)
            b = self._weighted_target = np.zeros(stack.target.shape)
        np.multiply(stack.jacobian, stack.row_sqrt_weight_column, out=A)
        np.multiply(stack.target, stack.row_negative_sqrt_weight, out=b)
        np.dot(A.T, A, out=H)
        np.add(self._H_diagonal, self.damping, out=self._H_diagonal)
        np.dot(A.T, b, out=g)
        for task in self.objective_tasks:
            task.add_objective(H, g)

    def solve(
        self,
        stack: TermStack,
        lower: Array,
        upper: Array,
        x0: Array | None,
        out: Array,
        box: Array | None = None,
        rows: LinearRows | None = None,
    ) -> QPResult:
        """Build and solve this tick's QP; never raises for a back-end failure.

        ``rows``, if given and holding rows this tick (``rows.count > 0``), are general
        constraints ``G qdot <= h`` (:mod:`shellguide.limits.collision`): passed to a back-end
        that :attr:`~QPBackend.takes_rows` (else the answer is rejected: the fallback chain
        satisfies them), and an answer more than ``bound_tolerance`` outside them is rejected.
        Without rows the problem, its calls and its cost are the box-only ones.

        ``box``, if given, is ``[lower; upper]`` as one (2, nv) array whose rows are
        ``lower`` and ``upper`` (:attr:`shellguide.limits.LimitSet.bounds`): the back-end's
        copy of the box is then made in one call.

        On acceptance (``result.accepted``), ``out`` holds the solution clipped to the box and
        ``result.x`` is ``out``; otherwise ``result.reason`` says why it was rejected.
        """
        t0 = time.perf_counter()
        try:  # a user task's add_objective runs here: its failure is a rejected answer too
            self.build(stack)
        except Exception as exc:
            reason = f"building the QP raised {type(exc).__name__}: {_message(exc)}"
            return QPResult(None, reason, None, time.perf_counter() - t0, reason)
        backend = self.backend
        lb, ub = self._lb, self._ub
        if box is not None:
            np.copyto(self._box, box)  # both rows in one copy
        else:
            np.copyto(lb, lower)
            np.copyto(ub, upper)
        if x0 is not None:
            if backend.reads_x0:
                np.copyto(self._x0, x0)
                x0 = self._x0
            else:  # the back-end ignores the warm start: it gets none
                x0 = None
        if rows is not None and rows.count > 0:
            return self._solve_rows(rows, lower, upper, x0, out, t0)
        try:
            if backend.numpy_free:
                result = backend.solve(self.H, self.g, lb, ub, x0)
            else:
                with np.errstate(all="ignore"):
                    result = backend.solve(self.H, self.g, lb, ub, x0)
            if not isinstance(result, QPResult):
                reason = f"{self.label} returned {type(result).__name__}, expected a QPResult"
                return QPResult(None, reason, None, time.perf_counter() - t0, reason)
            return self._accept(result, lower, upper, out, t0)
        except Exception as exc:  # a back-end failure is a status, never a crash
            reason = f"{self.label} raised {type(exc).__name__}: {_message(exc)}"
            return QPResult(None, reason, None, time.perf_counter() - t0, reason)

    def _solve_rows(
        self, rows: LinearRows, lower: Array, upper: Array, x0: Array | None, out: Array, t0: float
    ) -> QPResult:
        """:meth:`solve` with this tick's rows (the box already copied for the back-end)."""
        backend = self.backend
        if not getattr(backend, "takes_rows", False):
            reason = f"{self.label} takes no general constraints (the collision rows)"
            return QPResult(None, reason, None, time.perf_counter() - t0, reason)
        if self._G.shape != rows.G.shape:
            self._G, self._h = np.zeros_like(rows.G), np.zeros_like(rows.h)
        np.copyto(self._G, rows.G)  # the back-end's copies, as for the box
        np.copyto(self._h, rows.h)
        try:
            with np.errstate(all="ignore"):
                result = backend.solve(self.H, self.g, self._lb, self._ub, x0, G=self._G, h=self._h)
            if not isinstance(result, QPResult):
                reason = f"{self.label} returned {type(result).__name__}, expected a QPResult"
                return QPResult(None, reason, None, time.perf_counter() - t0, reason)
            result = self._accept(result, lower, upper, out, t0)
        except Exception as exc:  # a back-end failure is a status, never a crash
            reason = f"{self.label} raised {type(exc).__name__}: {_message(exc)}"
            return QPResult(None, reason, None, time.perf_counter() - t0, reason)
        if result.reason is None and not rows.violation(out) <= self.bound_tolerance:
            result.reason = "QP solution violates the collision rows beyond tolerance"
            result.x = None
        return result

    def _accept(
        self, result: QPResult, lower: Array, upper: Array, out: Array, t0: float
    ) -> QPResult:
        """Accept or reject the back-end's ``result`` (see :meth:`solve`). Anything raised
        here (a status whose ``str`` raises, a solution whose ``__array__`` raises) is a
        rejected answer too: :meth:`solve` catches it."""
        if type(result.status) is not str:
            try:
                result.status = str(result.status)
            except Exception as exc:
                result.status = f"unprintable status ({type(exc).__name__})"
        raw = result.x
        within = result.within
        if raw is None:
            result.reason = result.status
        elif (  # the back-end certifies the box: clip it in, check it finite
            within is not None
            and type(raw) is np.ndarray
            and raw.dtype is _F64
            and raw.shape == out.shape
            and self.time_budget is None
            and type(within) is float
            and within <= self.bound_tolerance
        ):
            np.maximum(raw, lower, out=out)
            np.minimum(out, upper, out=out)
            if not math.isfinite(sum(out.tolist())):  # a nan or inf survives the clip
                result.reason = self._rejection(raw, lower, upper, out, t0)
        elif not (
            type(raw) is np.ndarray
            and raw.dtype is _F64  # (the canonical float64 dtype; anything else: general checks)
            and raw.shape == out.shape
            and self.time_budget is None
            and self._clip_within_tolerance(raw, lower, upper, out)
        ):  # the usual answer is accepted above; anything else gets the general checks
            result.reason = self._rejection(raw, lower, upper, out, t0)
        if result.reason is None:
            result.x = out
        result.solve_time = time.perf_counter() - t0
        return result

    def _rejection(
        self, raw: object, lower: Array, upper: Array, out: Array, t0: float
    ) -> str | None:
        """Why ``raw`` may not be commanded, or ``None`` (then ``out`` holds it clipped)."""
        x = _real_array(raw)
        if x is None or x.shape != (self.nv,):
            shape = getattr(raw, "shape", None)
            return (
                f"QP returned a malformed solution ({type(raw).__name__}, shape {shape}; "
                f"expected {self.nv} numbers)"
            )
        if not self._clip_within_tolerance(x, lower, upper, out):
            if not np.all(np.isfinite(x)):
                return "QP returned a non-finite solution"
            return "QP solution violates the bounds beyond tolerance"
        budget = self.time_budget
        if budget is not None and time.perf_counter() - t0 > budget:
            return f"QP solve over its time budget of {budget} s"
        return None

    def _clip_within_tolerance(self, x: Array, lower: Array, upper: Array, out: Array) -> bool:
        """Write ``clip(x, lower, upper)`` into ``out``; whether ``x`` was finite and within
        ``bound_tolerance`` of the box.

        The clipping distance ``d = out - x`` gives fast accepts: ``d == 0`` (an exact solver's
        answer, on or inside the box), else ``||d||_2 <= tol``, which implies ``max |d| <= tol``
        (a nan or inf in ``x`` makes ``d`` non-zero and ``d.d`` nan or inf); only otherwise is
        the exact per-joint test run.
        """
        np.maximum(x, lower, out=out)
        np.minimum(out, upper, out=out)
        d = self._slack
        np.subtract(out, x, out=d)
        if not np.count_nonzero(d):
            return True
        tol = self.bound_tolerance
        # d.d on Python floats: no NumPy call, and a garbage x gives inf or nan without a
        # warning (no np.errstate, which costs as much as three small NumPy calls)
        total = 0.0
        for v in d.tolist():
            total += v * v
        if total <= tol * tol:
            return True
        below, above = self._slack, self._slack_upper  # lower - tol <= x <= upper + tol
        np.subtract(lower, x, out=below)
        np.subtract(x, upper, out=above)
        np.maximum(below, above, out=below)
        return bool(below.max() <= tol)  # NaN compares false


def _message(exc: BaseException) -> str:
    """``str(exc)``, cut and never raising."""
    try:
        text = str(exc)
    except Exception:
        return "<unprintable>"
    return text if len(text) <= 200 else text[:200] + " ..."


def _real_array(value: object) -> Array | None:
    """``value`` as a float64 array if it holds only real numbers, else ``None`` (also when
    converting it raises anything at all)."""
    try:
        arr = np.asarray(value)
    except Exception:
        return None
    if arr.dtype.kind not in "iuf":
        return None
    return arr.astype(np.float64, copy=False)
