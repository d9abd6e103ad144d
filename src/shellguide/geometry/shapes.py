"""Collision shapes: capsules around a robot's links, obstacles from their specs (coal).

Capsules from the kinematics (docs/obstacles.md, "Capsules"): a link's body is the material
between its joint and the next one.

* DH robots (Table 1): link ``i``'s body frame is ``F_i R_z(theta_i)`` and the next frame is
  reached by ``T_z(b_i) T_x(a_i)`` (then ``R_x(alpha_i)``, a pure rotation), so the link is
  the polyline ``(0, 0, 0) -> (0, 0, b_i) -> (a_i, 0, b_i)`` in that frame: the offset along
  the joint axis, then the common normal. Each non-zero leg is one capsule; a link with
  ``a_i = b_i = 0`` gets a sphere at its joint.
* URDF links without ``<collision>``: the segment from the link origin to its next joint
  (else its next fixed frame), the segment :func:`shellguide.model.urdf.link_geometry` puts the
  default shell on (twice its point); none: a sphere at the origin.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.geometry.schema import (
    BoxObstacle,
    CapsuleObstacle,
    MeshObstacle,
    Obstacle,
    PlaneObstacle,
    SphereObstacle,
)
from shellguide.model.dh import DHParameters
from shellguide.model.urdf import link_geometry

__all__ = ["capsule_placement", "dh_link_segments", "obstacle_shape", "urdf_link_segments"]

Segment = tuple[NDArray[np.float64], NDArray[np.float64]]

#: Segments shorter than this (m) are a sphere.
MIN_SEGMENT = 1e-9


def dh_link_segments(row: DHParameters) -> list[Segment]:
    """The legs of a DH link in its body frame: ``(0,0,0)-(0,0,b)`` and ``(0,0,b)-(a,0,b)``
    (the non-zero ones; a single point when both are zero)."""
    origin = np.zeros(3)
    knee = np.array([0.0, 0.0, row.b])
    end = np.array([row.a, 0.0, row.b])
    legs = [(p, q) for p, q in ((origin, knee), (knee, end)) if np.linalg.norm(q - p) > 0.0]
    return legs or [(origin, origin)]


def urdf_link_segments(model: pin.Model, link: str) -> list[Segment]:
    """The segment from a URDF link's origin to its next joint or fixed frame (link frame)."""
    point = np.asarray(link_geometry(model, link).point, dtype=np.float64)
    return [(np.zeros(3), 2.0 * point)]


def capsule_placement(p0: NDArray[np.float64], p1: NDArray[np.float64]) -> pin.SE3:
    """Pose of a coal capsule (axis z, centred) covering the segment ``p0``-``p1``."""
    axis = np.asarray(p1, dtype=np.float64) - np.asarray(p0, dtype=np.float64)
    length = float(np.linalg.norm(axis))
    centre = (np.asarray(p0) + np.asarray(p1)) / 2.0
    if length < MIN_SEGMENT:
        return pin.SE3(np.eye(3), centre)
    rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), axis / length)
    return pin.SE3(rotation.matrix(), centre)


def capsule(p0: NDArray[np.float64], p1: NDArray[np.float64], radius: float) -> coal.ShapeBase:
    """A coal capsule of ``radius`` on the segment (a sphere when it is a point); place it
    with :func:`capsule_placement`."""
    length = float(np.linalg.norm(np.asarray(p1) - np.asarray(p0)))
    if length < MIN_SEGMENT:
        return coal.Sphere(radius)
    return coal.Capsule(radius, length)


def _rpy_pose(position: Sequence[float], rpy: Sequence[float]) -> pin.SE3:
    return pin.SE3(pin.rpy.rpyToMatrix(*map(float, rpy)), np.asarray(position, dtype=np.float64))


def _mesh(spec: MeshObstacle, base_dir: Path | None) -> coal.CollisionGeometry:
    scale = np.asarray(spec.scale, dtype=np.float64)
    if spec.file is not None:
        path = Path(spec.file)
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        if not path.is_file():
            raise ValueError(f"mesh file {str(path)!r} not found")
        return coal.MeshLoader().load(str(path), scale)
    assert spec.vertices is not None and spec.triangles is not None  # the schema checks it
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(spec.triangles), len(spec.vertices))
    vertices = np.asarray(spec.vertices, dtype=np.float64) * scale
    for tri in spec.triangles:
        model.addTriangle(*(vertices[i] for i in tri))
    model.endModel()
    return model


def obstacle_shape(
    spec: Obstacle, base_dir: Path | None = None
) -> tuple[coal.CollisionGeometry, pin.SE3]:
    """The coal geometry of an obstacle and its world pose."""
    if isinstance(spec, PlaneObstacle):
        normal = np.asarray(spec.normal, dtype=np.float64)
        norm = float(np.linalg.norm(normal))
        return coal.Halfspace(normal / norm, spec.offset / norm), pin.SE3.Identity()
    if isinstance(spec, CapsuleObstacle):
        p0, p1 = (np.asarray(p, dtype=np.float64) for p in spec.points)
        return capsule(p0, p1, spec.radius), capsule_placement(p0, p1)
    pose = _rpy_pose(spec.position, spec.rpy)
    if isinstance(spec, BoxObstacle):
        return coal.Box(*map(float, spec.size)), pose
    if isinstance(spec, SphereObstacle):
        return coal.Sphere(spec.radius), pose
    return _mesh(spec, base_dir), pose
