"""The MuJoCo model: the robot's exported MJCF plus the shells' mechanisms, servos and hands.

Built from the same robot (file) as the controller, through
:func:`shellguide.model.export.robot_to_mjcf`
(whose site and Jacobian agreement with Pinocchio is tested), then extended:

* per shell, a *sleeve* body at the shell frame (``<shell>_shell`` site) carrying one passive
  joint per sensed DOF: slide joints along the shell frame's x and y (``tx``, ``ty``) and a
  hinge about its z, the link axis (``rz``); each with the robot file's spring
  (``stiffness_translation`` N/m, ``stiffness_rotation`` N m/rad), damper and a mechanical
  stop at the shell's range (``range_translation`` per slide, ``range_rotation``); the sleeve's
  mass is the robot file's ``mass`` (a thin tube of radius :data:`SLEEVE_RADIUS` and length
  :data:`SLEEVE_LENGTH`);
* per joint, a velocity servo ``tau = kv (u - qdot)`` saturated at ``force_limit``, the
  rotor's ``armature`` and joint damping (the ``physics.servo`` block);
* per driven shell, a mocap body ``hand_<shell>`` (the person's hand; the spring-damper that
  couples it to the sleeve is :mod:`shellguide.physics.hand`);
* visual-only capsules along the links, a floor and a light, for rendering;
* with a collision model (the controller's geometry): its link shapes and obstacles, and
  contacts on for exactly its pairs (:mod:`shellguide.physics.contacts`); without one,
  contacts stay off.

Gravity is off, as in the export: the robot is taken as gravity-compensated and each shell's
encoders as zeroed at the sleeve's rest position (docs/physics.md).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from shellguide.geometry.model import CollisionModel
from shellguide.model.export import robot_to_mjcf
from shellguide.model.robot import Robot
from shellguide.model.shells import Shell
from shellguide.physics.contacts import add_collision_geoms
from shellguide.scenarios.physics_spec import PhysicsSpec

__all__ = ["SLEEVE_LENGTH", "SLEEVE_RADIUS", "PhysicsModel", "ShellMechanism", "build_model"]

#: Sleeve geometry (m): a hand-sized tube around the link, for its inertia and its picture.
SLEEVE_RADIUS = 0.05
SLEEVE_LENGTH = 0.12
_LINK_RADIUS = 0.03
_AXES = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}


@dataclass(frozen=True)
class ShellMechanism:
    """Where one shell lives in the MuJoCo model.

    Attributes
    ----------
    shell
        The shell.
    qpos, dof
        Addresses of its passive joints in ``qpos`` / ``qvel``, in the shell's DOF order.
    stiffness, range
        Spring constant and stop of each passive joint (same order; a slide's range is the
        shell's ``range_translation``, which bounds the norm of the translation).
    inertia
        Per passive joint, the sleeve's mass (slide, kg) or moment of inertia about the joint
        (hinge, kg m^2): the stops' stiffness is scaled with it.
    translation
        Per passive joint: whether it is a slide (m) rather than a hinge (rad).
    body
        The sleeve's body id (the hand acts at its origin, the shell's reference point).
    site
        The id of the ``<shell>_shell`` site on the link (the shell's neutral frame).
    """

    shell: Shell
    qpos: NDArray[np.intp]
    dof: NDArray[np.intp]
    stiffness: NDArray[np.float64]
    range: NDArray[np.float64]
    translation: NDArray[np.bool_]
    inertia: NDArray[np.float64]
    body: int
    site: int


@dataclass(frozen=True)
class PhysicsModel:
    """A compiled model and the addresses the loop needs.

    Attributes
    ----------
    model
        The compiled ``mujoco.MjModel``.
    xml
        The MJCF it was compiled from.
    qpos, dof
        Robot joints' addresses, in the robot's joint order.
    shells
        Every shell's mechanism, by name.
    hands
        Mocap index of each driven shell's hand, by shell name.
    kv, force_limit
        Servo gains and saturations, per joint.
    collision
        The collision model whose shapes and pairs are in the model (contacts on), or
        ``None`` (contacts off).
    """

    model: mujoco.MjModel
    xml: str
    qpos: NDArray[np.intp]
    dof: NDArray[np.intp]
    shells: dict[str, ShellMechanism]
    hands: dict[str, int]
    kv: NDArray[np.float64]
    force_limit: NDArray[np.float64]
    collision: CollisionModel | None = None


def _per_joint(value: float | list[float], n: int, name: str) -> NDArray[np.float64]:
    arr = np.asarray(value, dtype=np.float64).ravel()
    if arr.size == 1:
        return np.full(n, float(arr[0]))
    if arr.size != n:
        raise ValueError(f"physics.servo.{name}: needs one value or {n} (one per joint)")
    return arr


def _f(values: NDArray[np.float64] | list[float] | tuple[float, ...]) -> str:
    return " ".join(repr(float(v)) for v in np.asarray(values, dtype=np.float64).ravel())


def _sleeve_inertia(shell: Shell) -> tuple[float, float, float]:
    """Mass (kg) and moments of inertia across and about the axis (kg m^2) of a thin tube."""
    m, r, length = shell.mass, SLEEVE_RADIUS, SLEEVE_LENGTH
    return m, m * r * r / 2.0 + m * length * length / 12.0, m * r * r


def _sleeve(parent: ET.Element, site: ET.Element, shell: Shell) -> None:
    """The sleeve body, its passive joints (springs, dampers, stops), inertia and picture."""
    body = ET.SubElement(parent, "body", name=f"{shell.name}_sleeve", pos=site.get("pos", "0 0 0"))
    body.set("quat", site.get("quat", "1 0 0 0"))
    for dof in shell.dofs:
        translation = dof.startswith("t")
        ET.SubElement(
            body,
            "joint",
            name=f"{shell.name}_{dof}",
            type="slide" if translation else "hinge",
            axis=_AXES[dof[1]],
            stiffness=repr(
                shell.stiffness_translation if translation else shell.stiffness_rotation
            ),
            damping=repr(shell.damping_translation if translation else shell.damping_rotation),
        )
    m, i_side, i_axis = _sleeve_inertia(shell)
    ET.SubElement(
        body, "inertial", pos="0 0 0", mass=repr(m), diaginertia=_f([i_side, i_side, i_axis])
    )
    ET.SubElement(
        body,
        "geom",
        type="cylinder",
        size=_f([SLEEVE_RADIUS, SLEEVE_LENGTH / 2.0]),
        contype="0",
        conaffinity="0",
        rgba="0.95 0.55 0.1 0.45",
    )
    ET.SubElement(body, "site", name=f"{shell.name}_grip", size="0.008")


def _link_capsules(body: ET.Element) -> None:
    """Visual capsules from each body's origin to its children (and to its sites' farthest)."""
    ends = [c.get("pos", "0 0 0") for c in body.findall("body")]
    if not ends:
        ends = [s.get("pos", "0 0 0") for s in body.findall("site")]
    for end in ends:
        p = np.array([float(v) for v in end.split()])
        if float(np.linalg.norm(p)) < 1e-6:
            continue
        ET.SubElement(
            body,
            "geom",
            type="capsule",
            fromto=_f([0.0, 0.0, 0.0, *p]),
            size=repr(_LINK_RADIUS),
            contype="0",
            conaffinity="0",
            rgba="0.6 0.65 0.75 1",
        )
    for child in body.findall("body"):
        _link_capsules(child)


def build_mjcf(
    robot: Robot,
    spec: PhysicsSpec,
    driven: list[str],
    collision: CollisionModel | None = None,
) -> str:
    """MJCF text of the physics model (see the module docstring); ``collision``: the
    geometry to collide (contacts on for its pairs), else contacts off."""
    root = ET.fromstring(robot_to_mjcf(robot))
    option = root.find("option")
    assert option is not None
    option.set("timestep", repr(float(spec.timestep)))
    option.set("integrator", {"implicitfast": "implicitfast", "euler": "Euler"}[spec.integrator])
    if collision is None:
        ET.SubElement(option, "flag", energy="enable", contact="disable")
    else:
        ET.SubElement(option, "flag", energy="enable")
    ET.SubElement(root, "visual").append(ET.Element("global", offwidth="1920", offheight="1080"))
    world = root.find("worldbody")
    assert world is not None
    n = robot.nv
    armature = _per_joint(spec.servo.armature, n, "armature")
    for body in world.iter("body"):
        joint = body.find("joint")
        if joint is not None and joint.get("name") in robot.joint_names:
            k = list(robot.joint_names).index(str(joint.get("name")))
            joint.set("armature", repr(float(armature[k])))
            joint.set("damping", repr(float(spec.servo.joint_damping)))
    for top in list(world.findall("body")):
        _link_capsules(top)
    parents = {c: p for p in root.iter() for c in p}
    for shell in robot.shells.values():
        site = next(s for s in world.iter("site") if s.get("name") == f"{shell.name}_shell")
        _sleeve(parents[site], site, shell)
    for name in driven:
        hand = ET.SubElement(world, "body", name=f"hand_{name}", mocap="true")
        ET.SubElement(
            hand,
            "geom",
            type="sphere",
            size="0.025",
            contype="0",
            conaffinity="0",
            rgba="0.85 0.15 0.15 1",
        )
    world.insert(0, ET.Element("light", pos="0 -1 3", dir="0 0.3 -1", diffuse="0.8 0.8 0.8"))
    world.insert(
        1,
        ET.Element(
            "geom",
            type="plane",
            size="2 2 0.1",
            pos="0 0 -0.02",
            rgba="0.85 0.85 0.85 1",
            contype="0",
            conaffinity="0",
        ),
    )
    if collision is not None:
        add_collision_geoms(root, collision)
    kv = _per_joint(spec.servo.kv, n, "kv")
    force = _per_joint(spec.servo.force_limit, n, "force_limit")
    actuators = ET.SubElement(root, "actuator")
    for k, joint_name in enumerate(robot.joint_names):
        ET.SubElement(
            actuators,
            "velocity",
            name=f"servo_{joint_name}",
            joint=joint_name,
            kv=repr(float(kv[k])),
            forcerange=_f([-force[k], force[k]]),
        )
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def build_model(
    robot: Robot,
    spec: PhysicsSpec,
    driven: list[str],
    collision: CollisionModel | None = None,
) -> PhysicsModel:
    """Compile the physics model of ``robot`` with hands on the ``driven`` shells (and the
    ``collision`` model's shapes and contact pairs)."""
    xml = build_mjcf(robot, spec, driven, collision)
    model = mujoco.MjModel.from_xml_string(xml)
    n = robot.nv
    qpos = np.array([model.joint(j).qposadr[0] for j in robot.joint_names], dtype=np.intp)
    dof = np.array([model.joint(j).dofadr[0] for j in robot.joint_names], dtype=np.intp)
    shells: dict[str, ShellMechanism] = {}
    for shell in robot.shells.values():
        joints = [model.joint(f"{shell.name}_{d}") for d in shell.dofs]
        translation = np.array([d.startswith("t") for d in shell.dofs])
        shells[shell.name] = ShellMechanism(
            shell=shell,
            qpos=np.array([j.qposadr[0] for j in joints], dtype=np.intp),
            dof=np.array([j.dofadr[0] for j in joints], dtype=np.intp),
            stiffness=np.array([float(model.jnt_stiffness[j.id]) for j in joints]),
            range=np.array(
                [shell.range_translation if t else shell.range_rotation for t in translation]
            ),
            translation=translation,
            inertia=np.array(
                [
                    _sleeve_inertia(shell)[0 if t else (2 if d == "rz" else 1)]
                    for t, d in zip(translation, shell.dofs, strict=True)
                ]
            ),
            body=int(model.body(f"{shell.name}_sleeve").id),
            site=int(model.site(f"{shell.name}_shell").id),
        )
    hands = {s: int(model.body_mocapid[model.body(f"hand_{s}").id]) for s in driven}
    return PhysicsModel(
        model,
        xml,
        qpos,
        dof,
        shells,
        hands,
        _per_joint(spec.servo.kv, n, "kv"),
        _per_joint(spec.servo.force_limit, n, "force_limit"),
        collision,
    )
