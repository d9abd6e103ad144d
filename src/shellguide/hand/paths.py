"""Hand paths: where a person's hand is at time ``t`` and how fast it moves.

One interface, :class:`HandPath`, for every kind of hand motion: :meth:`HandPath.sample`
maps a time to a :class:`PathSample` (position, velocity, rotation about the shell axis and
its rate). A path is expressed either

* in the **shell frame** (``frame == "shell"``): the paper's quasi-Cartesian input of eq. 30,
  ``d(t) u_d`` along a direction fixed in the shell frame (a scenario's ``inputs``, every
  kind: :class:`shellguide.hand.inputs.LinePath`); the caller moves the hand by the
  increment of ``position`` along the *current* shell axes (eqs. 32/33), so the push turns
  with the link; or
* in **world** coordinates (``frame == "world"``): ``position`` is the hand's world position
  (m), independent of the link, so the push direction is not tied to the link frame.

The module depends on NumPy and pydantic only (no simulator): the kinematic simulation and
the physics simulation (:mod:`shellguide.physics`) can both use it. New kinds of path add a
spec model to :data:`WorldPathSpec` and a class with ``sample``.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Annotated, Literal, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, model_validator

from shellguide.model.robot_file import NonNegativeNumber, PositiveNumber, Vector3, _Strict

__all__ = [
    "HandPath",
    "PathSample",
    "StraightPath",
    "StraightPathSpec",
    "WaypointPath",
    "WaypointPathSpec",
    "WorldPathSpec",
    "world_path",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PathSample:
    """The hand at one instant.

    Attributes
    ----------
    position, velocity
        m and m/s: in the shell frame, the displacement from the start (``d(t) u_d``); in the
        world frame, the hand's world position.
    angle, angular_velocity
        Rotation of the hand about the shell axis relative to its start (rad) and its rate.
    """

    position: Array
    velocity: Array
    angle: float = 0.0
    angular_velocity: float = 0.0


class HandPath(Protocol):
    """What every hand path provides."""

    @property
    def frame(self) -> Literal["shell", "world"]:
        """``"shell"`` (increments along the current shell axes) or ``"world"`` (absolute)."""
        ...

    @property
    def holds_orientation(self) -> bool:
        """Whether the hand also holds the shell's orientation (a grasp), not only its position."""
        ...

    def sample(self, t: float) -> PathSample:
        """The hand at time ``t`` (s)."""
        ...


def _unit(v: Array | list[float]) -> Array:
    a = np.asarray(v, dtype=np.float64)
    return a / float(np.linalg.norm(a))


def _profile(kind: str, tau: float) -> tuple[float, float]:
    """Progress ``s(tau)`` in [0, 1] and ``ds/dtau`` for ``tau`` in [0, 1]."""
    if kind == "linear":
        return tau, 1.0
    # quintic (minimum-jerk) time scaling: rest at both ends, continuous acceleration
    return tau**3 * (10 - 15 * tau + 6 * tau * tau), 30 * tau * tau * (1 - tau) ** 2


class WaypointPath:
    """Through world waypoints ``points[i]`` reached at times ``times[i]`` (from ``origin``).

    The hand starts at ``origin`` (its world position at ``start``), reaches each point at its
    time and then stays at the last one. ``profile="smooth"`` (minimum-jerk, at rest at every
    waypoint) or ``"linear"`` (constant velocity within a segment).
    """

    frame: Literal["shell", "world"] = "world"

    def __init__(
        self,
        origin: Array,
        points: list[Array] | Array,
        times: list[float],
        start: float = 0.0,
        profile: Literal["smooth", "linear"] = "smooth",
        holds_orientation: bool = False,
    ) -> None:
        pts = [np.asarray(origin, dtype=np.float64)]
        pts += [np.asarray(p, dtype=np.float64) for p in points]
        if len(times) != len(pts) - 1:
            raise ValueError(f"need one time per waypoint, got {len(times)} for {len(pts) - 1}")
        if any(b <= a for a, b in zip([0.0, *times[:-1]], times, strict=True)):
            raise ValueError(f"waypoint times must be positive and increasing, got {times}")
        self.points = np.array(pts)
        self.times = [start] + [start + t for t in times]
        self.profile = profile
        self.holds_orientation = holds_orientation

    def sample(self, t: float) -> PathSample:
        """Position and velocity at ``t`` (rest before the start and after the last point)."""
        if t <= self.times[0]:
            return PathSample(self.points[0].copy(), np.zeros(3))
        if t >= self.times[-1]:
            return PathSample(self.points[-1].copy(), np.zeros(3))
        i = bisect.bisect_right(self.times, t) - 1
        t0, t1 = self.times[i], self.times[i + 1]
        s, ds = _profile(self.profile, (t - t0) / (t1 - t0))
        delta = self.points[i + 1] - self.points[i]
        return PathSample(self.points[i] + s * delta, delta * (ds / (t1 - t0)))


class StraightPath(WaypointPath):
    """A straight world line from ``origin``: ``distance`` m along ``direction`` in ``duration``."""

    def __init__(
        self,
        origin: Array,
        direction: Array | list[float],
        distance: float,
        duration: float,
        start: float = 0.0,
        profile: Literal["smooth", "linear"] = "smooth",
        holds_orientation: bool = False,
    ) -> None:
        end = np.asarray(origin, dtype=np.float64) + distance * _unit(direction)
        super().__init__(origin, [end], [duration], start, profile, holds_orientation)


class StraightPathSpec(_Strict):
    """``{type: straight, direction: [x, y, z] (world), distance: m, duration: s}``."""

    type: Literal["straight"]
    direction: Vector3
    distance: PositiveNumber
    duration: PositiveNumber
    start: NonNegativeNumber = 0.0
    profile: Literal["smooth", "linear"] = "smooth"
    hold_orientation: bool = False

    @model_validator(mode="after")
    def _nonzero(self) -> StraightPathSpec:
        if math.fsum(c * c for c in self.direction) < 1e-24:
            raise ValueError("direction must be a non-zero world vector [x, y, z]")
        return self


class WaypointPathSpec(_Strict):
    """``{type: waypoints, points: [[x, y, z], ...] (world, m), times: [s, ...]}``.

    ``times[i]`` is when ``points[i]`` is reached, counted from ``start``; the hand starts at
    the shell's neutral point.
    """

    type: Literal["waypoints"]
    points: list[Vector3] = Field(min_length=1)
    times: list[PositiveNumber] = Field(min_length=1)
    start: NonNegativeNumber = 0.0
    profile: Literal["smooth", "linear"] = "smooth"
    hold_orientation: bool = False

    @model_validator(mode="after")
    def _times(self) -> WaypointPathSpec:
        if len(self.times) != len(self.points):
            raise ValueError(
                f"times needs one entry per point: {len(self.points)} points, "
                f"{len(self.times)} times"
            )
        if any(b <= a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError(f"times must be increasing, got {self.times}")
        return self


WorldPathSpec = Annotated[StraightPathSpec | WaypointPathSpec, Field(discriminator="type")]


def world_path(spec: StraightPathSpec | WaypointPathSpec, origin: Array) -> WaypointPath:
    """The path a spec describes, starting at the world point ``origin``."""
    if isinstance(spec, StraightPathSpec):
        return StraightPath(
            origin,
            spec.direction,
            spec.distance,
            spec.duration,
            spec.start,
            spec.profile,
            spec.hold_orientation,
        )
    return WaypointPath(
        origin,
        [np.asarray(p, dtype=np.float64) for p in spec.points],
        list(spec.times),
        spec.start,
        spec.profile,
        spec.hold_orientation,
    )
