"""Mimic joints of a URDF (``<mimic joint="driver" multiplier="m" offset="c"/>``).

A mimic joint follows its driver: ``q_mimic = m q_driver + c``, ``qdot_mimic = m qdot_driver``.
shellguide makes it a Pinocchio ``JointModelMimic`` (``pin.transformJointIntoMimic``), which has
no configuration or velocity of its own (``nq = nv = 0``, its driver's indices): the driver's
Jacobian column holds the motion of both joints, so every shell Jacobian (eq. 20) includes the
mimic's contribution, and the controller's decision variables ``qdot`` (``Robot.nv``,
``Robot.joint_names``) are the independent joints only. A robot that needs the mimic's own
command gets it from :meth:`shellguide.model.robot.Robot.with_mimics`.

The driver's limits are tightened to keep the mimic inside its own URDF limits:
``|qdot_driver| <= v_mimic / |m|`` and ``q_driver`` in the mimic's position range mapped back
through ``(q - c) / m``.

What cannot be supported is refused in one line naming the joint and the fix
(:func:`lock_problems`, :func:`apply_mimics`): a mimic whose driver is locked or off the chain
while the mimic moves, a mimic locked on its own while its driver moves, locked values that
break ``q_mimic = m q_driver + c``, a mimic of a mimic.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.core.errors import ConfigError

__all__ = ["MimicJoint", "apply_mimics", "lock_problems", "mimic_axis", "read_mimics"]

Problem = tuple[Sequence[str | int], str]


@dataclass(frozen=True)
class MimicJoint:
    """A joint that follows its driver: ``q = multiplier * q_driver + offset``.

    Attributes
    ----------
    name, driver
        The mimic joint's and its driver's names.
    multiplier, offset
        The URDF's ``multiplier`` (default 1) and ``offset`` (default 0, rad or m).
    driver_index
        The driver's index in the robot's velocity order (``-1`` until the chain is built).
    """

    name: str
    driver: str
    multiplier: float = 1.0
    offset: float = 0.0
    driver_index: int = -1

    def follows(self, driver_value: float) -> float:
        """The mimic's position when its driver is at ``driver_value``."""
        return self.multiplier * driver_value + self.offset


def _number(text: str | None, default: float) -> float:
    try:
        value = float(text) if text is not None else default
    except ValueError:
        return math.nan
    return value


def read_mimics(urdf: Path) -> dict[str, MimicJoint]:
    """The mimic joints of a URDF file by name (empty when none or unreadable)."""
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError):
        return {}  # parse_urdf has read it already: nothing here to add to its message
    out: dict[str, MimicJoint] = {}
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        name = joint.get("name")
        if mimic is not None and name and mimic.get("joint"):
            multiplier = _number(mimic.get("multiplier"), 1.0)
            offset = _number(mimic.get("offset"), 0.0)
            out[name] = MimicJoint(name, str(mimic.get("joint")), multiplier, offset)
    return out


def lock_problems(
    mimics: Mapping[str, MimicJoint],
    locked: Mapping[str, float],
    off_chain: Collection[str],
    tip_link: str | None,
) -> list[Problem]:
    """What locking (``locked`` joints, and the joints ``off_chain`` of ``tip_link``) does to
    the mimic constraints that cannot be kept; one ``(field, line)`` per problem."""
    problems: list[Problem] = []
    for m in mimics.values():
        mimic_fixed = m.name in locked or m.name in off_chain
        driver_fixed = m.driver in locked or m.driver in off_chain
        if m.name in locked and not driver_fixed:
            problems.append(
                (
                    ["locked_joints", m.name],
                    f"joint {m.name!r} mimics joint {m.driver!r}, which stays movable: locking "
                    f"the mimic alone breaks q_{m.name} = {m.multiplier:g} q_{m.driver} + "
                    f"{m.offset:g}; leave it out of locked_joints (it follows {m.driver!r}) or "
                    f"lock {m.driver!r} too",
                )
            )
        elif driver_fixed and not mimic_fixed:
            value = locked.get(m.driver, 0.0)
            where: Sequence[str | int] = (
                ["locked_joints", m.driver] if m.driver in locked else ["tip_link"]
            )
            why = "is locked" if m.driver in locked else f"is off the chain to {tip_link!r}"
            problems.append(
                (
                    where,
                    f"joint {m.name!r} mimics joint {m.driver!r}, which {why}, so the mimic "
                    f"cannot follow it; lock the mimic too with locked_joints "
                    f"{{{m.name}: {m.follows(value):g}}}",
                )
            )
        elif m.name in locked and m.driver in locked:
            want = m.follows(locked[m.driver])
            if not abs(locked[m.name] - want) <= 1e-9 * max(1.0, abs(want)):
                problems.append(
                    (
                        ["locked_joints", m.name],
                        f"{locked[m.name]:g} breaks the mimic constraint q_{m.name} = "
                        f"{m.multiplier:g} q_{m.driver} + {m.offset:g}: give {want:g}",
                    )
                )
    return problems


