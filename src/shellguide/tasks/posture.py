"""The posture task: a low-weight pull towards a reference configuration (QP only)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from shellguide.tasks.task import Task, TaskTerm, TickContext

__all__ = ["PostureTask"]


class PostureTask(Task):
    """Joint-space regularisation ``w ||qdot - k (q_ref - q)||^2`` (one term, ``"posture"``).

    With a small ``w`` it uses redundancy to drift back to ``q_ref`` without disturbing the
    shell tasks. It makes no demand when the input timed out (the robot then brakes to rest).
    The closed-form strategies ignore it.
    """

    closed_form = False

    def __init__(self, nv: int, weight: float, gain: float, reference: NDArray[np.float64]) -> None:
        self.name = "posture"
        self.term = TaskTerm("posture", nv, nv, np.arange(nv), weight)
        self.term.jacobian[:] = np.eye(nv)
        self.terms = (self.term,)
        self.gain = float(gain)
        self.reference = np.asarray(reference, dtype=np.float64).copy()

    @property
    def weight(self) -> float:
        """``w``."""
        return self.term.weight

    def update(self, ctx: TickContext) -> None:
        """Target ``k (q_ref - q)``; inactive at zero weight or on an input timeout."""
        term = self.term
        term.active = term.weight > 0.0 and not ctx.input_timeout
        if term.active:
            np.subtract(self.reference, ctx.q, out=term.target)
            term.target *= self.gain
