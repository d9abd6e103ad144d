"""Hard joint limits as box bounds on the commanded joint velocity.

Each limit turns the state into a box ``lower <= qdot <= upper``:

* :class:`AccelerationLimit`: ``|qdot - qdot_prev| <= a_max dt`` (Table 2);
* :class:`VelocityLimit`: ``|qdot| <= v_max`` (Table 2);
* :class:`PositionLimit`: ``q + qdot dt`` stays inside ``[q_min, q_max]`` and the joint can
  still brake before the limit: ``qdot <= sqrt(2 a_max (q_max - q))`` (and symmetrically).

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
        Acceleration limits, for the braking bound ``|qdot| <= sqrt(2 a_max d)`` where ``d`` is
        the distance to the limit.
    gain
        Fraction in (0, 1] of the remaining distance that one tick may cover (as mink's
        ``ConfigurationLimit``); 1 reaches the limit in one tick.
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

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Bound the step and the speed towards each limit."""
        with np.errstate(invalid="ignore"):
            up = self.q_max - q
            lo = self.q_min - q
            brake_up = np.sqrt(2.0 * self.a_max * np.maximum(up, 0.0))
            brake_lo = -np.sqrt(2.0 * self.a_max * np.maximum(-lo, 0.0))
            np.minimum(self.gain * up / dt, brake_up, out=self.upper)
            np.maximum(self.gain * lo / dt, brake_lo, out=self.lower)
        # Joints without a limit (inf - q) give inf or nan: leave them unbounded.
        self.upper[~np.isfinite(self.q_max)] = np.inf
        self.lower[~np.isfinite(self.q_min)] = -np.inf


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
        # Preallocated work arrays: a tick allocates nothing here when no limit conflicts.
        self._new_lower = np.zeros(nv)
        self._clipped = np.zeros(nv)
        self._above = np.zeros(nv, dtype=bool)
        self._below = np.zeros(nv, dtype=bool)

    def compute(self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float) -> None:
        """Compute the combined box for this tick."""
        if self.conflicts:
            self.conflicts = {}
        lower, upper = self.lower, self.upper
        first = True
        for lim in self.limits:
            lim.compute_bounds(q, qdot_prev, dt)
            if first:
                np.copyto(lower, lim.lower)
                np.copyto(upper, lim.upper)
                first = False
                continue
            above, below = self._above, self._below
            np.greater(lim.lower, upper, out=above)
            np.less(lim.upper, lower, out=below)
            np.logical_or(above, below, out=above)
            if above.any():
                self.conflicts[lim.name] = np.flatnonzero(above)
            # Intersection; where empty, it collapses onto the nearest point of the current box.
            # clip(x, lower, upper) as min(max(x, lower), upper), into preallocated arrays.
            new_lower, clipped = self._new_lower, self._clipped
            np.maximum(lim.lower, lower, out=new_lower)
            np.minimum(new_lower, upper, out=new_lower)
            np.maximum(lim.upper, lower, out=clipped)
            np.minimum(clipped, upper, out=upper)
            np.copyto(lower, new_lower)

    def active(self, qdot: NDArray[np.float64], tol: float = 1e-9) -> list[tuple[int, str]]:
        """``(joint index, "<limit>_lower|upper")`` for every bound that ``qdot`` touches."""
        out: list[tuple[int, str]] = []
        # Python floats: a few joints, where NumPy's per-call cost dominates.
        lower, upper = self.lower.tolist(), self.upper.tolist()
        for j, x in enumerate(qdot.tolist()):
            if not (x <= lower[j] + tol or x >= upper[j] - tol):
                continue
            for lim in self.limits:
                if abs(x - float(lim.upper[j])) <= tol:
                    out.append((j, f"{lim.name}_upper"))
                elif abs(x - float(lim.lower[j])) <= tol:
                    out.append((j, f"{lim.name}_lower"))
        return out
