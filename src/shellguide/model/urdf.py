"""URDF robots: parsing (urdfdom's message captured), locking joints, one serial chain.

A URDF describes a tree (an arm with a gripper's fingers is one). shellguide drives a serial
chain, so :func:`serial_chain_model` turns the parsed tree into one:

1. ``tip_link``: the chain from the root to that link is the robot; every joint off it is
   locked (held at its ``locked_joints`` value, else at 0 clipped into its limits);
2. ``locked_joints``: ``{joint: value}`` joints held at a fixed value (rad or m);
3. what is left must be a chain of 1-DOF joints: a branching model is rejected naming the
   branches and these two options;
4. continuous joints (Pinocchio's unbounded revolute joints, two configuration numbers
   ``cos q, sin q``) become revolute joints without position limits, so every configuration
   shellguide sees is one angle per joint;
5. mimic joints (``<mimic joint="driver"/>``, a gripper's second finger) left on the chain
   follow their driver (:mod:`shellguide.model.mimic`): they have no velocity of their own and
   the driver's Jacobian column includes their motion; locking that would break a mimic
   constraint is refused naming the joint and the fix.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.core.errors import ConfigError
from shellguide.model.file_validation import Problem
from shellguide.model.mimic import MimicJoint, apply_mimics, lock_problems, mimic_axis

__all__ = [
    "LinkGeometry",
    "ShellAxisWarning",
    "body_chain",
    "joint_axis_local",
    "link_geometry",
    "parse_urdf",
    "serial_chain_model",
]

#: Offsets shorter than this (m) give no usable direction along a link.
MIN_LINK_LENGTH = 1e-3
#: A joint axis within this angle (rad) of the segment from the previous joint is a roll joint.
ROLL_ANGLE = math.radians(20.0)


class ShellAxisWarning(UserWarning):
    """A shell's default axis could not be derived from its link's geometry."""


@dataclass(frozen=True)
class LinkGeometry:
    """Default shell point and axis of a link (link frame) and, if guessed, why.

    ``point`` is half-way to the next joint; ``axis`` the direction to it. ``note`` is set when
    the URDF gives no usable direction (the next joint at the link's origin, or none) and the
    axis fell back to the link's own joint axis.
    """

    point: NDArray[np.float64]
    axis: NDArray[np.float64]
    note: str | None = None


_UNBOUNDED = {"JointModelRUBX": "X", "JointModelRUBY": "Y", "JointModelRUBZ": "Z"}
_ONE_DOF = ("JointModelR", "JointModelP", "JointModelRevoluteUnaligned", "JointModelPrismatic")
_BIG = 1e20  # |limit| beyond this means "no limit" (Pinocchio writes the largest float)


def _err(file: str | Path | None, path: Sequence[str | int], msg: str) -> ConfigError:
    return ConfigError(file, [(path, msg)])


@contextlib.contextmanager
def _captured_stderr() -> Iterator[list[str]]:
    """Redirect file descriptor 2 (urdfdom writes its errors there) into a list of lines."""
    lines: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield lines
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            text = tmp.read().decode("utf-8", errors="replace")
            lines.extend(line.strip() for line in text.splitlines() if line.strip())


def _useful(lines: Sequence[str]) -> str:
    """urdfdom's most specific line (``Joint [x] does not specify limits``), ANSI codes gone."""
    cleaned = []
    for line in lines:
        for code in ("\x1b[31m", "\x1b[0m", "\x1b[33m", "\x1b[1m"):
            line = line.replace(code, "")
        line = " ".join(line.split())
        for prefix in ("Error:", "error:"):
            line = line.removeprefix(prefix).strip()
        if line and not line.lower().startswith("failed to build tree"):
            cleaned.append(line)
    return cleaned[0] if cleaned else ""


def parse_urdf(urdf: Path, file: str | Path | None) -> pin.Model:
    """Parse ``urdf`` into a Pinocchio model; every problem is one :class:`ConfigError` line.

    urdfdom prints the reason a file does not parse on stderr and Pinocchio raises a generic
    error: the reason is captured and put into the message.
    """
    if not urdf.exists():
        raise _err(file, ["urdf"], f"URDF file not found: {urdf} (relative to the robot file)")
    if urdf.is_dir():
        raise _err(file, ["urdf"], f"{urdf} is a directory; give the path of a .urdf file")
    if not urdf.is_file():
        raise _err(file, ["urdf"], f"{urdf} is not a regular file; give the path of a .urdf file")
    try:
        with open(urdf, "rb") as fh:
            head = fh.read(4096)
    except OSError as exc:
        raise _err(file, ["urdf"], f"{urdf} cannot be read ({exc.strerror})") from None
    if b"<robot" not in head and b"<?xml" not in head:
        raise _err(file, ["urdf"], f"{urdf} is not a URDF file (no <robot> element at its start)")
    try:
        with _captured_stderr() as lines:
            model = pin.buildModelFromUrdf(str(urdf))
    except Exception as exc:  # Pinocchio raises ValueError/RuntimeError with a generic text
        reason = _useful(lines) or str(exc).strip().splitlines()[0]
        raise _err(file, ["urdf"], f"{urdf} does not parse as URDF: {reason}") from None
    return model


def body_chain(model: pin.Model, link: str) -> list[str]:
    """The links (body frames) from the root to ``link``, root first."""
    names: list[str] = []
    fid = int(model.getFrameId(link))
    while fid != 0:
        frame = model.frames[fid]
        if frame.type == pin.FrameType.BODY:
            names.append(str(frame.name))
        parent = int(frame.parentFrame)
        if parent == fid:
            break
        fid = parent
    return names[::-1]


def _body_names(model: pin.Model) -> list[str]:
    return [str(f.name) for f in model.frames if f.type == pin.FrameType.BODY]


def _joint_config(model: pin.Model, j: int, value: float) -> NDArray[np.float64]:
    """Configuration entries of joint ``j`` at angle/position ``value``."""
    if model.joints[j].shortname() in _UNBOUNDED or model.joints[j].nq == 2:
        return np.array([np.cos(value), np.sin(value)])
    return np.array([value])


def _lock_targets(
    model: pin.Model,
    tip_link: str | None,
    locked: Mapping[str, float],
    file: str | Path | None,
    mimics: Mapping[str, MimicJoint],
) -> tuple[dict[int, float], list[Problem]]:
    """``{joint index: value}`` to lock: ``locked`` (its unknown joints left out) and the
    joints off the chain to ``tip_link``; and every problem of the two fields (and of the
    mimics they fix)."""
    names = [str(model.names[j]) for j in range(1, model.njoints)]
    problems: list[Problem] = []
    to_lock: dict[int, float] = {}
    for name, value in locked.items():
        if name not in names:
            problems.append(
                (["locked_joints", name], f"unknown joint {name!r}; joints are {names}")
            )
        else:
            to_lock[names.index(name) + 1] = float(value)
    off_chain: list[str] = []
    if tip_link is not None:
        bodies = _body_names(model)
        if tip_link not in bodies:
            problems.append((["tip_link"], f"unknown link {tip_link!r}; links are {bodies}"))
        else:
            parent = int(model.frames[model.getFrameId(tip_link)].parentJoint)
            chain = {int(j) for j in model.supports[parent]}
            off_chain = [names[j - 1] for j in range(1, model.njoints) if j not in chain]
    problems += lock_problems(mimics, locked, off_chain, tip_link)
    for name in off_chain:
        to_lock.setdefault(names.index(name) + 1, 0.0)
    for j, value in to_lock.items():
        jm, name = model.joints[j], names[j - 1]
        lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
        if jm.nq == 1 and name in locked and not lo - 1e-12 <= value <= hi + 1e-12:
            problems.append(
                (
                    ["locked_joints", name],
                    f"{value} is outside joint {name!r}'s limits [{lo}, {hi}]",
                )
            )
    return to_lock, problems


def _lock(
    model: pin.Model,
    tip_link: str | None,
    locked: Mapping[str, float],
    file: str | Path | None,
    mimics: Mapping[str, MimicJoint],
) -> tuple[pin.Model, list[Problem]]:
    to_lock, problems = _lock_targets(model, tip_link, locked, file, mimics)
    if not to_lock:
        return model, problems
    q_ref = np.asarray(pin.neutral(model), dtype=np.float64).copy()
    for j, value in to_lock.items():
        jm = model.joints[j]
        if jm.nq == 1 and str(model.names[j]) not in locked:  # the default: 0 clipped
            lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
            value = float(np.clip(value, lo, hi))
        elif jm.nq != 1 and jm.nv != 1:
            continue  # a multi-DOF joint locked at its neutral configuration
        q_ref[jm.idx_q : jm.idx_q + jm.nq] = _joint_config(model, j, value)
    return pin.buildReducedModel(model, sorted(to_lock), q_ref), problems


def _branches(model: pin.Model, j: int) -> list[str]:
    """Each child subtree of joint ``j`` as ``first -> ... -> last`` joint names."""
    out = []
    for c in range(1, model.njoints):
        if model.parents[c] != j:
            continue
        path, k = [str(model.names[c])], c
        while True:
            kids = [x for x in range(1, model.njoints) if model.parents[x] == k]
            if len(kids) != 1:
                break
            k = kids[0]
            path.append(str(model.names[k]))
        out.append(" -> ".join(path))
    return out


def _check_chain(model: pin.Model, file: str | Path | None) -> None:
    if model.njoints < 2:
        raise _err(file, ["urdf"], "the URDF has no movable joint (every joint is fixed or locked)")
    for j in range(0, model.njoints):
        kids = [c for c in range(1, model.njoints) if model.parents[c] == j]
        if len(kids) > 1:
            where = "the root" if j == 0 else f"joint {model.names[j]!r}"
            branches = "; ".join(_branches(model, j))
            raise _err(
                file,
                ["urdf"],
                f"the URDF is a tree, not a serial chain: it branches after {where} into "
                f"[{branches}]; give tip_link (the chain from the root to that link is the "
                "robot, joints off it are locked) and/or locked_joints {joint: value}",
            )
    for j in range(1, model.njoints):
        jm = model.joints[j]
        kind = jm.shortname()
        if jm.nv != 1 or not (kind in _UNBOUNDED or kind.startswith(_ONE_DOF)):
            raise _err(
                file,
                ["urdf"],
                f"joint {model.names[j]!r} is a {kind} ({jm.nv} DOF); only revolute, "
                "continuous and prismatic joints are supported: lock it with locked_joints",
            )


def _unbounded_to_revolute(model: pin.Model) -> pin.Model:
    """The same model with every continuous joint as a revolute joint without limits."""
    kinds = [model.joints[j].shortname() for j in range(1, model.njoints)]
    if not any(k in _UNBOUNDED or k == "JointModelRevoluteUnboundedUnaligned" for k in kinds):
        return model
    new = pin.Model()
    new.name = model.name
    for j in range(1, model.njoints):
        jm = model.joints[j]
        kind = jm.shortname()
        q, v = jm.idx_q, jm.idx_v
        if kind in _UNBOUNDED:
            joint = getattr(pin, f"JointModelR{_UNBOUNDED[kind]}")()
            lo, hi = np.array([-_BIG]), np.array([_BIG])
        elif kind == "JointModelRevoluteUnboundedUnaligned":
            joint = pin.JointModelRevoluteUnaligned(np.asarray(jm.extract().axis, dtype=float))
            lo, hi = np.array([-_BIG]), np.array([_BIG])
        else:
            joint = jm.extract() if hasattr(jm, "extract") else jm
            lo = np.asarray(model.lowerPositionLimit[q : q + jm.nq], dtype=float)
            hi = np.asarray(model.upperPositionLimit[q : q + jm.nq], dtype=float)
        new.addJoint(
            int(model.parents[j]),
            joint,
            model.jointPlacements[j],
            str(model.names[j]),
            np.asarray(model.effortLimit[v : v + 1], dtype=float),
            np.asarray(model.velocityLimit[v : v + 1], dtype=float),
            lo,
            hi,
        )
        new.appendBodyToJoint(j, model.inertias[j], pin.SE3.Identity())
    for frame in list(model.frames)[1:]:  # frame 0 (universe) exists already
        new.addFrame(frame, False)
    return new


def serial_chain_model(
    model: pin.Model,
    tip_link: str | None,
    locked: Mapping[str, float],
    file: str | Path | None,
    mimics: Mapping[str, MimicJoint] | None = None,
) -> tuple[pin.Model, tuple[MimicJoint, ...], list[Problem]]:
    """Lock joints, check the result is a chain of 1-DOF joints, unbound continuous joints,
    make the ``mimics`` left on it follow their drivers (:func:`~shellguide.model.mimic.
    apply_mimics`); the model, those mimics and the problems of ``tip_link`` and
    ``locked_joints`` (the model is built without the bad locks, for the file's other
    checks to run; a chain that cannot be built raises them with its own)."""
    reduced, problems = _lock(model, tip_link, locked, file, mimics or {})
    try:
        _check_chain(reduced, file)
        chain, kept = apply_mimics(_unbounded_to_revolute(reduced), mimics or {}, file)
    except ConfigError as exc:
        raise ConfigError(file, [*problems, *exc.locations]) from None
    return chain, kept, problems


def joint_axis_local(model: pin.Model, j: int) -> NDArray[np.float64]:
    """Axis of 1-DOF joint ``j`` in its own frame (z for the universe)."""
    if j == 0:
        return np.array([0.0, 0.0, 1.0])
    jm = model.joints[j]
    kind = jm.shortname()
    if kind == "JointModelMimic":
        return mimic_axis(model, j)
    if kind[-1] in "XYZ" and not kind.endswith("Unaligned"):
        axis = np.zeros(3)
        axis["XYZ".index(kind[-1])] = 1.0
        return axis
    return np.asarray(jm.extract().axis, dtype=np.float64)


def link_geometry(model: pin.Model, link: str) -> LinkGeometry:
    """Default shell point and axis on ``link`` from the URDF's geometry (link frame).

    A link's body is the segment to its next joint (else to its next fixed frame, a flange):
    the axis points along it and the point is its middle. A *roll* link, whose own joint axis
    lies along the segment from the previous joint (within :data:`ROLL_ANGLE`) and that
    segment is the longer one, extends backwards along its joint axis (the Panda's upper arm
    ``panda_link3`` and forearm ``panda_link5``): axis = joint axis, point = the middle of that
    segment. When no segment is at least :data:`MIN_LINK_LENGTH` long the axis is the joint
    axis and :attr:`LinkGeometry.note` says so.
    """
    fid = int(model.getFrameId(link))
    frame = model.frames[fid]
    movable, fixed = [], []
    for f in model.frames:
        if int(f.parentFrame) != fid or f.name == link:
            continue
        if f.type == pin.FrameType.JOINT:
            placement = model.jointPlacements[int(f.parentJoint)]
            movable.append(frame.placement.actInv(placement).translation)
        elif f.type == pin.FrameType.FIXED_JOINT:
            fixed.append(frame.placement.actInv(f.placement).translation)
    out = next((o for o in (*movable, *fixed) if np.linalg.norm(o) >= MIN_LINK_LENGTH), None)
    joint = int(frame.parentJoint)
    axis = frame.placement.rotation.T @ joint_axis_local(model, joint)
    axis = axis / np.linalg.norm(axis)
    after_joint = model.frames[int(frame.parentFrame)].type == pin.FrameType.JOINT
    if joint > 0 and after_joint:
        previous = model.jointPlacements[joint].actInv(np.zeros(3))  # previous joint's origin
        incoming = -np.asarray(frame.placement.actInv(previous), dtype=np.float64)
        length = float(np.linalg.norm(incoming))
        along = abs(float(incoming @ axis)) / length if length > 0 else 0.0
        longer = out is None or length > float(np.linalg.norm(out))
        if length >= MIN_LINK_LENGTH and along >= math.cos(ROLL_ANGLE) and longer:
            sign = 1.0 if incoming @ axis >= 0 else -1.0
            return LinkGeometry(-incoming / 2.0, np.round(sign * axis, 12))
    if out is not None:
        length = float(np.linalg.norm(out))
        return LinkGeometry(np.asarray(out) / 2.0, np.asarray(out) / length)
    axis = np.round(axis, 12)
    where = "is at the link's origin" if movable or fixed else "does not exist"
    note = (
        f"link {link!r}: its next joint {where}, so the URDF gives no direction along the "
        f"link; the shell axis defaults to the link's joint axis {axis.tolist()} "
        "(give 'axis' in the link frame)"
    )
    return LinkGeometry(np.zeros(3), axis, note)
