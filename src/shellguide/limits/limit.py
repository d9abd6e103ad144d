"""The limit protocol and the constant-shape boxes: velocity and acceleration (Table 2)."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import NDArray

__all__ = ["AccelerationLimit", "Limit", "VelocityLimit", "check_positive", "frozen"]


def frozen(values: object) -> NDArray[np.float64]:
    """A read-only float64 copy of ``values`` (a limit's parameters: the constants a limit
    caches from them would go stale if they were changed in place)."""
    out = np.array(values, dtype=np.float64)
    out.flags.writeable = False
    return out


class Limit(ABC):
    """A hard limit expressed as a box on the joint velocity command."""

    #: Short name used in diagnostics (``"velocity"``, ``"acceleration"``, ``"position"``).
    name: str
    #: Whether ``lower > upper`` can happen for this limit (a position limit's box is inverted
    #: for a joint beyond it). :class:`LimitSet` uses it to skip an exact test: the
    #: intersection with a box that cannot be inverted is empty only where it collapses to a
    #: point. Leave it ``True`` unless ``lower <= upper`` always holds (a limit may also set
    #: it per tick in ``compute_bounds``, as :class:`PositionLimit` does when every joint is
    #: inside its limits).
    may_invert: bool = True
    #: Whether :class:`LimitSet` may take this limit's bounds as they come. ``False`` (the
    #: default, so for every user limit): a ``compute_bounds`` that raises, or bounds that are
    #: NaN, make that limit no constraint this tick, reported in ``LimitSet.failed``
    #: (``limit_failed:<name>``): its box could not be trusted, the others still hold.
    trusted: bool = False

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
    trusted = True
    may_invert = False

    def __init__(self, v_max: NDArray[np.float64]) -> None:
        super().__init__(len(v_max))
        self.v_max = frozen(v_max)
        check_positive("v_max", self.v_max)
        np.negative(self.v_max, out=self.lower)
        self.upper[:] = self.v_max

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """The box is constant."""


class AccelerationLimit(Limit):
    """``qdot_prev - a_max dt <= qdot <= qdot_prev + a_max dt``."""

    name = "acceleration"
    trusted = True
    may_invert = False

    def __init__(self, a_max: NDArray[np.float64]) -> None:
        super().__init__(len(a_max))
        self.a_max = frozen(a_max)
        check_positive("a_max", self.a_max)
        self._signed_step = np.zeros((2, len(a_max)))  # [-a_max dt; a_max dt]
        self._dt: float | None = None
        self._for = self.a_max

    def compute_bounds(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> None:
        """Centre the box on the previous command."""
        if dt != self._dt or self._for is not self.a_max:  # (a_max reassigned: recompute)
            np.multiply(self.a_max, dt, out=self._signed_step[1])
            np.negative(self._signed_step[1], out=self._signed_step[0])
            self._dt, self._for = dt, self.a_max
        # qdot_prev + (-a dt) is exactly qdot_prev - a dt in IEEE arithmetic.
        np.add(qdot_prev, self._signed_step, out=self.bounds)


def check_positive(name: str, values: NDArray[np.float64]) -> None:
    """ValueError naming the joints whose limit is not a finite positive number."""
    bad = [j for j, v in enumerate(values.tolist()) if not (math.isfinite(v) and v > 0)]
    if bad:
        raise ValueError(
            f"{name} must be finite and > 0 for every joint; joints {bad} have "
            f"{[float(values[j]) for j in bad]}"
        )
