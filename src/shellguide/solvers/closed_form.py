"""The paper's closed-form inverse-kinematics strategies (section 3), as plain functions.

Each function solves ``W x = t`` for one task term, ``W`` being ``m x k`` (rows: selected twist
components, columns: reacting joints) and returns ``x`` (k,). The controller applies them per
term and sums the solutions (eqs. 25-27); see :class:`ClosedFormSolver`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from shellguide.core.errors import SingularMatrixError
from shellguide.tasks import TaskTerm

__all__ = [
    "CLOSED_FORMS",
    "ClosedFormParameters",
    "ClosedFormSolver",
    "damped_least_squares",
    "damped_svd",
    "inverse",
    "jacobian_transpose",
    "jacobian_transpose_scale",
    "pseudo_inverse",
    "selectively_damped_least_squares",
    "svd_pseudo_inverse",
    "variable_damping",
    "variably_damped_svd",
]

Array = NDArray[np.float64]

#: Reciprocal condition number below which a matrix counts as singular.
SINGULAR_RCOND = 1e-12


def inverse(W: Array, t: Array) -> Array:
    """Inverse Jacobian, eq. 5: ``x = W^{-1} t``.

    Raises
    ------
    SingularMatrixError
        If ``W`` is not square or is singular (reciprocal condition number < 1e-12).
    """
    m, k = W.shape
    if m != k:
        raise SingularMatrixError(
            f"the inverse strategy (eq. 5) needs a square W, got {m}x{k}: choose the reacting "
            "joints (R, eq. 22) so that their number equals the task's DOFs, or another strategy"
        )
    if m == 0:
        return np.zeros(0)
    s = np.linalg.svd(W, compute_uv=False)
    if s[-1] <= SINGULAR_RCOND * max(s[0], 1e-300):
        raise SingularMatrixError(f"W is singular (singular values {s}); eq. 5 does not apply")
    return np.asarray(np.linalg.solve(W, t))


def pseudo_inverse(W: Array, t: Array) -> Array:
    """Moore-Penrose pseudo-inverse for a full-rank ``W``, eqs. 6-8.

    Overdetermined or square (``m >= k``): least squares, ``x = (W^T W)^{-1} W^T t`` (eq. 7).
    Underdetermined (``m < k``): minimum norm, ``x = W^T (W W^T)^{-1} t`` (eq. 8).

    Raises
    ------
    SingularMatrixError
        If ``W`` is rank deficient ("the problem of a rank-deficient matrix remains", sec. 3.2);
        :func:`svd_pseudo_inverse` handles that case.
    """
    m, k = W.shape
    G = W.T @ W if m >= k else W @ W.T
    if G.size == 0:
        return np.zeros(k)
    s = np.linalg.eigvalsh(G)
    # eigenvalues of the Gram matrix are squared singular values: compare sqrt(ratio) with rcond
    if s[0] <= SINGULAR_RCOND**2 * max(s[-1], 1e-300):
        raise SingularMatrixError(
            "W is rank deficient; the pseudo-inverse of eqs. 7/8 needs full rank"
        )
    if m >= k:
        return np.asarray(np.linalg.solve(G, W.T @ t))
    return np.asarray(W.T @ np.linalg.solve(G, t))


def damped_least_squares(W: Array, t: Array, damping: float) -> Array:
    """Damped least squares, eq. 9: ``x = (W^T W + lambda^2 I)^{-1} W^T t``.

    ``damping`` is ``lambda^2``. Computed through the identity
    ``(W^T W + l^2 I)^{-1} W^T = W^T (W W^T + l^2 I)^{-1}`` on the smaller of the two systems.
    With ``damping == 0`` this is the pseudo-inverse (``lstsq`` handles rank deficiency).
    """
    m, k = W.shape
    if damping <= 0.0:
        return np.asarray(np.linalg.lstsq(W, t, rcond=None)[0])
    if m < k:
        A = W @ W.T
        A.flat[:: m + 1] += damping
        return np.asarray(W.T @ np.linalg.solve(A, t))
    A = W.T @ W
    A.flat[:: k + 1] += damping
    return np.asarray(np.linalg.solve(A, W.T @ t))


def jacobian_transpose_scale(W: Array, t: Array) -> float:
    """The optimal scale of eq. 13, ``alpha = t^T (W W^T t) / ||W W^T t||^2``.

    It minimises ``||t - alpha W W^T t||``. Where ``W W^T t = 0`` (then ``W^T t = 0`` by eq. 12,
    so the command is zero whatever alpha) we define ``alpha = 0``.
    """
    u = W @ (W.T @ t)
    den = float(u @ u)
    if den <= 1e-300:
        return 0.0
    return float(t @ u) / den


def jacobian_transpose(W: Array, t: Array) -> Array:
    """Jacobian transpose with the optimal scale, eqs. 10-13: ``x = alpha W^T t``."""
    return np.asarray(jacobian_transpose_scale(W, t) * (W.T @ t))


def svd_pseudo_inverse(W: Array, t: Array, tolerance: float = 1e-6) -> Array:
    """Pseudo-inverse by singular value decomposition, eqs. 14-18.

    ``x = sum_i sigma_i^{-1} v_i u_i^T t`` over the singular values ``sigma_i > tolerance``; the
    others count as zero (eq. 17), i.e. singular directions are left out.
    """
    U, s, Vt = np.linalg.svd(W, full_matrices=False)
    inv = np.zeros_like(s)
    keep = s > tolerance
    inv[keep] = 1.0 / s[keep]
    return np.asarray(Vt.T @ (inv * (U.T @ t)))


def damped_svd(W: Array, t: Array, damping: float) -> Array:
    """Damped SVD, eq. 19: ``x = sum_i sigma_i / (sigma_i^2 + lambda^2) v_i u_i^T t``.

    Equal to :func:`damped_least_squares` (the paper says so, sec. 6).
    """
    U, s, Vt = np.linalg.svd(W, full_matrices=False)
    den = s * s + damping
    coef = np.divide(s, den, out=np.zeros_like(s), where=den > 1e-300)  # 0/0: a zero direction
    return np.asarray(Vt.T @ (coef * (U.T @ t)))


def variable_damping(sigma: Array, damping: float, sigma0: float = 1.0) -> Array:
    """Per-singular-value damping ``lambda_i^2`` of eq. 29, as corrected by shellguide.

    Eq. 29 as printed, ``-lambda^2 (3 s^2 - 2 s^3) - lambda^2``, is negative for every
    ``s < 1``. We implement the evident smooth ramp it was meant to be::

        lambda_i^2 = lambda^2 (1 - 3 s^2 + 2 s^3),  s = sigma_i / sigma_0,  for sigma_i < sigma_0
        lambda_i^2 = 0                                                     for sigma_i >= sigma_0

    which is ``lambda^2`` at ``sigma = 0`` and falls to 0 at ``sigma_0`` with zero slope at both
    ends (``C^1``). ``sigma_0 = 1`` is the paper's threshold (docs/theory.md).
    """
    s = np.asarray(sigma, dtype=np.float64) / sigma0
    ramp = damping * (1.0 - 3.0 * s**2 + 2.0 * s**3)
    return np.where(s < 1.0, ramp, 0.0)


def variably_damped_svd(W: Array, t: Array, damping: float, sigma0: float = 1.0) -> Array:
    """Eq. 19 with the variable damping of eq. 29 (:func:`variable_damping`)."""
    U, s, Vt = np.linalg.svd(W, full_matrices=False)
    lam2 = variable_damping(s, damping, sigma0)
    den = s * s + lam2
    coef = np.divide(s, den, out=np.zeros_like(s), where=den > 1e-300)
    return np.asarray(Vt.T @ (coef * (U.T @ t)))


def _clamp_max_abs(w: Array, d: float) -> Array:
    m = float(np.max(np.abs(w))) if w.size else 0.0
    return w if m <= d else w * (d / m)


def selectively_damped_least_squares(
    W: Array, t: Array, gamma_max: float = math.pi / 4, tolerance: float = 1e-6
) -> Array:
    """Selectively damped least squares (Buss and Kim 2005, the paper's ref. [30]).

    For each singular triple ``(sigma_i, u_i, v_i)`` of ``W``, the term's contribution
    ``phi_i = sigma_i^{-1} (u_i^T t) v_i`` is clamped (max-abs) to ``gamma_i =
    min(1, N_i / M_i) gamma_max`` with ``N_i = ||u_i|| = 1`` (one end effector per task term) and
    ``M_i = sigma_i^{-1} sum_j |v_ji| ||w_j||`` (``w_j``: column j of W); the sum is clamped to
    ``gamma_max``. Buss and Kim bound a joint-angle step; here ``t`` is a velocity, so
    ``gamma_max`` is in rad/s.
    """
    U, s, Vt = np.linalg.svd(W, full_matrices=False)
    col_norms = np.linalg.norm(W, axis=0)
    x = np.zeros(W.shape[1])
    for i, sigma in enumerate(s):
        if sigma <= tolerance:
            continue
        v = Vt[i]
        alpha = float(U[:, i] @ t)
        M = float(np.abs(v) @ col_norms) / sigma
        gamma = min(1.0, 1.0 / M) * gamma_max if M > 0 else gamma_max
        x += _clamp_max_abs((alpha / sigma) * v, gamma)
    return _clamp_max_abs(x, gamma_max)


@dataclass(frozen=True)
class ClosedFormParameters:
    """Parameters of the closed-form strategies.

    Attributes
    ----------
    damping
        ``lambda^2`` of eqs. 9, 19 and 29 (the paper uses 0.1).
    sigma0
        Threshold of the variable damping of eq. 29.
    svd_tolerance
        Singular values at or below this count as zero (eq. 17).
    gamma_max
        Selective damping's clamp (rad/s).
    """

    damping: float = 0.1
    sigma0: float = 1.0
    svd_tolerance: float = 1e-6
    gamma_max: float = math.pi / 4


Strategy = Callable[[Array, Array, ClosedFormParameters], Array]

#: The closed forms by name, as the controller's ``solver=`` accepts them (every strategy,
#: these and the QP and SNS, is in :data:`shellguide.solvers.strategy.STRATEGIES`).
CLOSED_FORMS: dict[str, Strategy] = {
    "inverse": lambda W, t, p: inverse(W, t),
    "pseudo_inverse": lambda W, t, p: pseudo_inverse(W, t),
    "dls": lambda W, t, p: damped_least_squares(W, t, p.damping),
    "jacobian_transpose": lambda W, t, p: jacobian_transpose(W, t),
    "svd": lambda W, t, p: svd_pseudo_inverse(W, t, p.svd_tolerance),
    "damped_svd": lambda W, t, p: damped_svd(W, t, p.damping),
    "variable_damping_svd": lambda W, t, p: variably_damped_svd(W, t, p.damping, p.sigma0),
    "sdls": lambda W, t, p: selectively_damped_least_squares(W, t, p.gamma_max, p.svd_tolerance),
}


class ClosedFormSolver:
    """Solve each active task term with one strategy and sum (eqs. 25-27).

    Every term is solved on its own reacting joints (``W = S J R``, eq. 23); a direct term
    (direct rotations, eq. 28) is assigned; the reduced solutions are scattered back to the
    full joint vector and summed over terms and shells. With ``split=False`` a shell's rotation
    and translation rows are stacked and solved together (eq. 23 without eq. 24).
    """

    def __init__(self, strategy: str, params: ClosedFormParameters, *, split: bool = True) -> None:
        if strategy not in CLOSED_FORMS:
            raise ValueError(
                f"unknown closed-form strategy {strategy!r}; valid: {sorted(CLOSED_FORMS)}"
            )
        self.name = strategy
        self.strategy = CLOSED_FORMS[strategy]
        self.params = params
        self.split = split

    def _solve_term(self, J: Array, t: Array, reacting: NDArray[np.intp], out: Array) -> None:
        x = self.strategy(J[:, reacting], t, self.params)
        out[reacting] += x

    def solve(self, groups: Sequence[Sequence[TaskTerm]], out: Array) -> None:
        """Write the summed solution into ``out`` (zeroed first).

        ``groups`` holds the terms of each shell (rotation, translation).
        """
        out[:] = 0.0
        for terms in groups:
            active = [t for t in terms if t.active]
            if not active:
                continue
            if self.split:
                for term in active:
                    if term.direct:
                        out[term.reacting] += term.target
                    else:
                        self._solve_term(term.jacobian, term.target, term.reacting, out)
                continue
            for term in [t for t in active if t.direct]:
                out[term.reacting] += term.target
            stacked = [t for t in active if not t.direct]
            if stacked:
                J = np.vstack([t.jacobian for t in stacked])
                tt = np.concatenate([t.target for t in stacked])
                reacting = np.unique(np.concatenate([t.reacting for t in stacked]))
                self._solve_term(J, tt, reacting, out)
