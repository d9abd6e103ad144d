"""The position limit: ``q + qdot dt`` within ``[q_min, q_max]`` with room to brake."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from shellguide import fastpath
from shellguide.limits.base import Limit

__all__ = ["PositionLimit"]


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
