"""Saturation in the Null Space (SNS), velocity level with task scaling.

Flacco, De Luca and Khatib, "Control of redundant robots under hard joint constraints:
Saturation in the Null Space", IEEE Transactions on Robotics 31(3), 2015: Algorithm 1 (one
task) and its extension to a stack of tasks in priority order (Section V).

For each task ``k`` in priority order, with the joint velocity ``qdot_{k-1}`` of the tasks
above it and their augmented Jacobian ``J_A`` (whose achieved velocities must not change):

1. start with no joint saturated (``W = I``) and ask for the whole task velocity ``xdot_k``;
2. ``qdot = qdot_{k-1} + dq_c + (J_k N)^# (s xdot_k - J_k (qdot_{k-1} + dq_c))``, where
   ``dq_c`` is the minimum-norm change that puts the saturated joints on their bounds without
   disturbing the higher tasks (``J_A dq_c = 0``) and ``N`` projects on the null space of
   ``[J_A; S]`` (``S`` selects the saturated joints);
3. if ``qdot`` leaves the box, compute the task scaling factor ``s`` (the largest ``s <= 1``
   for which ``qdot = b + s a`` stays in the box, Algorithm 2), remember the best scaled
   solution so far, saturate the most critical joint (the one that bounds ``s``) and repeat;
4. when the saturations leave the task too few joints (``rank(J_k N) < m_k``) the best scaled
   solution is used: the task's achieved velocity is ``s xdot_k`` with ``s`` in ``[0, 1]``,
   the direction kept exactly. A task that no scale makes feasible is not executed
   (``s = 0``, ``qdot = qdot_{k-1}``).

The pseudo-inverse of ``J_k N`` may be damped (``damping = lambda^2``, as eq. 9's damped least
squares); with ``damping = 0`` the achieved velocity of every task is exactly
``s_k xdot_k``. Null spaces are always exact (SVD with a rank tolerance).

The box may exclude zero (an acceleration bound around a fast previous command): scaling then
also has a lower end (``s_min > 0``), as in Algorithm 2; a task made infeasible by it is left
out and the caller's final clip to the box decides.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from shellguide.tasks.task import TaskTerm

__all__ = ["OverBudgetError", "SNSResult", "SNSSolver", "sns", "task_scaling_factor"]

Array = NDArray[np.float64]


class OverBudgetError(Exception):
    """:func:`sns` passed its ``deadline`` (checked before each saturation step)."""


@dataclass(frozen=True)
class SNSResult:
    """Output of :func:`sns`.

    Attributes
    ----------
    qdot
        Joint velocity (nv,), inside the box up to round-off when every task was executed or
        scaled.
    scales
        Task scaling factor ``s_k`` in ``[0, 1]`` per task, in priority order (1: achieved as
        demanded; 0: not executed).
    saturated
        Per task, the joints saturated (set on a bound) while solving it.
    """

    qdot: Array
    scales: tuple[float, ...]
    saturated: tuple[tuple[int, ...], ...]


def task_scaling_factor(
    a: Array, b: Array, lower: Array, upper: Array, free: NDArray[np.bool_], tol: float = 1e-12
) -> tuple[float, int]:
    """Algorithm 2 of Flacco et al. (2015): the largest ``s`` in ``[s_min, s_max]`` with
    ``lower <= b + s a <= upper`` on the ``free`` joints, capped at 1.

    Returns ``(s, j)``: ``s`` in ``[0, 1]`` or ``-1`` when no ``s`` in ``[0, 1]`` is feasible,
    and ``j`` the most critical joint (the one whose bound gives ``s_max``), ``-1`` if none.
    """
    s_min, s_max, critical = -np.inf, np.inf, -1
    for i in np.flatnonzero(free):
        ai, bi = float(a[i]), float(b[i])
        if abs(ai) <= tol:
            if bi < lower[i] - 1e-9 or bi > upper[i] + 1e-9:
                return -1.0, critical  # outside the box whatever s
            continue
        lo, hi = (lower[i] - bi) / ai, (upper[i] - bi) / ai
        if lo > hi:
            lo, hi = hi, lo
        if hi < s_max:
            s_max, critical = hi, int(i)
        s_min = max(s_min, lo)
    if s_min > s_max or s_max < 0.0 or s_min > 1.0:
        return -1.0, critical
    return min(s_max, 1.0), critical


def _pinv_and_null(A: Array, rcond: float) -> tuple[Array, Array]:
    """Exact pseudo-inverse of ``A`` (singular values below ``rcond * max(1, s_max)``
    dropped) and the projector on its null space."""
    n = A.shape[1]
    if A.shape[0] == 0:
        return np.zeros((n, 0)), np.eye(n)
    U, sv, Vt = np.linalg.svd(A, full_matrices=True)
    r = int(np.count_nonzero(sv > rcond * max(1.0, float(sv[0]) if sv.size else 1.0)))
    V_r = Vt[:r].T
    pinv = V_r @ (U[:, :r].T / sv[:r, None])
    null = np.eye(n) - V_r @ V_r.T
    return pinv, null


def _task_inverse(A: Array, damping: float, rcond: float) -> tuple[Array, int]:
    """``A^#`` (damped if ``damping > 0``: ``A^T (A A^T + damping I)^-1``) and ``rank(A)``."""
    sv = np.linalg.svd(A, compute_uv=False)
    rank = int(np.count_nonzero(sv > rcond * max(1.0, float(sv[0]) if sv.size else 1.0)))
    if damping > 0.0:
        m = A.shape[0]
        return A.T @ np.linalg.solve(A @ A.T + damping * np.eye(m), np.eye(m)), rank
    return _pinv_and_null(A, rcond)[0], rank


