"""What to draw of a robot, in each joint's frame: link segments, joint axes, URDF visuals.

A DH robot (or a URDF without visuals) is drawn as a skeleton: from each joint's origin a
segment along the joint axis to the level of the next joint, then one across to it (for DH
rows that is exactly ``Tz(b)`` then ``Tx(a)``, Table 1), and a short thick cylinder on the
joint axis. A URDF with ``<visual>`` elements is drawn from them (meshes loaded with
trimesh; boxes, cylinders, spheres and capsules made from their parameters).
"""

from __future__ import annotations

import itertools
import math
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.model.kinematics import Configuration
from shellguide.model.robot import Robot

__all__ = [
    "CAMERA_FOV",
    "PACKAGE_PATH_ENV",
    "SCREEN_RIGHT",
    "JointDrawing",
    "RobotDrawing",
    "Visual",
    "bounding_sphere",
    "look_direction",
    "package_dirs",
    "pose_points",
    "resolve_mesh",
    "robot_drawing",
    "rotation_to_wxyz",
]

Array = NDArray[np.float64]


@dataclass
class Visual:
    """A mesh fixed in a joint frame: vertices (m, in the joint frame), faces, colour."""

    vertices: Array
    faces: NDArray[np.int32]
    color: tuple[int, int, int]


@dataclass
class JointDrawing:
    """What moves with one joint: segments (start, end) in its frame, its axis, visuals."""

    joint_id: int
    axis: Array
    prismatic: bool
    segments: list[tuple[Array, Array]] = field(default_factory=list)
    visuals: list[Visual] = field(default_factory=list)


@dataclass
class RobotDrawing:
    """A robot's drawing: per joint parts, a link radius, the reach (for layout and arrows).

    ``base`` holds the segments fixed to the world (base to each first joint, e.g. the
    xArm's 0.267 m column) and ``base_visuals`` the URDF's base link meshes; ``size`` is the
    robot's extent at its neutral pose (m, the diameter of the sphere around its joints),
    what gizmos and sleeves are sized by.
    """

    joints: list[JointDrawing]
    radius: float
    reach: float
    from_visuals: bool
    base: list[tuple[Array, Array]] = field(default_factory=list)
    size: float = 0.0
    base_visuals: list[Visual] = field(default_factory=list)

    @property
    def gizmo_scale(self) -> float:
        """Size of a shell's drag handles (m): 0.3 of the robot's extent or 0.12 of its reach,
        whichever is larger (at least 5 cm), so a handle is large enough to grab."""
        return max(0.3 * self.size, 0.12 * self.reach, 0.05)


