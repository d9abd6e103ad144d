"""Every way of turning a tick's tasks into a command behind one protocol and one registry.

The QP, Saturation in the Null Space and each of the paper's closed forms (section 3) are a
:class:`Strategy`: built once from a :class:`StrategyInputs` by the factory
:data:`STRATEGIES` holds under its name (qpsolvers' ``solve_function`` pattern: a dictionary
from name to implementation, no ``if name == ...`` anywhere), then asked once per tick for an
:class:`Answer` within the box ``[lower, upper]``. A strategy never raises: its failure is
an answer with a ``reason``, which the controller's fallback chain
(:mod:`shellguide.control.fallback`) replaces.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Literal, NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray

from shellguide.limits.collision import CollisionLimit
from shellguide.solvers.backends import QPBackend
from shellguide.solvers.closed_form import (
    CLOSED_FORMS,
    ClosedFormParameters,
    ClosedFormSolver,
)
from shellguide.solvers.limiting import LimiterName, limit_to_box, limit_to_rows
from shellguide.solvers.qp import QPSolver
from shellguide.solvers.sns import OverBudgetError, SNSSolver
from shellguide.tasks import Task, TaskTerm, TermStack

__all__ = [
    "STRATEGIES",
    "Answer",
    "ClosedFormStrategy",
    "LimiterName",
    "QPStrategy",
    "SNSStrategy",
    "Status",
    "Strategy",
    "StrategyInputs",
    "StrategySpec",
]

Array = NDArray[np.float64]


class Status(str, Enum):
    """The outcome of a tick's solve (``StepInfo.status``; a QP back-end that did not solve
    reports its own words instead, e.g. ``"daqp exitflag -1"``). A ``str``: equal to, and
    printed and serialised as, its value."""

    def __str__(self) -> str:
        return str.__str__(self)

    def __format__(self, spec: str) -> str:
        return str.__format__(self, spec)

    SOLVED = "solved"
    SCALED = "scaled"  # SNS: a task was scaled down to fit the box
    NO_DEMAND = "no demand"
    FAILED = "failed"


class Answer(NamedTuple):
    """A command source's outcome: ``qdot`` (``None``: rest), who produced it, why it may not
    be commanded (``None``: it may), the limiter applied, the status and the iterations."""

    qdot: Array | None
    label: str
    reason: str | None
    limiter: LimiterName = "none"
    status: str = Status.SOLVED
    iterations: int | None = None


class Strategy(Protocol):
    """One way of solving a tick: ``solve(lower, upper)`` never raises."""

    label: str

    def solve(self, lower: Array, upper: Array) -> Answer:
        """This tick's answer within ``[lower, upper]`` (the tasks are already updated)."""
        ...


@dataclass(frozen=True)
class StrategyInputs:
    """What a strategy may be built from: the controller's parameters and tick arrays.

    ``qdot_prev``, ``box`` and ``out`` are the controller's own arrays, updated in place every
    tick (the previous command, the limit box ``[lower; upper]``, the command buffer).
    """

    nv: int
    stack: TermStack
    groups: Sequence[Sequence[TaskTerm]]
    levels: Sequence[TaskTerm]
    objective_tasks: Sequence[Task]
    qdot_prev: Array
    box: Array
    out: Array
    closed_form: ClosedFormParameters
    split_rotation_translation: bool = True
    limiter: Literal["clip", "scale"] = "clip"
    backend: str | QPBackend = "daqp"
    damping: float = 0.1
    bound_tolerance: float = 1e-6
    time_budget: float | None = None
    #: The collision limit whose rows (filled each tick before the solve) every strategy
    #: satisfies; ``None``: box only, every strategy exactly as without it.
    collision: CollisionLimit | None = None


def _into_rows(collision: CollisionLimit | None, qdot: Array) -> tuple[Array, bool]:
    """``qdot`` (inside the box) brought into this tick's collision rows along the segment
    to the box's point closest to rest (:func:`~shellguide.solvers.limiting.limit_to_rows`);
    unchanged without rows. ``(command, scaled)``."""
    if collision is None or collision.rows.count == 0:
        return qdot, False
    G, h = collision.rows.active()
    return limit_to_rows(qdot, G, h, collision.rest)


def _describe(exc: BaseException) -> str:
    """``"<Type>: <message>"``, cut and never raising."""
    try:
        text = str(exc)
    except Exception:
        text = "<unprintable>"
    return f"{type(exc).__name__}: {text[:200]}"


class QPStrategy:
    """The whole-body QP (:class:`~shellguide.solvers.qp.QPSolver`) as a :class:`Strategy`."""

    def __init__(self, inputs: StrategyInputs) -> None:
        self.qp = QPSolver(
            inputs.nv,
            inputs.backend,
            inputs.damping,
            bound_tolerance=inputs.bound_tolerance,
            time_budget=inputs.time_budget,
            objective_tasks=inputs.objective_tasks,
        )
        self.label = self.qp.label
        self._stack, self._x0, self._box, self._out = (
            inputs.stack,
            inputs.qdot_prev,
            inputs.box,
            inputs.out,
        )
        self._rows = None if inputs.collision is None else inputs.collision.rows

    def solve(self, lower: Array, upper: Array) -> Answer:
        """The QP's accepted answer (in the command buffer), or its rejection's reason."""
        answer = self.qp.solve(
            self._stack, lower, upper, self._x0, self._out, self._box, self._rows
        )
        return Answer(answer.x, self.label, answer.reason, "none", answer.status, answer.iterations)


