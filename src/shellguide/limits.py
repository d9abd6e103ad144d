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

from shellguide import fastpath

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

    #: Whether :meth:`contains` can ever say ``True`` (``LimitSet`` asks only such limits).
    has_fast_path: bool = False

    def contains(
        self,
        q: NDArray[np.float64],
        dt: float,
        lower: NDArray[np.float64],
        upper: NDArray[np.float64],
    ) -> bool:
        """Whether this tick's box certainly contains ``[lower, upper]`` with room to spare
        (every bound more than 1e-6 rad/s beyond it), for every joint.

        :class:`LimitSet` then skips the limit this tick: intersecting with it would change
        nothing and flag nothing, and no bound of it can be active. Its ``lower``/``upper``
        then keep the values of the last tick it was evaluated. ``False`` (the default) is
        always correct; a limit overriding this sets :attr:`has_fast_path`.
        """
        return False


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
    speed_bound
        Optional (nv,): speeds (rad/s) the box of the limits before this one usually stays
        within (the velocity limit). It enables :meth:`contains`: a joint farther from both
        its limits than the distance from which this box admits more than ``speed_bound``
        cannot make this limit bind, so :class:`LimitSet` skips its evaluation when every
        joint is that far and the current box is within ``speed_bound``.
    """

    name = "position"

    def __init__(
        self,
        q_min: NDArray[np.float64],
        q_max: NDArray[np.float64],
        a_max: NDArray[np.float64],
        gain: float = 0.5,
        return_inside: bool = False,
        speed_bound: NDArray[np.float64] | None = None,
    ) -> None:
        super().__init__(len(q_min))
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"gain must be in (0, 1], got {gain}")
        self.q_min = np.asarray(q_min, dtype=np.float64)
        self.q_max = np.asarray(q_max, dtype=np.float64)
        self.a_max = np.asarray(a_max, dtype=np.float64)
        self.gain = gain
        self.return_inside = return_inside
        self.has_fast_path = speed_bound is not None
        self._speed: list[float] = []
        if speed_bound is not None:
            speed = np.asarray(speed_bound, dtype=np.float64)
            if speed.shape != self.q_min.shape or not np.all(speed >= 0.0):
                raise ValueError(f"speed_bound must be {len(q_min)} speeds >= 0, got {speed!r}")
            self._speed = speed.tolist()
        self._far_dt: float | None = None
        self._far_lower: list[float] = []
        self._far_upper: list[float] = []

    def far_distance(self, dt: float) -> NDArray[np.float64]:
        """Per joint, a distance to a limit from which this box admits at least
        ``speed_bound + 1e-6`` rad/s towards it (and any speed away from it).

        Towards a limit at distance ``d >= 0`` the bound is at least ``min(gain d / dt,
        braking speed(d))`` (the step bound is raised, never lowered, to ``qdot_prev - a dt``),
        which grows with ``d``; the distance is found from the braking bound's closed form and
        then checked (and grown until it holds) with :meth:`_braking_speed` itself.
        """
        speed = np.asarray(self._speed, dtype=np.float64) * (1.0 + 1e-9) + 1e-6
        a = self.a_max
        with np.errstate(invalid="ignore", over="ignore"):  # a huge dt: an infinite distance
            # Both sampled forms of the braking bound are met from here (sqrt(2ad) - a dt / 2
            # and the continuous stopping distance after the tick, v dt + v^2 / (2a)).
            d = np.maximum((speed + a * dt) ** 2 / (2.0 * a), speed * dt / self.gain)
            d = d * (1 + 1e-6)
            for _ in range(60):
                short = ~(self._braking_speed(d, dt) >= speed) | ~(self.gain * d / dt >= speed)
                if not short.any():
                    break
                d = np.where(short, 2.0 * d, d)
            else:  # a braking bound that never reaches the speed: never skip
                d[:] = np.inf
        return np.asarray(np.where(np.isnan(d), np.inf, d), dtype=np.float64)

    def contains(
        self,
        q: NDArray[np.float64],
        dt: float,
        lower: NDArray[np.float64],
        upper: NDArray[np.float64],
    ) -> bool:
        """``True`` when every joint is farther than :meth:`far_distance` from both its limits
        and ``[lower, upper]`` is within ``speed_bound`` (see :meth:`Limit.contains`).

        Python floats: a few joints, where NumPy's per-call cost dominates. A non-finite
        ``q`` fails the comparison (the general path handles it).
        """
        if not (self.has_fast_path and fastpath.ENABLED):
            return False
        if dt != self._far_dt:
            d = self.far_distance(dt)
            with np.errstate(invalid="ignore"):  # inf - inf: no limit on either side
                self._far_lower = np.where(
                    np.isfinite(self.q_min), self.q_min + d, -np.inf
                ).tolist()
                self._far_upper = np.where(np.isfinite(self.q_max), self.q_max - d, np.inf).tolist()
            self._far_dt = dt
        for x, far_lo, far_up, lo, up, v in zip(
            q.tolist(),
            self._far_lower,
            self._far_upper,
            lower.tolist(),
            upper.tolist(),
            self._speed,
            strict=True,
        ):
            if not (far_lo < x < far_up and -v <= lo and up <= v):
                return False
        return True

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
        #: The limits evaluated by the last :meth:`compute` (all, unless some were skipped).
        self.evaluated: tuple[Limit, ...] = tuple(limits)
        self._all = self.evaluated
        self._fast = tuple(lim.has_fast_path for lim in limits)
        self._evaluated: dict[int, tuple[Limit, ...]] = {}

    def compute(self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float) -> None:
        """Compute the combined box for this tick."""
        if self.conflicts:
            self.conflicts = {}
        box = self.bounds
        current_lower: NDArray[np.float64] | None = None
        current_upper = self.upper
        skipped, bit = 0, 1  # bit mask of the limits skipped this tick
        for lim, fast in zip(self.limits, self._fast, strict=True):
            if (
                fast
                and current_lower is not None
                and lim.contains(q, dt, current_lower, current_upper)
            ):
                skipped |= bit
                bit <<= 1
                continue
            bit <<= 1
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


def _check_positive(name: str, values: NDArray[np.float64]) -> None:
    """ValueError naming the joints whose limit is not a finite positive number."""
    bad = [j for j, v in enumerate(values.tolist()) if not (math.isfinite(v) and v > 0)]
    if bad:
        raise ValueError(
            f"{name} must be finite and > 0 for every joint; joints {bad} have "
            f"{[float(values[j]) for j in bad]}"
        )