def rotation_to_wxyz(R: Array) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) of a rotation matrix (viser's convention)."""
    quat = pin.Quaternion(np.asarray(R, dtype=np.float64))
    quat.normalize()
    return (float(quat.w), float(quat.x), float(quat.y), float(quat.z))


def _axis_of(joint: Any) -> tuple[Array, bool]:
    """Unit axis of a 1-DOF joint in its own frame and whether it is prismatic."""
    short = str(joint.shortname())
    prismatic = "Prismatic" in short or short.startswith("JointModelP")
    for letter, axis in (("X", (1.0, 0.0, 0.0)), ("Y", (0.0, 1.0, 0.0)), ("Z", (0.0, 0.0, 1.0))):
        if short.endswith(letter) and "Unaligned" not in short:
            return np.array(axis), prismatic
    if hasattr(joint, "axis"):
        a = np.asarray(joint.axis, dtype=np.float64).reshape(3)
        return a / max(float(np.linalg.norm(a)), 1e-12), prismatic
    return np.array([0.0, 0.0, 1.0]), prismatic


def _ends(model: pin.Model, joint_id: int) -> list[Array]:
    """Where the link of ``joint_id`` ends: each child joint's origin, or the flange frame."""
    ends = [
        np.asarray(model.jointPlacements[c].translation, dtype=np.float64)
        for c in range(1, model.njoints)
        if model.parents[c] == joint_id
    ]
    if not ends:
        for f in model.frames:
            if f.parentJoint == joint_id and f.name == "flange":
                ends.append(np.asarray(f.placement.translation, dtype=np.float64))
    return ends


def _skeleton_segments(end: Array, axis: Array) -> list[tuple[Array, Array]]:
    along = axis * float(end @ axis)
    points = [np.zeros(3), along, end]
    segments = []
    for a, b in itertools.pairwise(points):
        if float(np.linalg.norm(b - a)) > 1e-6:
            segments.append((a, b))
    return segments


def _primitive(geometry: Any) -> Any:
    import trimesh

    kind = type(geometry).__name__
    if kind == "Box":
        return trimesh.creation.box(extents=2.0 * np.asarray(geometry.halfSide))
    if kind == "Cylinder":
        return trimesh.creation.cylinder(geometry.radius, 2.0 * geometry.halfLength, sections=24)
    if kind == "Sphere":
        return trimesh.creation.icosphere(subdivisions=2, radius=geometry.radius)
    if kind == "Capsule":
        return trimesh.creation.capsule(2.0 * geometry.halfLength, geometry.radius)
    return None


#: Extra directories holding ROS packages (``--package-path``; ROS's own variable).
PACKAGE_PATH_ENV = "ROS_PACKAGE_PATH"


def package_dirs(urdf: Path) -> list[Path]:
    """Where ``package://NAME/...`` may be: ``$ROS_PACKAGE_PATH`` entries, then the URDF's
    directory and its two parents (a ``NAME/urdf/robot.urdf`` layout)."""
    extra = [Path(p) for p in os.environ.get(PACKAGE_PATH_ENV, "").split(os.pathsep) if p]
    here = urdf.resolve().parent
    return [*extra, here, here.parent, here.parent.parent]


def resolve_mesh(filename: str, urdf: Path, dirs: Sequence[Path]) -> Path | None:
    """The file a URDF mesh ``filename`` names (``package://``, ``file://``, relative to the
    URDF or absolute), or None where no such file exists."""
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://") :].partition("/")
        for d in dirs:
            for candidate in (d / package / rest, d / rest if d.name == package else None):
                if candidate is not None and candidate.is_file():
                    return candidate.resolve()
        return None
    path = Path(filename)
    path = path if path.is_absolute() else urdf.resolve().parent / path
    return path.resolve() if path.is_file() else None


def _resolved_urdf(urdf: Path) -> tuple[str, list[str]]:
    """The URDF's text with every mesh file name made absolute, and the ones not found."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(urdf)
    dirs = package_dirs(urdf)
    missing: list[str] = []
    for mesh in tree.getroot().iter("mesh"):
        name = mesh.get("filename") or ""
        found = resolve_mesh(name, urdf, dirs)
        if found is None:
            missing.append(name)
        else:
            mesh.set("filename", str(found))
    return ET.tostring(tree.getroot(), encoding="unicode"), missing


def _urdf_visuals(robot: Robot) -> dict[int, list[Visual]] | None:
    """Visuals by joint id from the robot's URDF, or None if it has none or they fail."""
    if robot.urdf is None:
        return None
    import trimesh

    urdf = Path(robot.urdf)
    try:
        text, missing = _resolved_urdf(urdf)
        if missing:
            raise FileNotFoundError(
                f"{len(missing)} mesh files not found, e.g. {missing[0]}; give the directory "
                f"holding its package with --package-path (or ${PACKAGE_PATH_ENV})"
            )
        geom = pin.buildGeomFromUrdfString(robot.model, text, pin.GeometryType.VISUAL)
    except Exception as exc:  # mesh files not found, unreadable XML...
        warnings.warn(f"{urdf}: visuals not loaded ({exc}); drawing a skeleton", stacklevel=2)
        return None
    out: dict[int, list[Visual]] = {}
    for obj in geom.geometryObjects:
        mesh: Any = None
        if obj.meshPath and Path(obj.meshPath).is_file():
            try:
                mesh = trimesh.load(obj.meshPath, force="mesh")
            except Exception as exc:
                warnings.warn(f"{obj.meshPath}: not loaded ({exc})", stacklevel=2)
            if mesh is not None:
                mesh.apply_scale(np.asarray(obj.meshScale, dtype=np.float64))
        else:
            mesh = _primitive(obj.geometry)
        if mesh is None or len(mesh.faces) == 0:
            continue
        placement = obj.placement
        vertices = np.asarray(mesh.vertices, dtype=np.float64) @ placement.rotation.T
        vertices += placement.translation
        rgba = np.asarray(obj.meshColor, dtype=np.float64)
        r, g, b = (int(255 * min(max(float(c), 0.0), 1.0)) for c in rgba[:3])
        color = (r, g, b)
        if all(c >= 250 for c in color) or not np.any(rgba[:3] >= 0):
            color = (180, 180, 190)
        out.setdefault(int(obj.parentJoint), []).append(
            Visual(vertices, np.asarray(mesh.faces, dtype=np.int32), color)
        )
    return out or None


def robot_drawing(robot: Robot, *, skeleton: bool = False) -> RobotDrawing:
    """What to draw for ``robot``: URDF visuals where it has them (unless ``skeleton``)."""
    model = robot.model
    visuals = None if skeleton else _urdf_visuals(robot)
    state = Configuration(robot, pin.neutral(model))
    origins = [np.asarray(state.joint_pose(j).translation) for j in range(model.njoints)]
    reach = 0.0
    joints: list[JointDrawing] = []
    for j in range(1, model.njoints):
        axis, prismatic = _axis_of(model.joints[j])
        jd = JointDrawing(j, axis, prismatic)
        for end in _ends(model, j):
            jd.segments += _skeleton_segments(end, axis)
            reach += float(np.linalg.norm(end))
        if visuals is not None:
            jd.visuals = visuals.get(j, [])
        joints.append(jd)
    reach = max(reach, max(float(np.linalg.norm(o)) for o in origins), 0.1)
    radius = min(max(0.025 * reach, 0.008), 0.05)
    base = [
        (np.zeros(3), np.asarray(model.jointPlacements[j].translation, dtype=np.float64))
        for j in range(1, model.njoints)
        if model.parents[j] == 0
        and float(np.linalg.norm(model.jointPlacements[j].translation)) > 1e-6
    ]
    _, half = bounding_sphere(np.asarray(origins))
    base_visuals = [] if visuals is None else visuals.get(0, [])
    size = max(2.0 * half, 0.1)
    return RobotDrawing(joints, radius, reach, visuals is not None, base, size, base_visuals)


def bounding_sphere(points: Array) -> tuple[Array, float]:
    """Centre (of the bounding box) and radius of a sphere around ``points`` (N x 3)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    return centre, float(np.max(np.linalg.norm(pts - centre, axis=1)))


def pose_points(robot: Robot, qs: Array) -> Array:
    """Every joint origin and shell point of ``robot`` at each configuration of ``qs``."""
    state = Configuration(robot)
    frames = [s.frame_id for s in robot.shells.values()]
    out = [np.zeros(3)]
    for q in np.asarray(qs, dtype=np.float64).reshape(-1, robot.nq):
        state.update_frames(q)
        out += [np.asarray(state.joint_pose(j).translation) for j in range(1, robot.model.njoints)]
        out += [np.asarray(state.frame_pose(f).translation) for f in frames]
    return np.asarray(out)


#: Vertical field of view of the page's camera (rad).
CAMERA_FOV = math.radians(50.0)


#: Azimuth of the default camera (rad) and the screen's right-hand direction it gives.
_AZIMUTH = 0.6
SCREEN_RIGHT = np.array([math.sin(_AZIMUTH), math.cos(_AZIMUTH), 0.0])


def look_direction(
    reach: float, width: float = 0.0, points: Array | None = None
) -> tuple[Array, Array]:
    """A default camera: position and look-at point framing the robot.

    With ``points`` (:func:`pose_points`: where the robot is during the replay, or at its
    initial pose) the camera looks at the centre of their bounding sphere from 3.4 of its
    radii away, so the robot fills the free part of the page; without, it frames a robot of
    this ``reach`` (sum of its link lengths) standing at the origin. ``width`` is the extent
    of the scene along :data:`SCREEN_RIGHT` (robots side by side). The view is shifted so that
    the scene sits left of centre, clear of the control panel (the right 43 % of the page).
    """
    if points is None:
        look_at = np.array([0.0, 0.0, 0.35 * reach])
        d = max(1.9 * reach, (width + reach) / 0.9)
        shift = 0.15 * d * SCREEN_RIGHT
    else:
        look_at, radius = bounding_sphere(points)
        radius = max(radius, 0.05)
        d = max(3.4 * radius, (width + 2.0 * radius) / 0.75)
        shift = 0.3 * d * SCREEN_RIGHT
    position = look_at + d * np.array([math.cos(_AZIMUTH), -math.sin(_AZIMUTH), 0.45])
    return position + shift, look_at + shift
