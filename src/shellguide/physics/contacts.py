"""MuJoCo contacts with the controller's collision geometry (issue 23, item 4; docs/physics.md).

:func:`add_collision_geoms` puts every shape of a :class:`~shellguide.geometry.CollisionModel`
into the MJCF: the robot's link shapes (DH or URDF capsules, the URDF's ``<collision>``
elements) on the link's joint body at the same placement, the obstacles as static world
geoms, and one explicit ``<contact><pair>`` per pair the model checks (robot-obstacle and the
self pairs). Every one of these geoms has ``contype = conaffinity = 0``: MuJoCo collides
exactly the listed pairs, and the sleeves, hands, floor and visual capsules (also 0/0) touch
nothing, as before.

The shapes are the same numbers as coal's: a capsule (radius, half length along z), sphere,
box (half sides), cylinder and a half-space ``n . x <= d`` (a MuJoCo plane at ``d n`` with its
z along ``n``); a mesh (a coal BVH) becomes a MuJoCo mesh of the same vertices, which MuJoCo
collides as its **convex hull** (coal uses the triangles), so distances to a non-convex mesh
differ where the hull does.

:class:`ContactCounter` counts, per MuJoCo step, the contacts between the robot and an
obstacle and between two robot links.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable

import coal
import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.geometry.model import CollisionModel

__all__ = ["COLLISION_GROUP", "ContactCounter", "add_collision_geoms", "geom_name"]

#: MuJoCo geom group of the collision shapes (hidden in the default rendering).
COLLISION_GROUP = "3"
_OBSTACLE_RGBA = "0.55 0.45 0.35 1"
_LINK_RGBA = "0.3 0.6 0.9 0.3"


def _f(values: Iterable[float]) -> str:
    return " ".join(repr(float(v)) for v in values)


def geom_name(collision: CollisionModel, index: int) -> str:
    """The MJCF name of the model's geometry object ``index``."""
    obj = collision.geometry.geometryObjects[index]
    kind = "link" if collision.link_of[index] is not None else "obstacle"
    return f"collision_{kind}_{index}_{obj.name}"


def _pose(placement: pin.SE3) -> dict[str, str]:
    quat = pin.Quaternion(placement.rotation)
    quat.normalize()
    return {"pos": _f(placement.translation), "quat": _f([quat.w, quat.x, quat.y, quat.z])}


def _mesh_asset(asset: ET.Element, name: str, shape: coal.BVHModelBase) -> None:
    vertices = np.array([shape.vertex(i) for i in range(shape.num_vertices)], dtype=np.float64)
    faces = [shape.tri_indices(i) for i in range(shape.num_tris)]
    indices = [int(t[k]) for t in faces for k in range(3)]
    ET.SubElement(
        asset, "mesh", name=name, vertex=_f(vertices.ravel()), face=" ".join(map(str, indices))
    )


def _shape_attributes(
    shape: coal.CollisionGeometry, placement: pin.SE3, name: str, asset: ET.Element
) -> dict[str, str]:
    """MJCF geom attributes of a coal shape placed at ``placement`` (module docstring)."""
    if isinstance(shape, coal.Halfspace):
        normal = np.asarray(shape.n, dtype=np.float64)
        rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), normal).matrix()
        world = placement * pin.SE3(rotation, float(shape.d) * normal)
        return {"type": "plane", "size": "0 0 1", **_pose(world)}
    attrs = _pose(placement)
    if isinstance(shape, coal.Capsule):
        attrs.update(type="capsule", size=_f([shape.radius, shape.halfLength]))
    elif isinstance(shape, coal.Sphere):
        attrs.update(type="sphere", size=_f([shape.radius]))
    elif isinstance(shape, coal.Box):
        attrs.update(type="box", size=_f(shape.halfSide))
    elif isinstance(shape, coal.Cylinder):
        attrs.update(type="cylinder", size=_f([shape.radius, shape.halfLength]))
    elif isinstance(shape, coal.BVHModelBase):
        _mesh_asset(asset, name, shape)
        attrs.update(type="mesh", mesh=name)
    else:
        raise ValueError(
            f"collision shape {name!r}: {type(shape).__name__} has no MuJoCo geom; use a "
            "capsule, sphere, box, cylinder, plane or mesh"
        )
    return attrs


def add_collision_geoms(root: ET.Element, collision: CollisionModel) -> None:
    """Add the model's shapes and pairs to the MJCF ``root`` (module docstring).

    The robot's bodies are the export's ``<joint name>_body`` (their frame is the joint's,
    :func:`shellguide.model.export.robot_to_mjcf`), the frame Pinocchio places geometry in.
    """
    world = root.find("worldbody")
    assert world is not None
    bodies = {b.get("name"): b for b in world.iter("body")}
    asset = root.find("asset")
    if asset is None:
        asset = ET.SubElement(root, "asset")
    names = collision.robot.model.names
    for index, obj in enumerate(collision.geometry.geometryObjects):
        name = geom_name(collision, index)
        link = collision.link_of[index] is not None
        parent = bodies[f"{names[int(obj.parentJoint)]}_body"] if link else world
        attrs = _shape_attributes(obj.geometry, obj.placement, name, asset)
        attrs.update(
            name=name,
            contype="0",
            conaffinity="0",
            group=COLLISION_GROUP,
            rgba=_LINK_RGBA if link else _OBSTACLE_RGBA,
        )
        ET.SubElement(parent, "geom", attrs)
    contact = ET.SubElement(root, "contact")
    for pair in collision.pairs:
        ET.SubElement(
            contact,
            "pair",
            geom1=geom_name(collision, pair.geom_a),
            geom2=geom_name(collision, pair.geom_b),
        )
    if len(asset) == 0:
        root.remove(asset)


class ContactCounter:
    """Counts a step's MuJoCo contacts between the robot and obstacles, and among its links.

    Parameters
    ----------
    model
        The compiled model (built with :func:`add_collision_geoms`).
    collision
        The collision model it was built from.
    """

    def __init__(self, model: mujoco.MjModel, collision: CollisionModel) -> None:
        self.geom = np.array(
            [model.geom(geom_name(collision, i)).id for i in range(len(collision.link_of))],
            dtype=np.intp,
        )
        #: per MuJoCo geom pair: 1 robot-obstacle, 2 robot-robot, 0 neither
        self.kind: NDArray[np.int8] = np.zeros((model.ngeom, model.ngeom), dtype=np.int8)
        for pair in collision.pairs:
            a, b = self.geom[pair.geom_a], self.geom[pair.geom_b]
            value = 1 if pair.kind == "world" else 2
            self.kind[a, b] = self.kind[b, a] = value

    def count(self, data: mujoco.MjData) -> tuple[int, int]:
        """Contacts now (``dist <= 0``): robot-obstacle, robot-robot."""
        n = int(data.ncon)
        if n == 0:
            return 0, 0
        contacts = data.contact
        touching = contacts.dist[:n] <= 0.0
        kinds = self.kind[contacts.geom1[:n], contacts.geom2[:n]][touching]
        return int(np.count_nonzero(kinds == 1)), int(np.count_nonzero(kinds == 2))
