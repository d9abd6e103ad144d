"""Damping relative to the shells' own Jacobian scale (issue 20; QP only).

The damping ``lambda^2 ||qdot||^2`` of eq. 9 competes with the shell terms
``w ||J_t qdot - v||^2``: a one-dimensional task delivers ``w s^2 / (w s^2 + lambda^2)`` of
its demanded speed (``s`` a singular value of ``J_t``, in m). A fixed ``lambda^2`` in m^2 is
therefore a different controller on every arm: the paper's 0.1 is larger than its own
link-3 shell's ``s^2`` (0.04-0.07 m^2) and small against a UR5's. This task makes the QP's
damping a fraction of the shells' Jacobian scale at the current pose,

    lambda^2(q) = rho * max_i trace(J_t,i J_t,i^T)     (the sum of J_t,i's squared singular values)

over every shell ``i`` (its translation rows, its reacting joints), so that the delivered
fraction depends on ``rho`` and the arm's shape, not its size. It depends on ``q`` only (not
on the readings), continuously (a maximum of continuous functions). The QP's own constant
damping is then only its minimum regularisation.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from shellguide.tasks.base import Task, TickContext
from shellguide.tasks.shell import ShellTask

__all__ = ["RelativeDamping"]


class RelativeDamping(Task):
    """``rho * max_i trace(J_t,i J_t,i^T) * ||qdot||^2`` added to the QP's ``H``.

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
        self._blocks = [
            (t.name, t.shell.translation_rows, t.translation.reacting) for t in shell_tasks
        ]

    def update(self, ctx: TickContext) -> None:
        """``lambda^2`` from this tick's shell Jacobians (link frame: the trace is the same
        in any frame)."""
        self.value = self.rho * self.scale(ctx.jacobians)

    def scale(self, jacobians: dict[str, NDArray[np.float64]]) -> float:
        """``max_i trace(J_t,i J_t,i^T)`` (m^2) over the shells."""
        best = 0.0
        for name, rows, cols in self._blocks:
            block = jacobians[name][rows][:, cols]
            best = max(best, float(np.vdot(block, block)))
        return best

    def deactivate(self) -> None:
        """Nothing to switch off: the damping only matters when another term is active."""

    def add_objective(self, H: NDArray[np.float64], g: NDArray[np.float64]) -> None:
        """``H += lambda^2 I``."""
        diagonal = H.reshape(-1)[:: H.shape[0] + 1]
        diagonal += self.value
