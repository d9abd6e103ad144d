"""What one tick returns: the command and its diagnostics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from shellguide.diagnostics import ActiveBound, Flag

__all__ = ["StepInfo", "StepResult"]

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class StepInfo:
    """Diagnostics of one tick.

    Attributes
    ----------
    solver
        What produced the command: ``"qp/<backend>"``, a strategy name, or ``"rest"``.
    requested
        The solver that was asked for.
    status
        The solver's status text (``"solved"`` or why it failed).
    fallback
        Whether the command came from the fallback chain.
    fallback_reason
        Why the requested solver's answer was not used.
    limiter
        For closed-form commands: ``"none"``, ``"clip"``, ``"scale"`` or ``"scale->clip"``.
    active_limits
        Each bound the command touches, an :class:`~shellguide.diagnostics.ActiveBound`
        (``joint``, ``limit``, ``side``) whose text is ``"<joint>:<limit>_<lower|upper>"``.
    flags
        Input problems handled this tick, each a :class:`~shellguide.diagnostics.Flag`
        (``kind``, ``subject``) whose text is one of ``reading_nonfinite:<shell>``,
        ``reading_clamped:<shell>``, ``no_reading:<shell>``, ``reading_stale:<shell>``,
        ``reading_future:<shell>``, ``input_timeout``, ``q_nonfinite``,
        ``<limit>_unreachable:<joint>`` (the previous command is outside today's box:
        decelerating at the acceleration limit).
    active_tasks
        Task terms that made a demand.
    solve_time
        Seconds spent in the solver (QP or closed form) this tick.
    iterations
        The QP back-end's iterations when it reports them, else ``None``.
    """

    solver: str
    requested: str
    status: str
    fallback: bool
    fallback_reason: str | None
    limiter: str
    active_limits: tuple[ActiveBound, ...]
    flags: tuple[Flag, ...]
    active_tasks: tuple[str, ...]
    solve_time: float
    iterations: int | None = None


@dataclass(frozen=True, slots=True)
class StepResult:
    """Output of :meth:`Controller.step`: ``qdot`` (nv,) to command, and ``info``."""

    qdot: Array
    info: StepInfo
