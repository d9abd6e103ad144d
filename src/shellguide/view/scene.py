"""viser scene nodes of a robot (links, joints, shells) and of arrows, updated per frame.

Each joint is one scene node whose world pose is set from forward kinematics; everything
fixed to that joint (link segments, URDF visuals, shell frames) is its child, so a frame
costs one pose update per joint. A shell's sleeve is a child of the shell frame, displaced
by the shell's reading (``tx, ty`` in the shell frame, ``rz`` about its axis). The shell
frame's axes are drawn (x red, y green, z blue: the shell axis), the frames ``shellguide
frames`` prints.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.model.kinematics import Configuration
from shellguide.model.robot import Robot
from shellguide.view.geometry import RobotDrawing, rotation_to_wxyz

__all__ = ["Arrow", "RobotView", "psi_color", "setup_scene", "z_to"]

Array = NDArray[np.float64]
RGB = tuple[int, int, int]

_Z = np.array([0.0, 0.0, 1.0])


def z_to(v: Array) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) turning +z onto the direction of ``v``."""
    n = float(np.linalg.norm(v))
    if n < 1e-12:
        return (1.0, 0.0, 0.0, 0.0)
    u = np.asarray(v, dtype=np.float64) / n
    if float(u @ _Z) < -1.0 + 1e-9:  # opposite: half turn about x
        return (0.0, 1.0, 0.0, 0.0)
    quat = pin.Quaternion.FromTwoVectors(_Z, u)
    return (float(quat.w), float(quat.x), float(quat.y), float(quat.z))


def psi_color(psi_deg: float) -> RGB:
    """Green at psi = 0, yellow at 45 deg, red at 90 deg and beyond; grey where undefined."""
    if not math.isfinite(psi_deg):
        return (150, 150, 150)
    s = min(max(psi_deg / 90.0, 0.0), 1.0)
    if s < 0.5:
        return (int(40 + 430 * s), 190, 40)
    return (230, int(190 - 300 * (s - 0.5)), 40)


def setup_scene(scene: Any, reach: float, *, shadows: bool = False) -> None:
    """+z up, a floor grid, and plain lights; shadows only if asked.

    The image-based environment light (viser's default) is turned off: it looks slightly
    richer, but a browser without a GPU (software WebGL) spends about 3 s preparing it before
    the first frame; a hemisphere and the default directional lights shade as well. Shadows
    are off by default for the same reason (they made the first frame of a 4-method replay
    about 1.8 times slower in software WebGL: docs/view.md).
    """
    scene.set_up_direction("+z")
    scene.configure_environment_map(None)
    scene.configure_default_lights(enabled=True, cast_shadow=shadows)
    scene.add_light_hemisphere(
        "/light_sky", sky_color=(255, 255, 255), ground_color=(120, 120, 130), intensity=2.2
    )
    scene.add_grid(
        "/grid",
        width=4 * reach,
        height=4 * reach,
        cell_size=0.1,
        section_size=0.5,
        position=(0.0, 0.0, -0.001),
    )


def _darker(color: RGB, f: float = 0.6) -> RGB:
    return (int(color[0] * f), int(color[1] * f), int(color[2] * f))


class Arrow:
    """A 3-D arrow (shaft and cone) from a point along a vector; hidden when too short."""

    def __init__(self, scene: Any, name: str, color: RGB, radius: float) -> None:
        import trimesh

        self.radius = radius
        self.head_length = 5.0 * radius
        self.root = scene.add_frame(name, show_axes=False, visible=False)
        self.shaft = scene.add_cylinder(f"{name}/shaft", radius=radius, height=1.0, color=color)
        cone = trimesh.creation.cone(radius=2.2 * radius, height=self.head_length, sections=20)
        self.head = scene.add_mesh_simple(
            f"{name}/head",
            np.asarray(cone.vertices, dtype=np.float32),
            np.asarray(cone.faces, dtype=np.uint32),
            color=color,
        )
        self._color = color

    def set(self, origin: Array, vector: Array, color: RGB | None = None) -> None:
        """Draw from ``origin`` along ``vector`` (world, m); hide if shorter than the head."""
        length = float(np.linalg.norm(vector))
        if not math.isfinite(length) or length < 1e-4:
            self.root.visible = False
            return
        head = min(self.head_length, 0.5 * length)
        shaft = max(length - head, 1e-4)
        self.root.position = tuple(float(x) for x in origin)
        self.root.wxyz = z_to(vector)
        self.shaft.height = shaft
        self.shaft.position = (0.0, 0.0, 0.5 * shaft)
        self.head.position = (0.0, 0.0, shaft)
        if color is not None and color != self._color:
            self.shaft.color = color
            self.head.color = color
            self._color = color
        self.root.visible = True

    def hide(self) -> None:
        """Hide the arrow."""
        self.root.visible = False


