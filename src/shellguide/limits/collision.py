"""Limits that are general linear rows ``G qdot <= h`` on the command, beside the box.

:class:`LinearRows` holds a tick's rows (fixed-size arrays, the first ``count`` set);
:class:`CollisionLimit` fills them from a distance-rate row source (the braking-aware
velocity dampers of :class:`shellguide.geometry.constraint.CollisionConstraint`, a layer
above: it is taken by its protocol, :class:`RowSource`) and resolves their conflicts with the
box by the documented priority (docs/obstacles.md, "Priority"):

1. the box (acceleration, velocity, position: the drive's hard limits) always holds;
2. ``c``, the point of the box closest to rest, must satisfy every row. Where it violates
   one, ``c`` is first moved toward the box's corner braking the violated rows hardest
   (:meth:`CollisionLimit._toward_braking`); a row the moved ``c`` still violates is relaxed
   to ``h_i = G_i c`` and flagged ``collision_relaxed``. The moved ``c`` is what the
   fallback chain's last resort commands. Both steps are continuous.

So the box and the rows always have a common point (``c``), every strategy can satisfy both,
and rest satisfies the rows whenever the box contains rest (``h >= 0`` from the source).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

__all__ = ["ROW_TOLERANCE", "CollisionLimit", "LinearRows", "RowSource"]

Array = NDArray[np.float64]

#: A command within this of a row (m/s of distance rate) counts as on it (binding).
ROW_TOLERANCE = 1e-7
#: A row whose coefficients are all within this of 0 is no constraint (its ``h`` is ``inf``).
NULL_ROW = 1e-12
#: A row violated at ``c`` by this much (m/s) or more moves the relaxation point fully.
RELAX_SCALE = 1e-3
#: A joint whose share of a violated row's largest coefficient is at least this goes to the
#: box's braking edge for that row.
BRAKE_SATURATION = 0.05


@dataclass(eq=False)
class LinearRows:
    """``G qdot <= h`` for this tick: ``G (max_rows, nv)``, ``h (max_rows,)``.

    The first ``count`` rows are set; the others are ``G = 0, h = inf`` (bind nothing).
    ``relaxed`` (``(max_rows,)`` bool) marks the rows relaxed to the box this tick;
    ``source`` gives each row's index in the source's rows (the rows no point of the box can
    reach are left out: :meth:`CollisionLimit.compute`).
    """

    G: Array
    h: Array
    relaxed: NDArray[np.bool_]
    source: NDArray[np.intp]
    count: int = 0

    @classmethod
    def empty(cls, max_rows: int, nv: int) -> LinearRows:
        """Rows that bind nothing."""
        return cls(
            np.zeros((max_rows, nv)),
            np.full(max_rows, np.inf),
            np.zeros(max_rows, bool),
            np.zeros(max_rows, np.intp),
        )

    def active(self) -> tuple[Array, Array]:
        """Views ``(G, h)`` of the ``count`` set rows."""
        return self.G[: self.count], self.h[: self.count]

    def violation(self, qdot: Array) -> float:
        """``max(G qdot - h)`` over the set rows (``-inf`` without rows)."""
        if self.count == 0:
            return -np.inf
        G, h = self.active()
        return float(np.max(G @ qdot - h))

    def binding(self, qdot: Array, tolerance: float = ROW_TOLERANCE) -> NDArray[np.intp]:
        """Indices of the set rows ``qdot`` is on (within ``tolerance``)."""
        G, h = self.active()
        return np.flatnonzero(G @ qdot >= h - tolerance)


class _SourceRows(Protocol):
    A: Array
    lower: Array
    count: int


class RowSource(Protocol):
    """What gives rows ``A qdot >= lower`` per tick (``CollisionConstraint``)."""

    def compute_rows(self, q: Array, qdot_prev: Array, dt: float) -> _SourceRows:
        """This tick's rows at ``q``, after a command ``qdot_prev``, for a tick of ``dt``."""
        ...


