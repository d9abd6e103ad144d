"""Intersecting limits in priority order into one box (see :mod:`shellguide.limits`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from shellguide.limits.limit import Limit

__all__ = ["CONFLICT_TOLERANCE", "LimitSet"]

#: Gap (rad/s) between two boxes below which :class:`LimitSet` does not report a conflict.
CONFLICT_TOLERANCE = 1e-9


class LimitSet:
    """Intersect limits in priority order into one box (see the module docstring).

    After :meth:`compute`, ``lower``/``upper`` hold the box and ``conflicts`` names, for each
    limit that could not be met by some joint, the joints' indices. A limit whose
    :meth:`Limit.contains` says it cannot bind this tick is not evaluated (``evaluated``
    lists the limits that were): the box, the conflicts and the active bounds are the same.
    """

    def __init__(self, limits: list[Limit]) -> None:
        if not limits:
            raise ValueError("at least one limit is needed")
        self.limits = limits
        nv = len(limits[0].lower)
        self.conflicts: dict[str, NDArray[np.intp]] = {}
        #: Names of the untrusted (user) limits that raised or gave NaN bounds last tick.
        self.failed: list[str] = []
        # [lower; upper] as one array (lower/upper are views of it), and work arrays: a tick
        # allocates nothing here when no limit conflicts.
        self.bounds = np.zeros((2, nv))
        self.lower = self.bounds[0]
        self.upper = self.bounds[1]
        self._flat = self.bounds.reshape(-1)  # a view: [lower, upper] as one row
        self._clipped = np.zeros((2, nv))
        self._collapsed = np.zeros(nv, dtype=bool)
        self._above = np.zeros(nv, dtype=bool)
        self._below = np.zeros(nv, dtype=bool)
        self._gap = np.zeros(nv)
        #: The limits evaluated by the last :meth:`compute` (all, unless some were skipped).
        self.evaluated: tuple[Limit, ...] = tuple(limits)
        self._all = self.evaluated
        self._fast = tuple(lim.has_fast_path for lim in limits)
        self._evaluated: dict[int, tuple[Limit, ...]] = {}
        self._items = tuple(zip(limits, self._fast, strict=True))

    def compute(self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float) -> None:
        """Compute the combined box for this tick."""
        if self.conflicts:
            self.conflicts = {}
        if self.failed:
            self.failed = []
        box = self.bounds
        current_lower: NDArray[np.float64] | None = None
        current_upper = self.upper
        skipped, bit = 0, 1  # bit mask of the limits skipped this tick
        for lim, fast in self._items:
            if (
                fast
                and current_lower is not None
                and lim.contains(q, dt, current_lower, current_upper)
            ):
                skipped |= bit
                bit <<= 1
                continue
            bit <<= 1
            if lim.trusted:
                lim.compute_bounds(q, qdot_prev, dt)
                bounds = lim.bounds
                if lim.lower.base is not bounds or lim.upper.base is not bounds:
                    bounds = lim.bounds_array()
            else:
                untrusted = self._checked_bounds(lim, q, qdot_prev, dt)
                if untrusted is None:  # no constraint this tick: reported, not evaluated
                    skipped |= bit >> 1
                    continue
                bounds = untrusted
            if current_lower is None:
                current_lower, current_upper = bounds[0], bounds[1]
                continue
            # Intersection: clip both of the limit's bounds to the current box, i.e.
            # clip(x, lower, upper) = min(max(x, lower), upper); where the intersection is
            # empty, it collapses onto the nearest point of the current box.
            # (Straight into the box while the current box is still the first limit's.)
            clipped = self._clipped if current_lower is self.lower else box
            np.maximum(bounds, current_lower, out=clipped)
            np.minimum(clipped, current_upper, out=clipped)
            # The intersection is empty where the limit's lower bound is above the current
            # upper one or its upper bound below the current lower one. For a limit whose box
            # cannot be inverted, an empty intersection collapses to a point (and so does
            # everything when the current box is inverted), so that test runs only where
            # clipped lower == clipped upper.
            if lim.may_invert:
                suspect = True
            else:
                collapsed = self._collapsed
                np.equal(clipped[0], clipped[1], out=collapsed)
                suspect = bool(np.count_nonzero(collapsed))  # (a quarter of ndarray.any's cost)
            if suspect:
                above, below = self._above, self._below
                # A gap of a few ulps is rounding (e.g. braking exactly at the braking
                # bound), not a conflict worth flagging; the clip above still closes it.
                gap = self._gap
                np.subtract(bounds[0], current_upper, out=gap)
                np.greater(gap, CONFLICT_TOLERANCE, out=above)
                np.subtract(current_lower, bounds[1], out=gap)
                np.greater(gap, CONFLICT_TOLERANCE, out=below)
                np.logical_or(above, below, out=above)
                if np.count_nonzero(above):
                    self.conflicts[lim.name] = np.flatnonzero(above)
            if clipped is not box:
                np.copyto(box, clipped)
            current_lower, current_upper = self.lower, self.upper
        if current_lower is not self.lower and current_lower is not None:
            np.copyto(self.lower, current_lower)
            np.copyto(self.upper, current_upper)
        if not skipped:
            self.evaluated = self._all
        else:
            evaluated = self._evaluated.get(skipped)
            if evaluated is None:
                evaluated = self._evaluated[skipped] = tuple(
                    lim for k, lim in enumerate(self.limits) if not skipped >> k & 1
                )
            self.evaluated = evaluated

    def _checked_bounds(
        self, lim: Limit, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> NDArray[np.float64] | None:
        """An untrusted (user) limit's ``[lower; upper]``, or ``None`` (recorded in
        :attr:`failed`) when its ``compute_bounds`` raised or its bounds are not a (2, nv)
        array of numbers: that limit is no constraint this tick, the others still hold."""
        try:
            lim.compute_bounds(q, qdot_prev, dt)
            bounds = np.asarray(lim.bounds_array(), dtype=np.float64)
            if bounds.shape == self.bounds.shape and not np.isnan(bounds).any():
                return bounds
        except Exception:  # a user limit must not take the tick down (docs/safety.md)
            pass
        self.failed.append(lim.name)
        return None

    def active(self, qdot: NDArray[np.float64], tol: float = 1e-9) -> list[tuple[int, str, str]]:
        """``(joint index, limit name, "lower"|"upper")`` for every bound ``qdot`` touches."""
        out: list[tuple[int, str, str]] = []
        # Python floats: a few joints, where NumPy's per-call cost dominates.
        lower, upper = self.lower.tolist(), self.upper.tolist()
        for j, x in enumerate(qdot.tolist()):
            if not (x <= lower[j] + tol or x >= upper[j] - tol):
                continue
            for lim in self.evaluated:  # a skipped limit is far from every bound
                if abs(x - float(lim.upper[j])) <= tol:
                    out.append((j, lim.name, "upper"))
                elif abs(x - float(lim.lower[j])) <= tol:
                    out.append((j, lim.name, "lower"))
        return out