class RobotView:
    """One drawn instance of a robot under scene path ``prefix`` (several can coexist)."""

    def __init__(
        self,
        scene: Any,
        prefix: str,
        robot: Robot,
        drawing: RobotDrawing,
        color: RGB,
        *,
        opacity: float | None = None,
        offset: Array | None = None,
    ) -> None:
        self.robot = robot
        self.model = robot.model
        self.state = Configuration(robot)
        self.data = self.state.data  # its Pinocchio data (the pages' frame Jacobians)
        self.prefix = prefix
        r = drawing.radius
        self.root = scene.add_frame(prefix, show_axes=False)
        if offset is not None:
            self.root.position = tuple(float(x) for x in offset)
        self._draw_base(scene, drawing, opacity)
        self.joint_nodes: list[tuple[int, Any]] = []
        for jd in drawing.joints:
            path = f"{prefix}/j{jd.joint_id}"
            node = scene.add_frame(path, show_axes=False)
            self.joint_nodes.append((jd.joint_id, node))
            if jd.visuals:
                for i, v in enumerate(jd.visuals):
                    scene.add_mesh_simple(
                        f"{path}/visual{i}",
                        v.vertices.astype(np.float32),
                        v.faces.astype(np.uint32),
                        color=color if drawing.from_visuals and opacity else v.color,
                        opacity=opacity,
                    )
            else:
                for i, (a, b) in enumerate(jd.segments):
                    scene.add_cylinder(
                        f"{path}/seg{i}",
                        radius=r,
                        height=float(np.linalg.norm(b - a)),
                        color=color,
                        position=tuple(float(x) for x in 0.5 * (a + b)),
                        wxyz=z_to(b - a),
                        opacity=opacity,
                    )
                scene.add_cylinder(
                    f"{path}/axis",
                    radius=1.5 * r,
                    height=3.5 * r,
                    color=_darker(color),
                    wxyz=z_to(jd.axis),
                    opacity=opacity,
                )
        self._draw_shells(scene, drawing, opacity)

    def _draw_base(self, scene: Any, drawing: RobotDrawing, opacity: float | None) -> None:
        """The parts fixed to the world: a plinth, the base link's meshes, the segment to
        joint 1."""
        r, prefix = drawing.radius, self.prefix
        scene.add_cylinder(
            f"{prefix}/base",
            radius=3.0 * r,
            height=r,
            color=(90, 90, 100),
            position=(0.0, 0.0, -0.5 * r),
            opacity=opacity,
        )
        for i, (a, b) in enumerate(drawing.base):  # base to joint 1: fixed to the world
            scene.add_cylinder(
                f"{prefix}/base_seg{i}",
                radius=r,
                height=float(np.linalg.norm(b - a)),
                color=(90, 90, 100),
                position=tuple(float(x) for x in 0.5 * (a + b)),
                wxyz=z_to(b - a),
                opacity=opacity,
            )
        for i, v in enumerate(drawing.base_visuals):
            scene.add_mesh_simple(
                f"{prefix}/base_visual{i}",
                v.vertices.astype(np.float32),
                v.faces.astype(np.uint32),
                color=v.color,
                opacity=opacity,
            )

    def _draw_shells(self, scene: Any, drawing: RobotDrawing, opacity: float | None) -> None:
        """Each shell's frame (its axes drawn) and its sleeve, children of the link's joint."""
        r, prefix = drawing.radius, self.prefix
        self.sleeves: dict[str, Any] = {}
        self.shell_nodes: dict[str, Any] = {}
        sleeve_len = max(0.12 * min(drawing.reach, 1.5 * drawing.size), 4.0 * r)
        for name, shell in self.robot.shells.items():
            frame = self.model.frames[shell.frame_id]
            path = f"{prefix}/j{int(frame.parentJoint)}/shell_{name}"
            p = frame.placement
            self.shell_nodes[name] = scene.add_frame(  # its axes: x red, y green, z blue
                path,
                show_axes=True,
                axes_length=0.8 * sleeve_len,
                axes_radius=0.4 * r,
                position=tuple(float(x) for x in p.translation),
                wxyz=rotation_to_wxyz(p.rotation),
            )
            sleeve = scene.add_frame(f"{path}/sleeve", show_axes=False)
            scene.add_cylinder(
                f"{path}/sleeve/body",
                radius=2.3 * r,
                height=sleeve_len,
                color=(70, 130, 230),
                opacity=0.55 if opacity is None else min(opacity, 0.55),
            )
            self.sleeves[name] = sleeve

    def set_pose(self, q: Array, readings: Mapping[str, Array] | None = None) -> None:
        """Move the drawing to configuration ``q``; displace sleeves by their readings."""
        self.state.update_frames(np.asarray(q, dtype=np.float64))
        for j, node in self.joint_nodes:
            M = self.state.joint_pose(j)
            node.position = tuple(float(x) for x in M.translation)
            node.wxyz = rotation_to_wxyz(M.rotation)
        for name, sleeve in self.sleeves.items():
            reading = None if readings is None else readings.get(name)
            if reading is None:
                sleeve.position = (0.0, 0.0, 0.0)
                sleeve.wxyz = (1.0, 0.0, 0.0, 0.0)
                continue
            tx = ty = rz = 0.0
            for dof, value in zip(self.robot.shells[name].dofs, reading, strict=True):
                if dof == "tx":
                    tx = float(value)
                elif dof == "ty":
                    ty = float(value)
                elif dof == "rz":
                    rz = float(value)
            sleeve.position = (tx, ty, 0.0)
            sleeve.wxyz = (math.cos(rz / 2.0), 0.0, 0.0, math.sin(rz / 2.0))

    def shell_pose(self, name: str) -> pin.SE3:
        """World pose of a shell's neutral frame at the last :meth:`set_pose` (no offset)."""
        shell = self.robot.shells[name]
        return self.state.frame_pose(shell.frame_id)

    def set_visible(self, visible: bool) -> None:
        """Show or hide this robot."""
        self.root.visible = visible
