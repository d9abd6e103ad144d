"""The task protocol: what a task is, what it sees each tick and what it gives the solvers.

A :class:`Task` owns one or more :class:`TaskTerm` (weighted least-squares rows
``w ||J qdot - t||^2``). Each tick the controller calls :meth:`Task.update` with the tick's
:class:`TickContext`; the task refreshes its terms **in place** (their ``jacobian`` and
``target`` arrays are the rows the QP stacks, so they must never be rebound) and sets each
term's ``active`` flag. The QP adds every active term's rows to its objective (stacked: two
matrix products for all terms together); a task that needs an objective that is not
least-squares rows (a linear term, a coupling between joints) sets ``has_objective = True``
and adds its blocks to the preallocated ``H`` and ``g`` in :meth:`Task.add_objective`. The
closed-form strategies (eqs. 25-27) solve each active term of the tasks with
``closed_form = True``, one term at a time, and sum the solutions.

Writing a task (docs/api.md has a worked example)::

    class PullJoint(Task):
        closed_form = False                                  # QP only
        def __init__(self, nv, joint, value, weight=1e-2, gain=1.0):
            self.name = f"pull_{joint}"
            self.terms = (TaskTerm(self.name, 1, nv, [joint], weight),)
            self.terms[0].jacobian[0, joint] = 1.0
            ...
        def update(self, ctx):
            term = self.terms[0]
            term.target[0] = self.gain * (self.value - ctx.q[self.joint])
            term.active = True
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

__all__ = ["Task", "TaskTerm", "TickContext"]

Array = NDArray[np.float64]


@dataclass(eq=False)
class TickContext:
    """What every task sees on one tick; one instance per controller, refreshed in place.

    Attributes
    ----------
    nv
        Number of joint velocities.
    q
        Configuration of this tick (finite: tasks are not updated on a non-finite ``q``, they
        are deactivated).
    qdot_prev
        The previous tick's command.
    dt
        Tick length (s).
    time
        The controller's clock (s).
    readings
        Sanitised shell readings (Python floats in the shell's DOF order), ``None`` for a
        shell that makes no demand this tick (no, non-finite or stale reading).
    jacobians
        Link-frame shell Jacobians at ``q`` (6 x nv, [linear; angular], eq. 20).
    input_timeout
        No shell has had a fresh reading for longer than ``input_timeout``: tasks that would
        move the robot by themselves (posture) should make no demand.
    """

    nv: int
    q: Array
    qdot_prev: Array
    dt: float = 0.0
    time: float = 0.0
    readings: dict[str, list[float] | None] = field(default_factory=dict)
    jacobians: dict[str, Array] = field(default_factory=dict)
    input_timeout: bool = False


class TaskTerm:
    """One weighted least-squares term ``w ||J qdot - t||^2``.

    Attributes
    ----------
    name
        ``"<shell>.translation"``, ``"<shell>.rotation"``, ``"posture"`` or a user task's.
    jacobian
        ``J`` (m x nv). Columns of joints that do not react are zero (``J R R^T``, eq. 22).
    target
        ``t`` (m,), the desired selected twist (eq. 23) or joint velocity.
    weight
        ``w >= 0``.
    reacting
        Velocity indices of the joints this term may move (R of eq. 22).
    active
        Whether the term makes a demand this tick. An inactive term is left out of both the QP
        and the closed-form sum.
    direct
        The term is a joint-velocity assignment (``J`` selects joints): closed-form strategies
        assign ``t`` instead of inverting (direct rotations, eq. 28).
    row_scale
        ``None`` (every row weighs ``w``) or per-row factors ``c`` (m,): the QP weighs row
        ``i`` by ``w c_i``, refreshed each tick by the task (a deadband ramp, the along/across
        split of docs/guidance.md). The closed forms ignore weights.
    """

    __slots__ = (
        "active",
        "direct",
        "jacobian",
        "name",
        "reacting",
        "row_scale",
        "target",
        "weight",
    )

    def __init__(
        self,
        name: str,
        m: int,
        nv: int,
        reacting: Sequence[int] | NDArray[np.intp],
        weight: float,
        *,
        direct: bool = False,
    ) -> None:
        self.name = name
        self.jacobian = np.zeros((m, nv))
        self.target = np.zeros(m)
        self.weight = float(weight)
        self.reacting = np.asarray(reacting, dtype=np.intp)
        self.active = False
        self.direct = direct
        self.row_scale: Array | None = None

    def bind(self, jacobian: Array, target: Array) -> None:
        """Move ``jacobian`` and ``target`` into the given storage (their values kept).

        :class:`~shellguide.tasks.TermStack` calls this once, handing each term its rows of
        the stacked matrices; from then on the term is updated in place.
        """
        jacobian[...] = self.jacobian
        target[...] = self.target
        self.jacobian = jacobian
        self.target = target

    def compute_qp_objective(self, H: Array, g: Array) -> None:
        """Add ``w J^T J`` to ``H`` and ``-w J^T t`` to ``g`` in place (if active).

        With the QP written as ``min 1/2 x^T H x + g^T x``, this is ``w ||J x - t||^2`` up to a
        constant and a factor 2 common to every term. (The QP stacks all terms instead; this
        is the per-term reference.)
        """
        if not self.active or self.weight == 0.0:
            return
        J = self.jacobian
        if self.row_scale is None:
            WJ = self.weight * J
        else:
            WJ = (self.weight * self.row_scale)[:, None] * J
        H += J.T @ WJ
        g -= WJ.T @ self.target


class Task(ABC):
    """A task of the controller (see the module docstring for the protocol).

    Attributes
    ----------
    name
        The task's name (its terms carry their own names, reported in
        ``StepInfo.active_tasks``).
    terms
        The task's least-squares terms, fixed at construction.
    closed_form
        Whether the closed-form strategies (and the fallback) use the terms. ``False``: QP
        only, like the posture task.
    has_objective
        Whether :meth:`add_objective` adds anything (only then does the QP call it).
    """

    name: str
    terms: tuple[TaskTerm, ...]
    closed_form: ClassVar[bool] = True
    has_objective: ClassVar[bool] = False

    @abstractmethod
    def update(self, ctx: TickContext) -> None:
        """Refresh the terms in place from this tick's context and set their ``active``."""

    def deactivate(self) -> None:
        """Make no demand this tick (the controller calls it instead of :meth:`update` when
        the configuration is not finite)."""
        for term in self.terms:
            term.active = False

    def add_objective(self, H: Array, g: Array) -> None:  # noqa: B027 (optional hook)
        """Add this task's own blocks to the QP's ``H`` (nv x nv) and ``g`` (nv,) in place.

        Called after the stacked terms, only if ``has_objective``; keep ``H`` symmetric
        positive semi-definite.
        """