def sns(
    jacobians: Sequence[Array],
    velocities: Sequence[Array],
    lower: Array,
    upper: Array,
    *,
    damping: float = 0.0,
    rcond: float = 1e-9,
    deadline: float | None = None,
) -> SNSResult:
    """Joint velocity of a task stack under a joint box, by Saturation in the Null Space.

    Parameters
    ----------
    jacobians
        Task Jacobians ``J_k`` (m_k x nv), highest priority first.
    velocities
        Demanded task velocities ``xdot_k`` (m_k,).
    lower, upper
        The joint-velocity box (nv,), ``lower <= upper``.
    damping
        ``lambda^2`` of the task pseudo-inverses (0: exact pseudo-inverse).
    rcond
        Relative singular-value threshold for ranks and null spaces.
    deadline
        Optional ``time.perf_counter()`` value: checked before every saturation step of every
        task (each costs a few SVDs), so that a large stack stops within one step of it.

    Returns
    -------
    SNSResult
        ``qdot``, the per-task scales and saturated joints.

    Raises
    ------
    OverBudgetError
        When ``deadline`` passed before the stack was solved.
    """
    lower = np.asarray(lower, dtype=np.float64)
    upper = np.asarray(upper, dtype=np.float64)
    nv = lower.shape[0]
    if len(jacobians) != len(velocities):
        raise ValueError(f"sns: {len(jacobians)} Jacobians but {len(velocities)} task velocities")
    qdot = np.zeros(nv)
    higher = np.zeros((0, nv))
    scales: list[float] = []
    saturated_all: list[tuple[int, ...]] = []
    for J_raw, x_raw in zip(jacobians, velocities, strict=True):
        J = np.asarray(J_raw, dtype=np.float64)
        xdot = np.asarray(x_raw, dtype=np.float64)
        if J.ndim != 2 or J.shape[1] != nv or xdot.shape != (J.shape[0],):
            raise ValueError(
                f"sns: a task Jacobian must be (m, {nv}) with an (m,) velocity; "
                f"got {J.shape} and {xdot.shape}"
            )
        qdot, s, sat = _sns_task(J, xdot, qdot, higher, lower, upper, damping, rcond, deadline)
        scales.append(s)
        saturated_all.append(sat)
        higher = np.vstack([higher, J])
    return SNSResult(qdot, tuple(scales), tuple(saturated_all))