def _fold_limits(model: pin.Model, mimic: int, driver: int, m: MimicJoint) -> None:
    """Tighten the driver's velocity and position limits by the mimic's own (in place)."""
    vm, vd = int(model.joints[mimic].idx_v), int(model.joints[driver].idx_v)
    qm, qd = int(model.joints[mimic].idx_q), int(model.joints[driver].idx_q)
    velocity = model.velocityLimit.copy()
    if m.multiplier != 0 and np.isfinite(velocity[vm]) and velocity[vm] > 0:
        velocity[vd] = min(velocity[vd], velocity[vm] / abs(m.multiplier))
    model.velocityLimit = velocity
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    if m.multiplier != 0 and model.joints[mimic].nq == 1 and model.joints[driver].nq == 1:
        ends = sorted((bound - m.offset) / m.multiplier for bound in (lower[qm], upper[qm]))
        lower[qd], upper[qd] = max(lower[qd], ends[0]), min(upper[qd], ends[1])
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper


def apply_mimics(
    model: pin.Model, mimics: Mapping[str, MimicJoint], file: str | Path | None
) -> tuple[pin.Model, tuple[MimicJoint, ...]]:
    """``model`` with every mimic joint still in it made Pinocchio mimic joints (driver limits
    tightened), and those mimics with their drivers' velocity indices; one
    :class:`ConfigError` line per mimic that cannot be made one."""
    names = [str(model.names[j]) for j in range(model.njoints)]
    problems: list[Problem] = []
    kept = [m for m in mimics.values() if m.name in names and m.driver in names]
    for m in kept:
        if m.driver in mimics:
            problems.append(
                (
                    ["urdf"],
                    f"joint {m.name!r} mimics joint {m.driver!r}, itself a mimic of "
                    f"{mimics[m.driver].driver!r}: make {m.name!r} mimic "
                    f"{mimics[m.driver].driver!r} in the URDF, or lock both with locked_joints",
                )
            )
        elif not (math.isfinite(m.multiplier) and math.isfinite(m.offset)):
            problems.append(
                (["urdf"], f"joint {m.name!r}: its <mimic> multiplier and offset must be numbers")
            )
    if problems:
        raise ConfigError(file, problems)
    for m in sorted(kept, key=lambda k: names.index(k.name), reverse=True):
        mimic, driver = names.index(m.name), names.index(m.driver)
        _fold_limits(model, mimic, driver, m)
        try:
            model = pin.transformJointIntoMimic(model, driver, mimic, m.multiplier, m.offset)
        except Exception as exc:  # Pinocchio refuses e.g. a driver after its mimic in the tree
            reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(
                file,
                [
                    (
                        ["urdf"],
                        f"joint {m.name!r} mimics joint {m.driver!r}, which Pinocchio cannot "
                        f"model ({reason}); lock both with locked_joints",
                    )
                ],
            ) from None
    velocity_index = {str(model.names[j]): int(model.joints[j].idx_v) for j in range(model.njoints)}
    out = tuple(
        MimicJoint(m.name, m.driver, m.multiplier, m.offset, velocity_index[m.driver])
        for m in sorted(kept, key=lambda k: names.index(k.name))
    )
    return model, out


def mimic_axis(model: pin.Model, j: int) -> NDArray[np.float64]:
    """The own axis (joint frame) of mimic joint ``j``: its motion subspace is
    ``multiplier * axis`` (z when the multiplier is 0 and it never moves)."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    motion = np.asarray(data.joints[j].S, dtype=np.float64).ravel()
    part = motion[3:] if np.linalg.norm(motion[3:]) > 0 else motion[:3]
    if np.linalg.norm(part) == 0:
        return np.array([0.0, 0.0, 1.0])
    sign = 1.0 if float(model.joints[j].extract().scaling) >= 0 else -1.0
    return np.asarray(sign * part / np.linalg.norm(part), dtype=np.float64)
