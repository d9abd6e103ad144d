"""Hard joint limits as box bounds on the commanded joint velocity.

Each limit turns the state into a box ``lower <= qdot <= upper``:

* :class:`AccelerationLimit`: ``|qdot - qdot_prev| <= a_max dt`` (Table 2);
* :class:`VelocityLimit`: ``|qdot| <= v_max`` (Table 2);
* :class:`PositionLimit`: ``q + qdot dt`` stays inside ``[q_min, q_max]`` and the joint can
  still brake before the limit: ``qdot <= sqrt(2 a_max (q_max - q))`` in continuous time, its
  exact sampled-time form in :class:`PositionLimit` (and symmetrically).

:class:`LimitSet` intersects them **in priority order** (acceleration, then velocity, then
position). The acceleration box always contains a command the drive can execute; where a later
box does not meet the current one (a previous command faster than today's velocity limit, a
joint already beyond a position limit), the command goes to the nearest point of the current
box, i.e. it decelerates as fast as the acceleration limit allows, and the joint is flagged.
"""

from __future__ import annotations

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

    def __init__(self, nv: int) -> None:
        self.lower = np.zeros(nv)
        self.upper = np.zeros(nv)

    @abstractmethod
    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Fill ``self.lower`` and ``self.upper`` for this tick."""


class VelocityLimit(Limit):
    """``-v_max <= qdot <= v_max``."""

    name = "velocity"

    def __init__(self, v_max: NDArray[np.float64]) -> None:
        super().__init__(len(v_max))
        self.v_max = np.asarray(v_max, dtype=np.float64)
        if not np.all(self.v_max > 0) or not np.all(np.isfinite(self.v_max)):
            raise ValueError("v_max must be finite and positive for every joint")
        np.negative(self.v_max, out=self.lower)
        self.upper[:] = self.v_max

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """The box is constant."""


class AccelerationLimit(Limit):
    """``qdot_prev - a_max dt <= qdot <= qdot_prev + a_max dt``."""

    name = "acceleration"

    def __init__(self, a_max: NDArray[np.float64]) -> None:
        super().__init__(len(a_max))
        self.a_max = np.asarray(a_max, dtype=np.float64)
        if not np.all(self.a_max > 0) or not np.all(np.isfinite(self.a_max)):
            raise ValueError("a_max must be finite and positive for every joint")
        self._step = np.zeros(len(a_max))

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Centre the box on the previous command."""
        np.multiply(self.a_max, dt, out=self._step)
        np.subtract(qdot_prev, self._step, out=self.lower)
        np.add(qdot_prev, self._step, out=self.upper)


class PositionLimit(Limit):
    """Keep ``q + qdot dt`` within ``[q_min, q_max]`` with room to brake.

    Parameters
    ----------
    q_min, q_max
        Bounds (``-inf``/``inf`` where a joint has none).
    a_max
        Acceleration limits, for the braking bound (``|qdot| <= sqrt(2 a_max d)`` in continuous
        time, where ``d`` is the distance to the limit; see :meth:`_braking_speed`).
    gain
        Fraction in (0, 1] of the remaining distance that one tick may cover (as mink's
        ``ConfigurationLimit``); 1 reaches the limit in one tick. Where keeping to it would
        need braking harder than ``a_max``, the joint brakes at ``a_max`` instead (the braking
        bound guarantees it still stops inside).
    """

    name = "position"

    def __init__(
        self,
        q_min: NDArray[np.float64],
        q_max: NDArray[np.float64],
        a_max: NDArray[np.float64],
        gain: float = 0.5,
    ) -> None:
        super().__init__(len(q_min))
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"gain must be in (0, 1], got {gain}")
        self.q_min = np.asarray(q_min, dtype=np.float64)
        self.q_max = np.asarray(q_max, dtype=np.float64)
        self.a_max = np.asarray(a_max, dtype=np.float64)
        self.gain = gain

    def _braking_speed(self, d: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
        """Largest speed ``v >= 0`` from which braking at ``a_max`` per tick stops within ``d``.

        Sampled at ``dt``, the speeds ``v, v - a dt, ...`` cover at most
        ``v^2 / (2a) + v dt / 2 + a dt^2 / 8`` (this tick included), which is at least
        ``v dt``; that is ``d`` for ``v = sqrt(2 a d) - a dt / 2``. The continuous
        ``sqrt(2 a d)`` is too fast by about ``a dt / 2`` and lets a joint overshoot.
        Braking from this speed at ``a_max`` keeps satisfying the bound tick after tick.
        """
        return np.asarray(
            np.maximum(np.sqrt(2.0 * self.a_max * d) - 0.5 * self.a_max * dt, 0.0),
            dtype=np.float64,
        )

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Bound the step and the speed towards each limit.

        Inside the limits, the ``gain`` bound never asks to brake harder than ``a_max``
        (where it would, the braking bound alone keeps the joint inside); beyond a limit the
        box points back inside.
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
        # towards the opposite limit (a range shorter than a_max dt^2 / 8): the step back
        # wins, it cannot reach the opposite limit this tick. The box is never inverted.
        np.minimum(self.lower, self.upper, out=self.lower, where=q > self.q_max)
        np.maximum(self.upper, self.lower, out=self.upper, where=q < self.q_min)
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
        self.lower = np.zeros(nv)
        self.upper = np.zeros(nv)
        self.conflicts: dict[str, NDArray[np.intp]] = {}

    def compute(self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float) -> None:
        """Compute the combined box for this tick."""
        self.conflicts = {}
        first = True
        for lim in self.limits:
            lim.compute_bounds(q, qdot_prev, dt)
            if first:
                self.lower[:] = lim.lower
                self.upper[:] = lim.upper
                first = False
                continue
            # A gap of a few ulps is rounding (e.g. braking exactly at the braking bound),
            # not a conflict worth flagging; the clip below still closes it.
            empty = (lim.lower > self.upper + CONFLICT_TOLERANCE) | (
                lim.upper < self.lower - CONFLICT_TOLERANCE
            )
            if empty.any():
                self.conflicts[lim.name] = np.flatnonzero(empty)
            # Intersection; where empty, it collapses onto the nearest point of the current box.
            new_lo = np.clip(lim.lower, self.lower, self.upper)
            np.clip(lim.upper, self.lower, self.upper, out=self.upper)
            self.lower[:] = new_lo

    def active(self, qdot: NDArray[np.float64], tol: float = 1e-9) -> list[tuple[int, str]]:
        """``(joint index, "<limit>_lower|upper")`` for every bound that ``qdot`` touches."""
        out: list[tuple[int, str]] = []
        near = (qdot <= self.lower + tol) | (qdot >= self.upper - tol)
        if not near.any():
            return out
        for j in np.flatnonzero(near):
            for lim in self.limits:
                if abs(qdot[j] - lim.upper[j]) <= tol:
                    out.append((int(j), f"{lim.name}_upper"))
                elif abs(qdot[j] - lim.lower[j]) <= tol:
                    out.append((int(j), f"{lim.name}_lower"))
        return out
