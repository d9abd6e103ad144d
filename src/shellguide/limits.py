"""Hard joint limits as box bounds on the commanded joint velocity.

Each limit turns the state into a box ``lower <= qdot <= upper``:

* :class:`AccelerationLimit`: ``|qdot - qdot_prev| <= a_max dt`` (Table 2);
* :class:`VelocityLimit`: ``|qdot| <= v_max`` (Table 2);
* :class:`PositionLimit`: ``q + qdot dt`` stays inside ``[q_min, q_max]`` and, after the
  tick, the distance left covers the continuous stopping distance ``qdot^2 / (2 a_max)``, so
  the joint can brake before the limit whatever the later ticks' dt (and symmetrically).

:class:`LimitSet` intersects them **in priority order** (acceleration, then velocity, then
position). The acceleration box always contains a command the drive can execute; where a later
box does not meet the current one (a previous command faster than today's velocity limit, a
joint already beyond a position limit), the command goes to the nearest point of the current
box, i.e. it decelerates as fast as the acceleration limit allows, and the joint is flagged.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import NDArray

__all__ = ["AccelerationLimit", "Limit", "LimitSet", "PositionLimit", "VelocityLimit"]

#: Gap (rad/s) between two boxes below which :class:`LimitSet` does not report a conflict.
CONFLICT_TOLERANCE = 1e-9


class Limit(ABC):
    """A hard limit expressed as a box on the joint velocity command."""

    #: Short name used in diagnostics (``"velocity"``, ``"acceleration"``, ``"position"``).
    name: str
    #: Whether ``lower > upper`` can happen for this limit (a position limit's box is inverted
    #: for a joint beyond it). :class:`LimitSet` uses it to skip an exact test: the
    #: intersection with a box that cannot be inverted is empty only where it collapses to a
    #: point. Leave it ``True`` unless ``lower <= upper`` always holds.
    may_invert: bool = True

    def __init__(self, nv: int) -> None:
        #: ``[lower; upper]`` (2 x nv); ``lower`` and ``upper`` are views of its rows, so that
        #: :class:`LimitSet` intersects both bounds in one call. Fill them in place.
        self.bounds = np.zeros((2, nv))
        self.lower = self.bounds[0]
        self.upper = self.bounds[1]

    def bounds_array(self) -> NDArray[np.float64]:
        """``[lower; upper]`` as one (2 x nv) array (a copy if a subclass rebound them)."""
        bounds = self.bounds
        if self.lower.base is not bounds or self.upper.base is not bounds:
            bounds = np.vstack([self.lower, self.upper])
        return bounds

    @abstractmethod
    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Fill ``self.lower`` and ``self.upper`` for this tick."""


class VelocityLimit(Limit):
    """``-v_max <= qdot <= v_max``."""

    name = "velocity"
    may_invert = False

    def __init__(self, v_max: NDArray[np.float64]) -> None:
        super().__init__(len(v_max))
        self.v_max = np.asarray(v_max, dtype=np.float64)
        _check_positive("v_max", self.v_max)
        np.negative(self.v_max, out=self.lower)
        self.upper[:] = self.v_max

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """The box is constant."""


