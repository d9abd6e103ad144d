"""What one tick returns: the command and its diagnostics."""

from __future__ import annotations

from dataclasses import FrozenInstanceError, dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from shellguide.core.diagnostics import ActiveBound, Flag
from shellguide.solvers.limiting import LimiterName

__all__ = ["StepInfo", "StepResult"]

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True, init=False)
class StepInfo:
    """Diagnostics of one tick.

    Attributes
    ----------
    solver
        What produced the command: ``"qp/<backend>"``, a strategy name, or ``"rest"``.
    requested
        The solver that was asked for.
    status
        A :class:`~shellguide.solvers.strategy.Status` (``"solved"``, ``"scaled"``,
        ``"no demand"``, ``"failed"``; a ``str``), or a QP back-end's own words for why it
        did not solve (``"daqp exitflag -1"``).
    fallback
        Whether the command came from the fallback chain.
    fallback_reason
        Why the requested solver's answer was not used.
    limiter
        For closed-form commands: ``"none"``, ``"clip"``, ``"scale"`` or ``"scale->clip"``.
    active_limits
        Each bound the command touches, an :class:`~shellguide.core.diagnostics.ActiveBound`
        (``joint``, ``limit``, ``side``) whose text is ``"<joint>:<limit>_<lower|upper>"``.
    flags
        Input problems handled this tick, each a :class:`~shellguide.core.diagnostics.Flag`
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
        The QP back-end's iterations when it reports them, else ``None`` (the compiled
        engine reports its own box QP's).
    engine
        Which engine ran the tick: ``"compiled"`` (:mod:`shellguide.engine`) or
        ``"python"``.
    """

    solver: str
    requested: str
    status: str
    fallback: bool
    fallback_reason: str | None
    limiter: LimiterName
    active_limits: tuple[ActiveBound, ...]
    flags: tuple[Flag, ...]
    active_tasks: tuple[str, ...]
    solve_time: float
    iterations: int | None = None
    engine: str = "python"

    def __init__(
        self,
        solver: str,
        requested: str,
        status: str,
        fallback: bool,
        fallback_reason: str | None,
        limiter: LimiterName,
        active_limits: tuple[ActiveBound, ...],
        flags: tuple[Flag, ...],
        active_tasks: tuple[str, ...],
        solve_time: float,
        iterations: int | None = None,
        engine: str = "python",
    ) -> None:
        # Frozen like any frozen dataclass (assignment raises FrozenInstanceError), but set
        # through the slots' own setters: a third of the generated __init__'s cost per tick.
        s = _INFO_SETTERS
        s[0](self, solver)
        s[1](self, requested)
        s[2](self, status)
        s[3](self, fallback)
        s[4](self, fallback_reason)
        s[5](self, limiter)
        s[6](self, active_limits)
        s[7](self, flags)
        s[8](self, active_tasks)
        s[9](self, solve_time)
        s[10](self, iterations)
        s[11](self, engine)


class StepResult:
    """Output of :meth:`Controller.step`: ``qdot`` (nv,) to command, and ``info``.

    Immutable like a frozen dataclass (assignment raises ``FrozenInstanceError``). ``info``
    is built on first access from the values the tick recorded (the diagnostics are computed
    during the tick; only the :class:`StepInfo` object is made when asked for), so a control
    loop that reads only ``qdot`` does not pay for it.

    Parameters
    ----------
    qdot
        The command.
    info
        Its :class:`StepInfo`; or ``None`` with ``fields``, the values of its fields in order.
    """

    __slots__ = ("_fields", "_info", "qdot")

    if TYPE_CHECKING:  # the slots' types
        qdot: Array
        _info: StepInfo | None
        _fields: tuple[Any, ...]

    def __init__(
        self, qdot: Array, info: StepInfo | None = None, *, fields: tuple[Any, ...] = ()
    ) -> None:
        if info is None and len(fields) not in (10, 11, 12):
            raise TypeError("StepResult needs info, or the fields of its StepInfo")
        _SET_QDOT(self, qdot)
        _SET_INFO(self, info)
        _SET_FIELDS(self, fields)

    @property
    def info(self) -> StepInfo:
        """The tick's :class:`StepInfo`."""
        info = self._info
        if info is None:
            info = StepInfo(*self._fields)
            _SET_INFO(self, info)
        return info

    def __setattr__(self, name: str, value: object) -> None:
        raise FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name: str) -> None:
        raise FrozenInstanceError(f"cannot delete field {name!r}")

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        assert isinstance(other, StepResult)
        return bool((self.qdot, self.info) == (other.qdot, other.info))

    def __hash__(self) -> int:
        return hash((self.qdot, self.info))  # an ndarray is unhashable: TypeError, as before

    def __repr__(self) -> str:
        return f"StepResult(qdot={self.qdot!r}, info={self.info!r})"


_SET_QDOT = vars(StepResult)["qdot"].__set__
_SET_INFO = vars(StepResult)["_info"].__set__
_SET_FIELDS = vars(StepResult)["_fields"].__set__


def _setters(cls: type) -> tuple[Any, ...]:
    """The slot setters of a slotted dataclass's fields, in field order."""
    return tuple(getattr(cls, f.name).__set__ for f in fields(cls))


_INFO_SETTERS = _setters(StepInfo)