class CollisionLimit:
    """A hard limit of general linear rows from a :class:`RowSource`, composed by the
    controller after the box (:class:`shellguide.limits.LimitSet`).

    Parameters
    ----------
    source
        The row source (rows ``A qdot >= lower``: ``G = -A``, ``h = -lower``).
    nv
        Number of joint velocities.
    max_rows
        Size of the row arrays (the source's maximum number of rows).
    name
        The limit's name in diagnostics (``collision``).
    """

    def __init__(self, source: RowSource, nv: int, max_rows: int, name: str = "collision") -> None:
        self.source = source
        self.name = name
        self.rows = LinearRows.empty(max_rows, nv)
        self._rest = np.zeros(nv)

    def compute(self, q: Array, qdot_prev: Array, dt: float, lower: Array, upper: Array) -> int:
        """Fill :attr:`rows` for this tick against the box ``[lower, upper]``; the number of
        rows relaxed to the box (module docstring, priority 2)."""
        src = self.source.compute_rows(q, qdot_prev, dt)
        rows = self.rows
        m = rows.count = min(int(src.count), len(rows.h))
        G, h = rows.G, rows.h
        np.negative(src.A[:m], out=G[:m])
        np.negative(src.lower[:m], out=h[:m])
        G[m:] = 0.0
        h[m:] = np.inf
        # a row the command cannot change (its pair cannot move along its normal now) binds
        # nothing whatever h >= 0; as G = 0, h = inf it is what solvers expect of unused rows
        h[:m][np.max(np.abs(G[:m]), axis=1) <= NULL_ROW] = np.inf
        rows.relaxed[:] = False
        rest = self._rest  # the box's point closest to rest
        np.maximum(lower, 0.0, out=rest)
        np.minimum(rest, upper, out=rest)
        if m == 0:
            return 0
        achieved = G[:m] @ rest
        if np.any(achieved > h[:m]):  # brake along the violated rows, not only toward rest
            self._toward_braking(G[:m], achieved - h[:m], lower, upper)
            achieved = G[:m] @ rest
        over = achieved > h[:m]
        if np.any(over):
            rows.relaxed[:m] = over
            np.maximum(h[:m], achieved, out=h[:m])
        self._keep_reachable(m, lower, upper)
        return int(np.count_nonzero(over))

    def _toward_braking(self, G: Array, violation: Array, lower: Array, upper: Array) -> None:
        """Move :attr:`rest` (``c``, the box's point nearest rest) toward the box's corner that
        brakes the violated rows hardest, in place (docs/obstacles.md, "Priority").

        ``c`` brakes every joint toward 0, including a joint whose motion *opens* the gap:
        braking that one makes ``G c`` larger, so a row relaxed to ``G c`` let the strategy keep
        the closing joint fast and the opening one on (issue 23's push 0: joint 2 at -1.18
        rad/s, 70 ticks, into the table). The shift is ``-(sum_i w_i G_i / max|G_i|) /
        BRAKE_SATURATION`` box widths, ``w_i = min(1, violation_i / RELAX_SCALE)``: 0 where
        ``c`` meets every row (``c`` unchanged), continuous in the inputs, clipped to the box.
        """
        weight = np.clip(violation / RELAX_SCALE, 0.0, 1.0)
        scale = np.max(np.abs(G), axis=1)
        weight = np.divide(weight, scale, out=np.zeros_like(weight), where=scale > NULL_ROW)
        direction = weight @ G
        rest = self._rest
        rest -= direction * (upper - lower) / BRAKE_SATURATION
        np.maximum(rest, lower, out=rest)
        np.minimum(rest, upper, out=rest)

    def _keep_reachable(self, m: int, lower: Array, upper: Array) -> None:
        """Keep only the rows some point of the box can reach (within :data:`ROW_TOLERANCE`),
        moved to the front; ``source`` maps them back. A row no box point can violate
        changes neither the feasible set nor the flags; dropping it keeps the solvers' cost
        (often every row: the acceleration box is small) at the box-only one."""
        rows = self.rows
        G, h = rows.G[:m], rows.h[:m]
        reach = np.maximum(G * lower, G * upper).sum(axis=1)  # max over the box of G_i x
        keep = np.flatnonzero((reach > h - ROW_TOLERANCE) | rows.relaxed[:m])
        k = len(keep)
        if k < m:
            rows.G[:k], rows.h[:k] = G[keep], h[keep]
            rows.relaxed[:k] = rows.relaxed[keep]
            rows.G[k:m], rows.h[k:m], rows.relaxed[k:m] = 0.0, np.inf, False
        rows.source[:k] = keep
        rows.count = k

    @property
    def rest(self) -> Array:
        """This tick's box point closest to rest, moved toward braking along the rows it
        violated (:meth:`_toward_braking`): it satisfies every row."""
        return self._rest
