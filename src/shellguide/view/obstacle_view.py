"""Obstacles and closest distances in the 3-D page (issue 23 item 4; docs/view.md).

:class:`ObstacleView` draws a collision model's obstacles once (a plane as a large thin slab
whose top face is the plane, boxes, spheres, capsules, cylinders, meshes: the shapes coal
checks), and per frame, for every pair closer than the influence distance, the segment between
its two witness points (:class:`~shellguide.sim.clearance.Clearance`): grey-orange, the nearest
pair's thicker and red, with its distance in a label at its middle.
"""

from __future__ import annotations

from typing import Any

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.geometry.model import CollisionModel
from shellguide.sim.clearance import Clearance
from shellguide.view.geometry import rotation_to_wxyz

__all__ = ["NEAREST_COLOR", "SEGMENT_COLOR", "ObstacleView", "obstacle_mesh"]

Array = NDArray[np.float64]
RGB = tuple[int, int, int]

OBSTACLE_COLOR: RGB = (150, 120, 90)
SEGMENT_COLOR: RGB = (235, 160, 40)
NEAREST_COLOR: RGB = (220, 30, 30)
#: Thickness of a drawn plane (m), below its surface.
PLANE_THICKNESS = 0.01


def _bvh_mesh(shape: coal.BVHModelBase) -> tuple[Array, NDArray[np.int32]]:
    vertices = np.array([shape.vertex(i) for i in range(shape.num_vertices)], dtype=np.float64)
    tris = [shape.tri_indices(i) for i in range(shape.num_tris)]
    faces = np.array([[int(t[0]), int(t[1]), int(t[2])] for t in tris], dtype=np.int32)
    return vertices, faces


def obstacle_mesh(shape: coal.CollisionGeometry, size: float) -> tuple[Array, NDArray[np.int32]]:
    """Vertices (shape frame, m) and faces of a coal shape; a half-space ``n . x <= d`` as a
    ``size`` x ``size`` slab of :data:`PLANE_THICKNESS` whose top face is the plane, centred
    on the point of the plane nearest the origin."""
    import trimesh

    if isinstance(shape, coal.Halfspace):
        normal = np.asarray(shape.n, dtype=np.float64)
        slab = trimesh.creation.box(extents=(size, size, PLANE_THICKNESS))
        rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), normal).matrix()
        centre = (float(shape.d) - 0.5 * PLANE_THICKNESS) * normal
        vertices = np.asarray(slab.vertices, dtype=np.float64) @ rotation.T + centre
        return vertices, np.asarray(slab.faces, dtype=np.int32)
    if isinstance(shape, coal.BVHModelBase):
        return _bvh_mesh(shape)
    if isinstance(shape, coal.Capsule):
        mesh = trimesh.creation.capsule(2.0 * shape.halfLength, shape.radius)
    elif isinstance(shape, coal.Sphere):
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=shape.radius)
    elif isinstance(shape, coal.Box):
        mesh = trimesh.creation.box(extents=2.0 * np.asarray(shape.halfSide))
    elif isinstance(shape, coal.Cylinder):
        mesh = trimesh.creation.cylinder(shape.radius, 2.0 * shape.halfLength, sections=24)
    else:
        raise ValueError(f"cannot draw a {type(shape).__name__} obstacle")
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int32)


class ObstacleView:
    """A collision model's obstacles and near pairs under scene path ``prefix``.

    Parameters
    ----------
    scene
        The viser scene.
    prefix
        Scene path the nodes go under (a robot's root: they move with its offset).
    collision
        The collision model (its obstacles are drawn; its pairs are measured).
    size
        Side of a drawn plane (m).
    influence
        Pairs closer than this (m) get a segment; default the model's influence distance.
    """

    def __init__(
        self,
        scene: Any,
        prefix: str,
        collision: CollisionModel,
        size: float,
        influence: float | None = None,
    ) -> None:
        self.clearance = Clearance(collision)
        self.influence = collision.spec.influence_distance if influence is None else influence
        self.obstacles: list[Any] = []
        for g, obj in enumerate(collision.geometry.geometryObjects):
            if collision.link_of[g] is not None:
                continue
            vertices, faces = obstacle_mesh(obj.geometry, size)
            placement = obj.placement
            self.obstacles.append(
                scene.add_mesh_simple(
                    f"{prefix}/obstacles/{g}_{obj.name}",
                    vertices.astype(np.float32),
                    faces.astype(np.uint32),
                    color=OBSTACLE_COLOR,
                    opacity=0.8,
                    position=tuple(float(x) for x in placement.translation),
                    wxyz=rotation_to_wxyz(placement.rotation),
                )
            )
        empty = np.zeros((1, 2, 3), dtype=np.float32)
        self.segments = scene.add_line_segments(
            f"{prefix}/distances/near", empty, SEGMENT_COLOR, thickness=0.004, visible=False
        )
        self.nearest = scene.add_line_segments(
            f"{prefix}/distances/nearest", empty, NEAREST_COLOR, thickness=0.008, visible=False
        )
        self.label = scene.add_label(f"{prefix}/distances/label", "", visible=False)
        self.near: list[int] = []

    def set_pose(self, q: Array) -> float:
        """Measure at ``q`` and redraw the near pairs' segments; the smallest distance."""
        clearance = self.clearance
        smallest = clearance.update(q)
        near = clearance.within(self.influence)
        self.near = near.tolist()
        if not self.near:
            self.segments.visible = self.nearest.visible = self.label.visible = False
            return smallest
        points = np.stack([clearance.point_a[near], clearance.point_b[near]], axis=1)
        self.segments.points = points.astype(np.float32)
        self.segments.colors = np.broadcast_to(
            np.asarray(SEGMENT_COLOR, dtype=np.uint8), points.shape
        ).copy()
        self.nearest.points = points[:1].astype(np.float32)
        self.nearest.colors = np.broadcast_to(
            np.asarray(NEAREST_COLOR, dtype=np.uint8), points[:1].shape
        ).copy()
        k = int(near[0])
        name_a, name_b = clearance.names[k]
        self.label.text = f"{name_a}-{name_b}: {100.0 * clearance.distance[k]:.1f} cm"
        self.label.position = tuple(float(x) for x in points[0].mean(axis=0))
        self.segments.visible = self.nearest.visible = self.label.visible = True
        return smallest
