"""The position limit: ``q + qdot dt`` within ``[q_min, q_max]`` with room to brake."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from shellguide.limits.limit import Limit, frozen

__all__ = ["PositionLimit", "braking_speed"]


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
    trusted = True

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
        n = len(q_min)
        # _both_sides' constants and work arrays (the constants follow the parameters: see
        # _parameters_changed)
        self._sign = np.array([[1.0], [-1.0]])
        self._a_dt = np.zeros(n)
        self._w, self._t, self._b, self._r = (np.zeros((2, n)) for _ in range(4))
        self._in = np.zeros((2, n), dtype=bool)
        self._far_lower: list[float] = []
        self._far_upper: list[float] = []
        self._q_min = self._q_max = self._a_max = frozen(q_min)
        self._gain = 0.5
        self._hold_time = 0.0
        self._a_h = np.zeros(n)
        self.q_min, self.q_max, self.a_max, self.gain = q_min, q_max, a_max, gain
        self.return_inside = return_inside
        self.has_fast_path = speed_bound is not None
        self._speed: list[float] = []
        if speed_bound is not None:
            speed = np.asarray(speed_bound, dtype=np.float64)
            if speed.shape != self.q_min.shape or not np.all(speed >= 0.0):
                raise ValueError(f"speed_bound must be {n} speeds >= 0, got {speed!r}")
            self._speed = speed.tolist()

    # The parameters are read-only copies: the cached constants derived from them (the far
    # distances of contains, _both_sides' constants) are refreshed whenever one is assigned,
    # and an in-place change, which would leave them stale, raises instead.
    @property
    def q_min(self) -> NDArray[np.float64]:
        """Lower position limits (read-only; assign a new array to change them)."""
        return self._q_min

    @q_min.setter
    def q_min(self, value: NDArray[np.float64]) -> None:
        self._q_min = frozen(value)
        self._parameters_changed()

    @property
    def q_max(self) -> NDArray[np.float64]:
        """Upper position limits (read-only; assign a new array to change them)."""
        return self._q_max

    @q_max.setter
    def q_max(self, value: NDArray[np.float64]) -> None:
        self._q_max = frozen(value)
        self._parameters_changed()

    @property
    def a_max(self) -> NDArray[np.float64]:
        """Acceleration limits of the braking bound (read-only; assign to change them)."""
        return self._a_max

    @a_max.setter
    def a_max(self, value: NDArray[np.float64]) -> None:
        self._a_max = frozen(value)
        self._parameters_changed()

    @property
    def gain(self) -> float:
        """Fraction of the remaining distance one tick may cover, in (0, 1]."""
        return self._gain

    @gain.setter
    def gain(self, value: float) -> None:
        if not 0.0 < value <= 1.0:
            raise ValueError(f"gain must be in (0, 1], got {value}")
        self._gain = float(value)
        self._parameters_changed()

    @property
    def hold_time(self) -> float:
        """How long (s) a command may keep acting before the next one: the braking bound
        covers ``max(dt, hold_time)`` of motion at the commanded speed (default 0: one tick;
        the live loop sets its stall bound, docs/live.md)."""
        return self._hold_time

    @hold_time.setter
    def hold_time(self, value: float) -> None:
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f"hold_time must be a time >= 0 s, got {value!r}")
        self._hold_time = float(value)
        self._parameters_changed()

    def _horizon(self, dt: float) -> float:
        return max(dt, self._hold_time)

    def _parameters_changed(self) -> None:
        self._limits2 = np.array([self._q_max, self._q_min])
        self._two_a = 2.0 * self._a_max
        self._far_dt: float | None = None
        self._both_dt: float | None = None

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
            h = self._horizon(dt)
            d = np.maximum((speed + a * h) ** 2 / (2.0 * a), speed * dt / self.gain)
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
        if not self.has_fast_path:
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

    def _both_sides(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> bool:
        """The step and braking bounds of :meth:`compute_bounds` with both sides in one
        (2, nv) array, the lower side negated (``-lo``, ``-step_lo``, ...), in 18 NumPy calls
        instead of 36 for the two sides apart (measured worth 16-17 % of the tick with joints
        near their limits, docs/performance.md; ``tests/limits/test_position.py`` checks it
        bit for bit against the two-sided reference). Whether every joint is finite and
        inside its limits.
        """
        if dt != self._both_dt:
            np.multiply(self.a_max, dt, out=self._a_dt)
            np.multiply(self.a_max, self._horizon(dt), out=self._a_h)
            self._both_dt = dt
        a_dt, w, t, b, r, inside = self._a_dt, self._w, self._t, self._b, self._r, self._in
        sign = self._sign
        np.subtract(self._limits2, q, out=w)
        np.multiply(w, sign, out=w)  # [up; -lo]
        # braking speeds of both sides (_braking_speed's operations)
        np.maximum(w, 0.0, out=b)
        np.multiply(self._two_a, b, out=b)
        np.sqrt(b, out=b)
        np.hypot(self._a_h, b, out=b)
        np.subtract(b, self._a_h, out=b)
        np.fmax(b, 0.0, out=b)  # [brake_up; -brake_lo]
        # step bounds, raised towards qdot_prev -+ a dt inside the limits
        np.multiply(w, self.gain, out=t)
        np.divide(t, dt, out=t)  # [step_up; -step_lo]
        np.multiply(qdot_prev, sign, out=r)
        np.subtract(r, a_dt, out=r)  # [qdot_prev - a dt; -(qdot_prev + a dt)]
        np.greater_equal(w, 0.0, out=inside)  # [up >= 0; lo <= 0]
        np.maximum(t, r, out=t, where=inside)
        np.minimum(t, b, out=t)  # [upper; -lower]
        np.copyto(self.upper, t[0])
        np.negative(t[1], out=self.lower)
        return bool(np.count_nonzero(inside) == inside.size)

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
        return braking_speed(d, self.a_max, self._horizon(dt))  # dt, or the longer hold time

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Bound the step and the speed towards each limit.

        Inside the limits, the ``gain`` bound never asks to brake harder than ``a_max``
        (where it would, the braking bound alone keeps the joint inside); beyond a limit the
        box forbids moving further out, and points back inside if ``return_inside``.
        """
        with np.errstate(invalid="ignore", over="ignore"):
            inside = self._both_sides(q, qdot_prev, dt)
        # Inside its limits a joint's box holds rest (upper >= 0 >= lower): this tick's box
        # cannot be inverted, so LimitSet's cheaper empty-intersection test applies.
        self.may_invert = not inside
        if not inside:  # a joint non-finite, beyond a limit or without one
            self._beyond_or_unknown(q)

    def _beyond_or_unknown(self, q: NDArray[np.float64]) -> None:
        """The corrections of :meth:`compute_bounds` for joints beyond a limit, without a
        limit, or with an unknown position."""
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


def braking_speed(
    distance: NDArray[np.float64], a_max: NDArray[np.float64] | float, dt: float
) -> NDArray[np.float64]:
    """Largest speed ``v >= 0`` towards a limit at ``distance >= 0`` such that, after a tick
    of ``dt`` at ``v``, braking at ``a_max`` still stops before it: ``v = sqrt((a dt)^2 +
    2 a d) - a dt`` (see :meth:`PositionLimit._braking_speed`, which uses it per joint; the
    collision damper of :mod:`shellguide.geometry` uses it per pair of bodies)."""
    a_dt = a_max * dt
    v = np.hypot(a_dt, np.sqrt(2.0 * a_max * distance)) - a_dt
    return np.asarray(np.fmax(v, 0.0), dtype=np.float64)  # inf - inf (dt ~ 1e300): 0