class AccelerationLimit(Limit):
    """``qdot_prev - a_max dt <= qdot <= qdot_prev + a_max dt``."""

    name = "acceleration"
    may_invert = False

    def __init__(self, a_max: NDArray[np.float64]) -> None:
        super().__init__(len(a_max))
        self.a_max = np.asarray(a_max, dtype=np.float64)
        _check_positive("a_max", self.a_max)
        self._signed_step = np.zeros((2, len(a_max)))  # [-a_max dt; a_max dt]
        self._dt: float | None = None

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Centre the box on the previous command."""
        if dt != self._dt:
            np.multiply(self.a_max, dt, out=self._signed_step[1])
            np.negative(self._signed_step[1], out=self._signed_step[0])
            self._dt = dt
        # qdot_prev + (-a dt) is exactly qdot_prev - a dt in IEEE arithmetic.
        np.add(qdot_prev, self._signed_step, out=self.bounds)


class PositionLimit(Limit):
    """Keep ``q + qdot dt`` within ``[q_min, q_max]`` with room to brake.

    Parameters
    ----------
    q_min, q_max
        Bounds (``-inf``/``inf`` where a joint has none).
    a_max
        Acceleration limits, for the braking bound (``v dt + v^2 / (2 a_max) <= d``, where
        ``d`` is the distance to the limit; see :meth:`_braking_speed`).
    gain
        Fraction in (0, 1] of the remaining distance that one tick may cover (as mink's
        ``ConfigurationLimit``); 1 reaches the limit in one tick. Where keeping to it would
        need braking harder than ``a_max``, the joint brakes at ``a_max`` instead (the braking
        bound guarantees it still stops inside).
    return_inside
        What a joint *beyond* a limit (limits tightened at run time, a robot started outside)
        may do. ``False`` (default): it may not move further out and may move back in when
        pushed, but the box contains rest, so the robot never moves by itself next to a
        person. ``True``: the box points back inside, so the joint returns at up to ``gain``
        of its excess per tick even with no demand (mink's behaviour).
    """

    name = "position"

    def __init__(
        self,
        q_min: NDArray[np.float64],
        q_max: NDArray[np.float64],
        a_max: NDArray[np.float64],
        gain: float = 0.5,
        return_inside: bool = False,
    ) -> None:
        super().__init__(len(q_min))
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"gain must be in (0, 1], got {gain}")
        self.q_min = np.asarray(q_min, dtype=np.float64)
        self.q_max = np.asarray(q_max, dtype=np.float64)
        self.a_max = np.asarray(a_max, dtype=np.float64)
        self.gain = gain
        self.return_inside = return_inside

    def _braking_speed(self, d: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
        """Largest speed ``v >= 0`` this tick such that the distance left after the tick still
        covers the continuous stopping distance: ``d - v dt >= v^2 / (2 a_max)``.

        That is ``v = sqrt((a dt)^2 + 2 a d) - a dt``, computed as ``hypot(a dt, sqrt(2 a d))
        - a dt`` (no overflow of ``(a dt)^2``; an infinite ``d`` gives ``inf``). The set
        ``{(d, v): d >= v^2 / (2a)}`` is invariant under braking at ``a_max`` for **any** later
        dt: from ``v``, braking for ``dt'`` gives ``v' = v - a dt'`` and covers
        ``v' dt' + v'^2 / (2a) = v^2 / (2a) - a dt'^2 / 2`` at most, so the next tick's bound
        admits ``v'`` whatever ``dt'`` is (a late tick of 50 ms in a 1 ms loop included). The
        sampled-time bound ``sqrt(2 a d) - a dt / 2`` used before assumed every later tick had
        this tick's dt; a single late tick then made the joint cross its limit (issue 9).
        """
        a_dt = self.a_max * dt
        v = np.hypot(a_dt, np.sqrt(2.0 * self.a_max * d)) - a_dt
        return np.asarray(np.fmax(v, 0.0), dtype=np.float64)  # inf - inf (dt ~ 1e300): 0

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Bound the step and the speed towards each limit.

        Inside the limits, the ``gain`` bound never asks to brake harder than ``a_max``
        (where it would, the braking bound alone keeps the joint inside); beyond a limit the
        box forbids moving further out, and points back inside if ``return_inside``.
        """
        with np.errstate(invalid="ignore", over="ignore"):
            up = self.q_max - q
            lo = self.q_min - q
            a_dt = self.a_max * dt
            brake_up = self._braking_speed(np.maximum(up, 0.0), dt)
            brake_lo = -self._braking_speed(np.maximum(-lo, 0.0), dt)
            step_up = self.gain * up / dt
            step_lo = self.gain * lo / dt
            step_up = np.where(up >= 0.0, np.maximum(step_up, qdot_prev - a_dt), step_up)
            step_lo = np.where(lo <= 0.0, np.minimum(step_lo, qdot_prev + a_dt), step_lo)
            np.minimum(step_up, brake_up, out=self.upper)
            np.maximum(step_lo, brake_lo, out=self.lower)
        # Beyond a limit the step back inside can exceed the (conservative) braking bound
        # towards the opposite limit (a range of a few a_max dt^2): the step back
        # wins, it cannot reach the opposite limit this tick. The box is never inverted.
        np.minimum(self.lower, self.upper, out=self.lower, where=q > self.q_max)
        np.maximum(self.upper, self.lower, out=self.upper, where=q < self.q_min)
        if not self.return_inside:
            # Beyond a limit: no further out, back in only on demand; rest stays allowed.
            np.maximum(self.upper, 0.0, out=self.upper, where=q > self.q_max)
            np.minimum(self.lower, 0.0, out=self.lower, where=q < self.q_min)
        # Joints without a limit (inf - q) give inf or nan: leave them unbounded; so are joints
        # whose position is unknown (non-finite q): no position bound can be evaluated.
        unknown = ~np.isfinite(q)
        self.upper[~np.isfinite(self.q_max) | unknown] = np.inf
        self.lower[~np.isfinite(self.q_min) | unknown] = -np.inf


class LimitSet:
    """Intersect limits in priority order into one box (see the module docstring).

    After :meth:`compute`, ``lower``/``upper`` hold the box and ``conflicts`` names, for each
    limit that could not be met by some joint, the joints' indices.
    """

    def __init__(self, limits: list[Limit]) -> None:
        if not limits:
            raise ValueError("at least one limit is needed")
        self.limits = limits
        nv = len(limits[0].lower)
        self.conflicts: dict[str, NDArray[np.intp]] = {}
        # [lower; upper] as one array (lower/upper are views of it), and work arrays: a tick
        # allocates nothing here when no limit conflicts.
        self.bounds = np.zeros((2, nv))
        self.lower = self.bounds[0]
        self.upper = self.bounds[1]
        self._clipped = np.zeros((2, nv))
        self._collapsed = np.zeros(nv, dtype=bool)
        self._above = np.zeros(nv, dtype=bool)
        self._below = np.zeros(nv, dtype=bool)
        self._gap = np.zeros(nv)

    def compute(self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float) -> None:
        """Compute the combined box for this tick."""
        if self.conflicts:
            self.conflicts = {}
        box = self.bounds
        current_lower: NDArray[np.float64] | None = None
        current_upper = self.upper
        for lim in self.limits:
            lim.compute_bounds(q, qdot_prev, dt)
            bounds = lim.bounds
            if lim.lower.base is not bounds or lim.upper.base is not bounds:
                bounds = lim.bounds_array()
            if current_lower is None:
                current_lower, current_upper = bounds[0], bounds[1]
                continue
            # Intersection: clip both of the limit's bounds to the current box, i.e.
            # clip(x, lower, upper) = min(max(x, lower), upper); where the intersection is
            # empty, it collapses onto the nearest point of the current box.
            clipped = self._clipped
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
            np.copyto(box, clipped)
            current_lower, current_upper = self.lower, self.upper
        if current_lower is not self.lower and current_lower is not None:
            np.copyto(self.lower, current_lower)
            np.copyto(self.upper, current_upper)

    def active(self, qdot: NDArray[np.float64], tol: float = 1e-9) -> list[tuple[int, str, str]]:
        """``(joint index, limit name, "lower"|"upper")`` for every bound ``qdot`` touches."""
        out: list[tuple[int, str, str]] = []
        # Python floats: a few joints, where NumPy's per-call cost dominates.
        lower, upper = self.lower.tolist(), self.upper.tolist()
        for j, x in enumerate(qdot.tolist()):
            if not (x <= lower[j] + tol or x >= upper[j] - tol):
                continue
            for lim in self.limits:
                if abs(x - float(lim.upper[j])) <= tol:
                    out.append((j, lim.name, "upper"))
                elif abs(x - float(lim.lower[j])) <= tol:
                    out.append((j, lim.name, "lower"))
        return out


def _check_positive(name: str, values: NDArray[np.float64]) -> None:
    """ValueError naming the joints whose limit is not a finite positive number."""
    bad = [j for j, v in enumerate(values.tolist()) if not (math.isfinite(v) and v > 0)]
    if bad:
        raise ValueError(
            f"{name} must be finite and > 0 for every joint; joints {bad} have "
            f"{[float(values[j]) for j in bad]}"
        )