def _sns_task(
    J: Array,
    xdot: Array,
    q_higher: Array,
    J_higher: Array,
    lower: Array,
    upper: Array,
    damping: float,
    rcond: float,
    deadline: float | None = None,
) -> tuple[Array, float, tuple[int, ...]]:
    """One level of the stack: ``(qdot, s, saturated joints)``."""
    nv = lower.shape[0]
    m = J.shape[0]
    free = np.ones(nv, dtype=bool)
    bound_value = np.zeros(nv)  # the saturated joints' values
    best: tuple[float, Array, tuple[int, ...]] | None = None
    saturated: list[int] = []
    for _ in range(nv + 1):
        if deadline is not None and time.perf_counter() > deadline:
            raise OverBudgetError
        S = np.eye(nv)[~free]
        C = np.vstack([J_higher, S])
        c = np.concatenate([np.zeros(J_higher.shape[0]), bound_value[~free] - q_higher[~free]])
        C_pinv, N = _pinv_and_null(C, rcond)
        base = q_higher + C_pinv @ c  # higher tasks untouched, saturated joints on their bounds
        JN = J @ N
        inverse, rank = _task_inverse(JN, damping, rcond)
        inverse = N @ inverse
        if saturated and rank < m:
            break  # too few joints left for the task: use the best scaled solution
        a = inverse @ xdot
        b = base - inverse @ (J @ base)
        candidate = a + b
        if np.all(candidate >= lower - 1e-12) and np.all(candidate <= upper + 1e-12):
            return candidate, 1.0, tuple(saturated)
        s, critical = task_scaling_factor(a, b, lower, upper, free)
        if s >= 0.0 and (best is None or s > best[0]):
            best = (s, b + s * a, tuple(saturated))
        if rank < m:
            break  # a singular task: no saturation helps (its damped, scaled solution)
        if critical < 0:
            break
        free[critical] = False
        saturated.append(critical)
        bound_value[critical] = upper[critical] if a[critical] > 0 else lower[critical]
    if best is None:
        return q_higher.copy(), 0.0, tuple(saturated)
    return best[1], best[0], best[2]


class SNSSolver:
    """The controller's ``sns`` strategy: the active task terms, highest priority first,
    through :func:`sns` with the controller's damping and this tick's box.

    The published algorithm starts from rest (``qdot_0 = 0``) and assumes rest is inside the
    box. shellguide's box may exclude rest: its acceleration bounds surround the previous
    command, which after a fast push is far from zero. Each tick runs the published
    algorithm first; only if its answer leaves the box (a task no scale makes feasible from
    rest, left out with ``qdot = 0`` outside the box) does the stack start again from ``r``,
    the box's point nearest rest (the hardest braking the box allows), with each task's
    demand taken relative to it: :func:`sns` then solves for ``qdot - r`` in the box shifted
    by ``-r`` with task velocities ``xdot_k - J_k r``, so that
    ``J_k qdot = J_k r + s_k (xdot_k - J_k r)``: the task velocity moves from the braking
    command straight towards the demand, as far as the box allows. ``restarted`` says which.

    Parameters
    ----------
    levels
        Task terms in priority order (the controller passes every shell's translation, then
        every shell's rotation, then the other closed-form terms).
    damping
        ``lambda^2`` of the task pseudo-inverses (the controller's ``damping``: with no limit
        active, one task is then exactly damped least squares, eq. 9).
    """

    name = "sns"

    def __init__(self, levels: Sequence[TaskTerm], damping: float) -> None:
        self.levels = tuple(levels)
        self.damping = float(damping)
        self.last: SNSResult | None = None
        self.restarted = False

    def solve(self, lower: Array, upper: Array, deadline: float | None = None) -> SNSResult:
        """This tick's answer (``last`` keeps it for diagnostics); ``deadline`` as
        :func:`sns`'s (:class:`OverBudgetError` once it has passed)."""
        active = [t for t in self.levels if t.active]
        jacobians = [t.jacobian for t in active]
        damping = self.damping
        out = sns(
            jacobians, [t.target for t in active], lower, upper, damping=damping, deadline=deadline
        )
        self.restarted = False
        tol = 1e-9
        if np.any(out.qdot < lower - tol) or np.any(out.qdot > upper + tol):
            rest = np.minimum(np.maximum(0.0, lower), upper)
            shifted = sns(
                jacobians,
                [t.target - t.jacobian @ rest for t in active],
                lower - rest,
                upper - rest,
                damping=damping,
                deadline=deadline,
            )
            out = SNSResult(shifted.qdot + rest, shifted.scales, shifted.saturated)
            self.restarted = True
        self.last = out
        return out
