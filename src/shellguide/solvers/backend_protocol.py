"""The QP back-end protocol: :class:`QPBackend` solves, :class:`QPResult` is its answer.

Every back-end solves ``min 1/2 x^T H x + g^T x, lb <= x <= ub`` and, when it
:attr:`~QPBackend.takes_rows`, also general rows ``G x <= h`` (the collision limit's,
:mod:`shellguide.limits.collision`); whether its answer is commanded
is decided by :class:`shellguide.solvers.qp.QPSolver` (docs/api.md).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["QPBackend", "QPResult"]

Array = NDArray[np.float64]


@dataclass(slots=True)
class QPResult:
    """What one solve produced.

    Attributes
    ----------
    x
        The solution (nv,), or ``None`` when the solver found none.
    status
        ``"solved"`` or why not (the solver's own words).
    iterations
        Iterations the solver reports, ``None`` if it does not say.
    solve_time
        Seconds spent in the solve (filled by :class:`~shellguide.solvers.qp.QPSolver`).
    reason
        Set by :class:`~shellguide.solvers.qp.QPSolver` when the answer was rejected (no
        solution, malformed, non-finite, out of the box, over the time budget); ``None`` when
        it was accepted.
    """

    x: Any
    status: str
    iterations: int | None = None
    solve_time: float = 0.0
    reason: str | None = None
    #: The back-end's own guarantee, if any: ``x`` lies within this distance (rad/s) of the
    #: box it was given (an exit flag that certifies primal feasibility to a tolerance).
    #: :class:`~shellguide.solvers.qp.QPSolver` then skips measuring the distance (the answer
    #: is still clipped into the box and checked finite).
    within: float | None = None

    @property
    def accepted(self) -> bool:
        """Whether the answer may be commanded."""
        return self.reason is None and self.x is not None


class QPBackend(ABC):
    """A QP solver for ``min 1/2 x^T H x + g^T x, lb <= x <= ub``."""

    name: str
    #: ``True`` when :meth:`solve` does no NumPy floating-point arithmetic itself (only a
    #: compiled solver's calls), so that no NumPy warning or ``np.seterr`` error can come from
    #: it: :class:`~shellguide.solvers.qp.QPSolver` then skips the ``np.errstate`` guard
    #: around the call (a guard costs as much as three small NumPy calls).
    numpy_free: bool = False
    #: ``False`` when :meth:`solve` never reads ``x0`` (its own warm start): it then gets
    #: ``None`` instead of a copy of the previous command.
    reads_x0: bool = True
    #: ``True`` when :meth:`solve` takes the keyword arguments ``G`` and ``h``: rows
    #: ``G x <= h`` beside the box (``G`` of a fixed shape per back-end, unused rows ``G = 0,
    #: h = inf``). They are passed only on ticks that have rows; a back-end without them
    #: (``False``, the default: user back-ends written for the box) is then not asked, its
    #: tick goes to the fallback chain, which satisfies the rows.
    takes_rows: bool = False

    @abstractmethod
    def solve(
        self,
        H: Array,
        g: Array,
        lb: Array,
        ub: Array,
        x0: Array | None,
        G: Array | None = None,
        h: Array | None = None,
    ) -> QPResult:
        """Solve in place of the previous tick's problem (warm start from ``x0`` if given);
        ``G``, ``h``: the rows, given only to a back-end that :attr:`takes_rows` (one that
        does not may leave them out of its signature).

        A back-end may raise or return garbage: :class:`~shellguide.solvers.qp.QPSolver`
        turns that into a rejected answer, never into a crash or an unchecked command.
        """
