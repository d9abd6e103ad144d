"""Export a robot to MJCF (MuJoCo's XML), so that MuJoCo-based tools such as mink see the same
kinematics as shellguide's Pinocchio model.

The exporter walks the Pinocchio model of :class:`shellguide.model.robot.Robot` (built from DH rows
or a URDF): one nested ``<body>`` per joint placed at the joint's placement in its parent, the
joint's axis, its position limits, the link inertia, and a ``<site>`` for every link body frame,
every shell frame (``<shell>_shell``) and the ``flange`` frame, at the same placement as the
Pinocchio frame. Frame names are kept, so ``site`` poses and Jacobians in MuJoCo are those of
the Pinocchio frames of the same name (tests/model/test_export.py checks this).

It depends on nothing but NumPy and Pinocchio: MuJoCo is needed only to load the result.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.core.errors import ConfigError
from shellguide.model.robot import Robot

__all__ = ["robot_to_mjcf", "write_mjcf"]

#: Mass and inertia given to a body whose Pinocchio inertia is (numerically) zero: MuJoCo
#: rejects moving bodies without mass.
_MIN_MASS = 1e-3
_MIN_INERTIA = 1e-6

#: Entries of MJCF's ``fullinertia`` (ixx iyy izz ixy ixz iyz).
_FULLINERTIA_ORDER = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _fmt(values: NDArray[np.float64] | tuple[float, ...] | list[float]) -> str:
    return " ".join(repr(float(v)) for v in np.asarray(values, dtype=np.float64).ravel())


def _pose_attributes(placement: pin.SE3) -> dict[str, str]:
    """MJCF ``pos`` and ``quat`` (w x y z) of an SE3 placement."""
    quat = pin.Quaternion(placement.rotation)
    quat.normalize()
    return {
        "pos": _fmt(placement.translation),
        "quat": _fmt([quat.w, quat.x, quat.y, quat.z]),
    }


def _joint_kind_and_axis(joint: pin.JointModel) -> tuple[str, tuple[float, ...]]:
    """MJCF joint type (``hinge``/``slide``) and axis of a 1-DOF Pinocchio joint."""
    short = joint.shortname()
    for prefix, kind in (("JointModelR", "hinge"), ("JointModelP", "slide")):
        if short in (f"{prefix}X", f"{prefix}Y", f"{prefix}Z"):
            return kind, _AXES[short[-1]]
    if short in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        kind = "hinge" if short.startswith("JointModelR") else "slide"
        return kind, tuple(float(a) for a in np.asarray(joint.extract().axis))
    raise ValueError(
        f"joint {short!r} cannot be exported to MJCF: only 1-DOF revolute and prismatic joints "
        "(Pinocchio RX/RY/RZ, PX/PY/PZ, RevoluteUnaligned, PrismaticUnaligned) are supported"
    )


def _inertial(parent: ET.Element, inertia: pin.Inertia) -> None:
    mass = float(inertia.mass)
    com = np.asarray(inertia.lever, dtype=np.float64)
    rot_inertia = np.asarray(inertia.inertia, dtype=np.float64)
    if mass < _MIN_MASS:
        mass, com, rot_inertia = _MIN_MASS, np.zeros(3), np.eye(3) * _MIN_INERTIA
    # A rod's inertia can be singular about its own axis: MuJoCo wants it positive definite.
    rot_inertia = rot_inertia + np.eye(3) * _MIN_INERTIA
    ET.SubElement(
        parent,
        "inertial",
        pos=_fmt(com),
        mass=repr(mass),
        fullinertia=_fmt([rot_inertia[i, j] for i, j in _FULLINERTIA_ORDER]),
    )


def robot_to_mjcf(robot: Robot) -> str:
    """MJCF text of ``robot``'s kinematic chain with a site per link, shell and flange frame.

    Joints keep their names and velocity order; position limits become joint ranges
    (``limited="true"``) where configured. Velocity and acceleration limits have no MJCF field
    and are left to the caller (mink's ``VelocityLimit`` takes them from
    ``robot.velocity_limit``).

    Raises
    ------
    ConfigError
        If the robot has mimic joints (MJCF export does not model them).
    ValueError
        If the model has a joint that is not a 1-DOF revolute or prismatic joint.
    """
    if robot.mimics:
        m = robot.mimics[0]
        raise ConfigError(
            robot.source,
            [
                (
                    ["urdf"],
                    f"joint {m.name!r} mimics joint {m.driver!r}: the physics simulation does "
                    "not model mimic joints; run it kinematic (simulation: kinematic), or lock "
                    f"both with locked_joints {{{m.name}: value, {m.driver}: value}}",
                )
            ],
        )
    model = robot.model
    root = ET.Element("mujoco", model=robot.name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", gravity="0 0 0")
    world = ET.SubElement(root, "worldbody")
    bodies: dict[int, ET.Element] = {0: world}
    lower, upper = robot.position_lower, robot.position_upper
    for j in range(1, model.njoints):
        parent = bodies[int(model.parents[j])]
        body_attrs = {"name": f"{model.names[j]}_body"}
        body_attrs.update(_pose_attributes(model.jointPlacements[j]))
        body = ET.SubElement(parent, "body", body_attrs)
        kind, axis = _joint_kind_and_axis(model.joints[j])
        attrs: dict[str, str] = {"name": str(model.names[j]), "type": kind, "axis": _fmt(axis)}
        v = int(model.joints[j].idx_v)
        limited = lower is not None and upper is not None
        if limited and np.isfinite(lower[v]) and np.isfinite(upper[v]):  # type: ignore[index]
            attrs["range"] = _fmt([lower[v], upper[v]])  # type: ignore[index]
        ET.SubElement(body, "joint", attrs)
        _inertial(body, model.inertias[j])
        bodies[j] = body
    for frame in model.frames:
        if frame.type not in (pin.FrameType.BODY, pin.FrameType.OP_FRAME):
            continue
        parent_joint = int(frame.parentJoint)
        if frame.name == "universe":
            continue
        attrs = {"name": str(frame.name), "size": "0.01", **_pose_attributes(frame.placement)}
        ET.SubElement(bodies[parent_joint], "site", attrs)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def write_mjcf(robot: Robot, path: str | Path) -> Path:
    """Write :func:`robot_to_mjcf` to ``path`` and return the path."""
    out = Path(path)
    out.write_text(robot_to_mjcf(robot) + "\n", encoding="utf-8")
    return out
