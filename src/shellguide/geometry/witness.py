"""Witness points of a pair: coal's closest points, and the end caps of its capsules.

A capsule's closest point to a convex body can jump from one end to the other (a link
turning parallel to a table): the distance's rate then jumps too, and the end that arrives had
no damper of its own. So each capsule in an active pair also gives one witness per end cap:
the distance from the end's sphere (the capsule's radius) to the other body, by coal. For a
plane the pair's distance is exactly the smaller of the two ends'.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

__all__ = ["CapsuleEnds", "Witnesses", "sweep_radius"]


@dataclass(eq=False)
class Witnesses:
    """Fixed-size arrays of this tick's witnesses (the first ``count`` are set).

    ``point_1`` sits on the body of joint ``joint_1`` and ``point_2`` on ``joint_2``
    (0: an obstacle); ``normal`` is the unit vector from ``point_2`` to ``point_1``, so that
    ``d_dot = n^T (v_1 - v_2)``; ``pair`` is the pair's index.
    """

    distance: NDArray[np.float64]
    point_1: NDArray[np.float64]
    point_2: NDArray[np.float64]
    normal: NDArray[np.float64]
    joint_1: NDArray[np.intp]
    joint_2: NDArray[np.intp]
    pair: NDArray[np.intp]
    radius_1: NDArray[np.float64]
    radius_2: NDArray[np.float64]
    count: int = 0

    @classmethod
    def empty(cls, size: int) -> Witnesses:
        """Arrays for ``size`` witnesses."""
        return cls(
            np.zeros(size),
            np.zeros((size, 3)),
            np.zeros((size, 3)),
            np.zeros((size, 3)),
            np.zeros(size, dtype=np.intp),
            np.zeros(size, dtype=np.intp),
            np.zeros(size, dtype=np.intp),
            np.zeros(size),
            np.zeros(size),
        )

    def add(
        self,
        pair: int,
        result: coal.DistanceResult,
        joints: tuple[int, int],
        radii: tuple[float, float],
        swapped: bool = False,
    ) -> None:
        """Append coal's result of ``distance(o1, o2)`` (``swapped``: ``o1`` is the pair's
        second body); ``radii``: the bodies' sweep radii (capsule, sphere; else 0), the
        distance of each witness from its body's core. Ignored when full."""
        k = self.count
        if k >= len(self.distance):
            return
        self.count = k + 1
        self.distance[k] = result.min_distance
        self.pair[k] = pair
        first, second = result.getNearestPoint1(), result.getNearestPoint2()
        # coal's normal points from o1 to o2, also when touching or penetrating
        normal = np.asarray(result.normal)
        if swapped:
            first, second, normal = second, first, -normal
        self.point_1[k] = first
        self.point_2[k] = second
        self.normal[k] = -normal
        self.joint_1[k], self.joint_2[k] = joints
        self.radius_1[k], self.radius_2[k] = radii


class CapsuleEnds:
    """The end-cap spheres of a geometry model's capsules, and their distances to a body."""

    def __init__(self, geometry: pin.GeometryModel) -> None:
        self.request = coal.DistanceRequest()
        self.ends: dict[int, tuple[coal.Sphere, NDArray[np.float64]]] = {}
        for g, obj in enumerate(geometry.geometryObjects):
            shape = obj.geometry
            if isinstance(shape, coal.Capsule):
                cap = np.array([[0.0, 0.0, shape.halfLength], [0.0, 0.0, -shape.halfLength]])
                self.ends[g] = (coal.Sphere(shape.radius), cap)
        self._identity = np.eye(3)

    def add_witnesses(
        self,
        out: Witnesses,
        pair: int,
        geometry: pin.GeometryModel,
        data: pin.GeometryData,
        geoms: tuple[int, int],
        joints: tuple[int, int],
        radii: tuple[float, float],
    ) -> None:
        """Append the end caps of the pair's capsules (both sides) against the other body."""
        for side in (0, 1):
            mine, other = geoms[side], geoms[1 - side]
            if mine not in self.ends:
                continue
            sphere, caps = self.ends[mine]
            pose = data.oMg[mine]
            other_pose = data.oMg[other]
            other_tf = coal.Transform3s(other_pose.rotation, other_pose.translation)
            shape = geometry.geometryObjects[other].geometry
            for cap in caps:
                centre = pose.act(cap)
                result = coal.DistanceResult()
                coal.distance(
                    sphere,
                    coal.Transform3s(self._identity, centre),
                    shape,
                    other_tf,
                    self.request,
                    result,
                )
                out.add(pair, result, joints, radii, swapped=side == 1)


def sweep_radius(shape: coal.CollisionGeometry) -> float:
    """A capsule's or sphere's radius (its witness points lie that far from its core), else 0."""
    if isinstance(shape, (coal.Capsule, coal.Sphere)):
        return float(shape.radius)
    return 0.0
