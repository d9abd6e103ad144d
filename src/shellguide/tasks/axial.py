"""The axial task: a pushed shell's point should not slide along what the shell cannot sense.

A shell senses its point's motion in the plane perpendicular to its link axis (``tx, ty``)
and the rotation about the axis; the point's velocity along the axis (and, for a shell with
fewer translational DOFs, the other unsensed components) moves under the person's hand
without the shell telling anyone. This QP-only term asks those components to stay near zero
while the shell is pushed, with the shell's ``weight_axial`` times its translation's deadband
ramp (so it fades in with the push and never switches). The closed forms do not use it.

When another shell is pushed too, that hand's push may need this shell's point to slide (a
two-handed motion of the arm): the term then yields, its weight multiplied by
``1 - ramp`` of every other shell (measured in docs/guidance.md: at full weight it made a
two-shell guidance lag by up to 15 cm).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from shellguide.tasks.shaping import unsensed_rows
from shellguide.tasks.shell import ShellTask
from shellguide.tasks.task import Task, TaskTerm, TickContext

__all__ = ["AxialTask"]


class AxialTask(Task):
    """``w_axial * ramp * ||J_u qdot||^2``: the unsensed linear velocity rows ``J_u`` of one
    shell's point (link frame, every joint's column: whatever moves the point).

    Parameters
    ----------
    shell_task
        The shell's task (updated before this one in the tick), whose ``translation_ramp``
        this term follows.
    weight
        ``w_axial`` (default: the shell's configured ``weight_axial``).
    others
        The other shells' tasks: the term yields while they are pushed.
    """

    closed_form = False

    def __init__(
        self,
        shell_task: ShellTask,
        weight: float | None = None,
        others: Sequence[ShellTask] = (),
    ) -> None:
        shell = shell_task.shell
        self.shell_task = shell_task
        self.others = tuple(t for t in others if t is not shell_task)
        self.name = f"{shell.name}.axial"
        self.rows = unsensed_rows(shell.translation_rows)
        nv = shell_task.translation.jacobian.shape[1]
        w = shell.resolved_weights({"axial": weight})[4]
        term = TaskTerm(self.name, len(self.rows), nv, np.arange(nv), w)
        term.row_scale = np.zeros(len(self.rows))
        self.terms = (term,)
        self._first = int(self.rows[0]) if self.rows.size else 0
        span = np.arange(self._first, self._first + self.rows.size)
        self._contiguous = bool(self.rows.size and np.array_equal(self.rows, span))

    def update(self, ctx: TickContext) -> None:
        """Follow the shell task's ramp; copy the unsensed rows of its Jacobian."""
        self.update_from(ctx.jacobians[self.shell_task.name])

    def update_from(self, J_local: NDArray[np.float64]) -> None:
        """As :meth:`update`, from the shell's link-frame Jacobian."""
        term = self.terms[0]
        ramp = self.shell_task.translation_ramp
        for other in self.others:
            ramp *= 1.0 - other.translation_ramp
        term.active = ramp > 0.0 and term.weight > 0.0 and self.rows.size > 0
        if not term.active:
            return
        if self._contiguous:
            np.copyto(term.jacobian, J_local[self._first : self._first + self.rows.size])
        else:
            term.jacobian[:] = J_local[self.rows]
        assert term.row_scale is not None
        term.row_scale[:] = ramp
