"""Damping relative to the pushed shells' own Jacobian gain (issue 20; QP only).

The damping ``lambda^2 ||qdot||^2`` of eq. 9 competes with the shell terms
``w ||J_t qdot - v||^2``: a push along ``d`` is delivered at ``w a^2 / (w a^2 + lambda^2)`` of
its demanded speed, ``a^2 = ||J_t^T d||^2`` the gain of the shell point along the push (m^2;
for one direction and one term exactly). A fixed ``lambda^2`` in m^2 is therefore a
different controller on every arm and in every pose: the paper's 0.1 is larger than its own
link-3 shell's ``a^2`` (0.04-0.07 m^2). This task makes the QP's damping a fraction of it,

    lambda^2 = rho * sum_i c_i a_i^2,     a_i^2 = ||J_t,i^T d_i||^2

over the shells ``i`` with ``c_i`` the weight factor of shell ``i``'s translation (its deadband
ramp times its yield, :mod:`shellguide.tasks.dominance`), so that a single pushed shell's
delivered fraction along the push is ``w_along / (w_along + rho)`` on any arm, in any pose
(free of limits). ``lambda^2`` is a continuous function of the readings and of ``q`` (where a
shell's ``d`` is undefined its ``c_i`` is 0). The QP's own constant damping is then only its
minimum regularisation.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from shellguide.tasks.shaping import unsensed_rows
from shellguide.tasks.shell import ShellTask
from shellguide.tasks.task import Task, TickContext

__all__ = ["RelativeDamping"]


class RelativeDamping(Task):
    """``rho * sum_i c_i a_i^2 * ||qdot||^2`` added to the QP's ``H`` (module docstring).

    Parameters
    ----------
    shell_tasks
        The shell tasks whose Jacobians set the scale.
    rho
        The relative damping (dimensionless).

    Attributes
    ----------
    value
        This tick's ``lambda^2`` (m^2).
    """

    closed_form = False
    has_objective = True

    def __init__(self, shell_tasks: Sequence[ShellTask], rho: float) -> None:
        self.name = "relative_damping"
        self.terms = ()
        self.rho = float(rho)
        self.value = 0.0
        self.shell_tasks = tuple(shell_tasks)
        # The unsensed (axial) row of each shell with one (a tx, ty shell), whether or not
        # its axial term is on: the damping does not depend on the axial weight.
        self._axial_rows = {
            t.name: int(rows[0])
            for t in self.shell_tasks
            if len(rows := unsensed_rows(t.shell.translation_rows)) == 1
        }

        nv = self.shell_tasks[0].translation.jacobian.shape[1] if self.shell_tasks else 0
        self._rows = {t.name: np.zeros((3, nv)) for t in self.shell_tasks if t.split}
        self._diagonal: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None

    def update(self, ctx: TickContext) -> None:
        """``lambda^2`` from the shell tasks of this tick (updated before this task)."""
        self.value = self.rho * self.scale(ctx.jacobians)

    def scale(self, jacobians: dict[str, NDArray[np.float64]]) -> float:
        """``sum_i c_i a_i^2`` (m^2): each shell's along-the-push gain, weighted by its
        translation's weight factor (the along row of the direction split; the mean squared
        row of an unsplit term)."""
        total = 0.0
        for task in self.shell_tasks:
            term = task.translation
            c = task.translation_ramp
            if not term.active or c <= 0.0:
                continue
            J = term.jacobian
            if task.split:
                total += c * self._along_gain(task, jacobians)
            else:
                total += c * float(np.vdot(J, J)) / J.shape[0]
        return total

    def _along_gain(self, task: ShellTask, jacobians: dict[str, NDArray[np.float64]]) -> float:
        """``a^2`` of a split shell: ``||g'||^2`` less what its across row takes away at this
        damping (Woodbury on that row, two fixed-point steps of ``lambda^2 = rho a^2``), with
        ``g'`` the along row ``g`` without its component along the shell's axial row ``u``
        (``g - (g.u) u / (u.u + eps)``, whatever the axial weight, so that the damping does
        not depend on it and the axial speed cannot grow with it); floored at a tenth of
        ``||g||^2`` so that the QP keeps a damping."""
        term = task.translation
        scale = term.row_scale
        rows = self._rows[task.name]
        np.copyto(rows[:2], term.jacobian)  # the along and across rows
        axial_row = self._axial_rows.get(task.name)
        if axial_row is not None:
            np.copyto(rows[2], jacobians[task.name][axial_row])
        # One Gram matrix of (g, n, u) instead of six dot products.
        gram: list[list[float]] = np.dot(rows, rows.T).tolist()
        (gg, gn, gu), (_, nn, nu), (_, _, uu) = gram
        if scale is None or gg <= 0.0:
            return gg
        if axial_row is not None:  # g' = g - (g.u) u / (u.u + eps), n' likewise
            uu += 1e-6 * gg
            gg_p, gn, nn = gg - gu * gu / uu, gn - gu * nu / uu, nn - nu * nu / uu
        else:
            gg_p = gg
        w_n = term.weight * float(scale[1])
        floor = 0.1 * gg
        h = gg_p
        for _ in range(2):
            h = gg_p - w_n * gn * gn / (self.rho * max(h, floor) + w_n * nn)
        return max(h, floor)

    def deactivate(self) -> None:
        """Nothing to switch off: the damping only matters when another term is active."""

    def add_objective(self, H: NDArray[np.float64], g: NDArray[np.float64]) -> None:
        """``H += lambda^2 I``."""
        cached = self._diagonal
        if cached is None or cached[0] is not H:
            cached = self._diagonal = (H, H.reshape(-1)[:: H.shape[0] + 1])
        diagonal = cached[1]
        np.add(diagonal, self.value, out=diagonal)