class SNSStrategy:
    """Saturation in the Null Space (:class:`~shellguide.solvers.sns.SNSSolver`) as a
    :class:`Strategy`: status ``scaled`` when a task was scaled down; a non-finite answer, a
    failure or an answer later than ``time_budget`` (checked during the solve too, so a large
    stack stops within one saturation step of it) is a reason for the fallback chain."""

    label = "sns"

    def __init__(self, inputs: StrategyInputs) -> None:
        self.sns = SNSSolver(inputs.levels, inputs.damping)
        self.time_budget = inputs.time_budget
        self.collision = inputs.collision

    def solve(self, lower: Array, upper: Array) -> Answer:
        """This tick's SNS answer, or why it may not be commanded."""
        budget = self.time_budget
        t0 = time.perf_counter()
        deadline = None if budget is None else t0 + budget
        try:
            with np.errstate(all="ignore"):
                out = self.sns.solve(lower, upper, deadline)
        except OverBudgetError:
            reason = f"sns solve over its time budget of {budget} s"
            return Answer(None, self.label, reason, "none", Status.FAILED)
        except Exception as exc:  # as the closed forms: any failure ends in the fallback chain
            return Answer(None, self.label, f"sns: {_describe(exc)}", "none", Status.FAILED)
        if not np.all(np.isfinite(out.qdot)):
            reason = "sns returned a non-finite command"
            return Answer(None, self.label, reason, "none", Status.FAILED)
        if deadline is not None and time.perf_counter() > deadline:
            reason = f"sns solve over its time budget of {budget} s"
            return Answer(None, self.label, reason, "none", Status.FAILED)
        qdot, row_scaled = out.qdot, False
        if self.collision is not None and self.collision.rows.count:
            # the box's command (SNS is in it up to round-off), then into the rows
            qdot, row_scaled = _into_rows(self.collision, np.clip(qdot, lower, upper))
        scaled = row_scaled or any(s < 1.0 for s in out.scales)
        return Answer(qdot, self.label, None, "none", Status.SCALED if scaled else Status.SOLVED)


class ClosedFormStrategy:
    """One of the paper's closed forms (:class:`~shellguide.solvers.closed_form.
    ClosedFormSolver`, eqs. 5-29) followed by the limiter; also the fallback chain's step 2.

    ``solver`` is looked up on every solve, so a test may replace ``solver.solve``.
    """

    def __init__(self, name: str, inputs: StrategyInputs) -> None:
        self.solver = ClosedFormSolver(
            name, inputs.closed_form, split=inputs.split_rotation_translation
        )
        self.label = name
        self.limiter = inputs.limiter
        self.groups = inputs.groups
        self._buffer = np.zeros(inputs.nv)
        self.collision = inputs.collision

    def solve(self, lower: Array, upper: Array) -> Answer:
        """Solve and bring the result inside the box; a strategy's failure (singular
        matrix, non-finite result) is a reason, never an exception."""
        out, name = self._buffer, self.label
        try:
            with np.errstate(all="ignore"):
                self.solver.solve(self.groups, out)
            if not np.all(np.isfinite(out)):
                return Answer(None, name, f"{name} returned a non-finite command", "none")
            qdot, limiter = limit_to_box(out, lower, upper, self.limiter)
            qdot, _ = _into_rows(self.collision, qdot)  # then into the collision rows
        # Any Exception (LinAlgError, ArithmeticError, but also a RuntimeError, TypeError or
        # MemoryError of a strategy or a user task's terms): a reason, never a crash; the
        # chain then ends in rest (configuration mistakes are rejected at construction).
        except Exception as exc:
            return Answer(None, name, f"{name}: {_describe(exc)}", "none")
        return Answer(qdot, name, None, limiter)


@dataclass(frozen=True)
class StrategySpec:
    """A registry entry: the factory, and whether the strategy is the whole-body QP (it alone
    reads the QP objective, the axial and posture tasks and the back-end)."""

    make: Callable[[StrategyInputs], Strategy]
    whole_body: bool = False
    #: Whether it may be the fallback: a closed form that never fails numerically.
    never_fails: bool = False


def _closed_form_spec(name: str) -> StrategySpec:
    def make(inputs: StrategyInputs) -> Strategy:
        return ClosedFormStrategy(name, inputs)

    return StrategySpec(make, never_fails=name not in ("inverse", "pseudo_inverse"))


#: Every strategy by the name ``solver=`` accepts: the QP, SNS, then the closed forms.
STRATEGIES: dict[str, StrategySpec] = {
    "qp": StrategySpec(QPStrategy, whole_body=True),
    "sns": StrategySpec(SNSStrategy),
    **{name: _closed_form_spec(name) for name in sorted(CLOSED_FORMS)},
}
