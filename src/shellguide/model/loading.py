"""Loading robot configuration files: DH rows (Table 1) or a URDF, limits (Table 2), shells."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.core.errors import ConfigError
from shellguide.model.dh import DHParameters, build_dh_model
from shellguide.model.file_validation import PartialFile, validate_partial
from shellguide.model.joint_limits import Limits, Problem, limit_arrays
from shellguide.model.mimic import read_mimics
from shellguide.model.robot import Robot
from shellguide.model.robot_file import RobotFile, ShellSpec, load_yaml, validate_file
from shellguide.model.shells import Shell
from shellguide.model.urdf import (
    LinkGeometry,
    ShellAxisWarning,
    body_chain,
    joint_axis_local,
    link_geometry,
    parse_urdf,
    serial_chain_model,
)

__all__ = [
    "DIRECT_ROTATION_ANGLE",
    "DirectRotationWarning",
    "load_robot",
    "robot_from_config",
    "robot_with_problems",
]

#: A joint turns a shell about its own axis (``direct_rotations``, eq. 28) only if the joint's
#: axis lies within this angle of the shell axis (at the link's own joint, a fixed angle).
DIRECT_ROTATION_ANGLE = math.radians(15.0)


class DirectRotationWarning(UserWarning):
    """A shell's ``direct_rotation_joint`` does not turn it about its axis."""


def load_robot(path: str | Path) -> Robot:
    """Load a robot configuration file (YAML with DH rows or a URDF path, limits and shells).

    Raises
    ------
    ConfigError
        Naming the file, the field and what would be valid.
    """
    p = Path(path)
    return robot_with_problems(validate_partial(RobotFile, load_yaml(p), p), p)


def robot_with_problems(partial: PartialFile[RobotFile], file: str | Path) -> Robot:
    """:func:`robot_from_config` on a validated file, or the schema's problems of a bad one
    (:func:`~shellguide.model.file_validation.validate_partial`) raised together with those
    the rest of the file has against its robot (one :class:`ConfigError`)."""
    if not partial.problems:
        return robot_from_config(partial.spec, file=file)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the rest of a bad file: its problems only
            robot_from_config(partial.spec, file=file)
    except ConfigError as exc:
        if exc.file == str(file):
            raise ConfigError(file, partial.with_more(exc.locations)) from None
    raise ConfigError(file, partial.problems)


def robot_from_config(spec: RobotFile | dict[str, Any], *, file: str | Path | None = None) -> Robot:
    """Build a :class:`Robot` from a validated (or raw) configuration."""
    if not isinstance(spec, RobotFile):
        spec = validate_file(RobotFile, spec, file)
    base = Path(file).parent if file is not None else Path.cwd()
    if spec.dh is not None:
        return _from_dh(spec, spec.dh, file)
    assert spec.urdf is not None
    return _from_urdf(spec, base / spec.urdf, file)


def _err(file: str | Path | None, path: Sequence[str | int], msg: str) -> ConfigError:
    return ConfigError(file, [(path, msg)])


def _from_dh(spec: RobotFile, rows_spec: Sequence[Any], file: str | Path | None) -> Robot:
    rows = tuple(DHParameters(r.a, r.b, r.alpha, r.theta_offset) for r in rows_spec)
    n = len(rows)
    problems: list[Problem] = []
    if spec.joints and len(spec.joints) != n:
        problems.append(
            (
                ["joints"],
                f"a DH robot needs one joint entry per DH row: {n} rows, {len(spec.joints)} joints",
            )
        )
        spec = spec.model_copy(update={"joints": []})  # the entries cannot be matched to rows
    joint_names = (
        [j.name for j in spec.joints] if spec.joints else [f"joint{i + 1}" for i in range(n)]
    )
    link_names = [f"link{i + 1}" for i in range(n)]
    limits, limit_problems = limit_arrays(spec, joint_names)
    vel, _, lo, hi = limits
    vel = np.where(np.isnan(vel), np.inf, vel)  # a missing limit is reported below
    model = build_dh_model(
        rows, joint_names, link_names, lower=lo, upper=hi, velocity=vel, name=spec.name
    )
    z = np.array([0.0, 0.0, 1.0])
    defaults = {
        link_names[i]: LinkGeometry(np.array([rows[i].a / 2.0, 0.0, rows[i].b / 2.0]), z)
        for i in range(n)
    }
    return _assemble(
        spec,
        model,
        (joint_names, link_names),
        limits,
        defaults,
        file,
        problems or limit_problems,  # (entries not matched to rows have no limits to check)
        dh=rows,
    )


def _from_urdf(spec: RobotFile, urdf: Path, file: str | Path | None) -> Robot:
    tree = parse_urdf(urdf, file)
    model, mimics, chain_problems = serial_chain_model(
        tree, spec.tip_link, spec.locked_joints, file, read_mimics(urdf)
    )
    independent = [j for j in range(1, model.njoints) if model.joints[j].nv == 1]
    joint_names = [str(model.names[j]) for j in sorted(independent, key=_velocity_of(model))]
    if spec.tip_link is not None:
        link_names = body_chain(model, spec.tip_link)
    else:
        link_names = [str(f.name) for f in model.frames if f.type == pin.FrameType.BODY]
    urdf_lo = np.asarray(model.lowerPositionLimit, dtype=float).copy()
    urdf_hi = np.asarray(model.upperPositionLimit, dtype=float).copy()
    # Pinocchio reports +-max float for joints without limits (continuous joints too).
    urdf_lo[np.abs(urdf_lo) > 1e10] = -np.inf
    urdf_hi[np.abs(urdf_hi) > 1e10] = np.inf
    urdf_velocity = np.asarray(model.velocityLimit, dtype=float)
    by_name = {m.name: m for m in mimics}
    limits, problems = limit_arrays(spec, joint_names, urdf_velocity, urdf_lo, urdf_hi, by_name)
    problems = chain_problems + problems
    defaults = {link: link_geometry(model, link) for link in link_names}
    return _assemble(
        spec,
        model,
        (joint_names, link_names),
        limits,
        defaults,
        file,
        problems,
        urdf=urdf,
        mimics=mimics,
    )


def _velocity_of(model: pin.Model) -> Any:
    """Sort key: a joint's index in the velocity vector."""
    return lambda j: int(model.joints[j].idx_v)


def _moving_joints(model: pin.Model, joint: int) -> list[int]:
    """The joints with a velocity of their own that move joint ``joint``'s body, root first
    (a mimic moves with its driver's column, which is in the list already)."""
    return [int(j) for j in model.supports[joint] if j > 0 and model.joints[int(j)].nv == 1]


def _assemble(
    spec: RobotFile,
    model: pin.Model,
    names: tuple[Sequence[str], Sequence[str]],
    limits: Limits,
    defaults: dict[str, LinkGeometry],
    file: str | Path | None,
    problems: Sequence[Problem],
    **kinematics: Any,
) -> Robot:
    """Resolve the shells against the model and build the :class:`Robot` (DH or URDF); the
    ``problems`` found so far and the shells' reported together (one :class:`ConfigError`)."""
    joint_names, link_names = names
    vel, acc, lo, hi = limits
    try:
        shells = _resolve_shells(model, spec.shells, link_names, joint_names, defaults, file)
    except ConfigError as exc:
        raise ConfigError(file, [*problems, *exc.locations]) from None
    if problems:
        raise ConfigError(file, problems)
    return Robot(
        spec.name,
        model,
        tuple(joint_names),
        tuple(link_names),
        vel,
        acc,
        lo,
        hi,
        shells,
        source=None if file is None else Path(file),
        collision=spec.collision,
        obstacles=tuple(spec.obstacles),
        **kinematics,
    )


def _axis_rotation(axis: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation (link to shell frame) whose z column is ``axis``, x as close to link x as can be."""
    z = axis / np.linalg.norm(axis)
    ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = ref - z * (ref @ z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


def _resolve_shells(
    model: pin.Model,
    specs: Sequence[ShellSpec],
    link_names: Sequence[str],
    joint_names: Sequence[str],
    defaults: dict[str, LinkGeometry],
    file: str | Path | None,
) -> dict[str, Shell]:
    """Every shell resolved; the problems of all shells reported at once (one ConfigError)."""
    shells: dict[str, Shell] = {}
    problems: list[tuple[Sequence[str | int], str]] = []
    for i, s in enumerate(specs):
        try:
            shells[s.name] = _resolve_shell(model, s, i, link_names, joint_names, defaults, file)
        except ConfigError as exc:
            problems += exc.locations
    if problems:
        raise ConfigError(file, problems)
    return shells


def _resolve_shell(
    model: pin.Model,
    s: ShellSpec,
    i: int,
    link_names: Sequence[str],
    joint_names: Sequence[str],
    defaults: dict[str, LinkGeometry],
    file: str | Path | None,
) -> Shell:
    """Shell ``i`` of the file (``s``) on the model: its frame added, its joints found."""
    if s.link not in link_names:
        raise _err(
            file,
            ["shells", i, "link"],
            f"unknown link {s.link!r}; valid links are {list(link_names)}",
        )
    link_frame = model.frames[model.getFrameId(s.link)]
    parent_joint = int(link_frame.parentJoint)
    chain = _moving_joints(model, parent_joint)
    chain_v = [int(model.joints[j].idx_v) for j in chain]
    reacting, problems = _reacting_joints(s, i, chain_v, joint_names)
    default = defaults[s.link]
    point = np.asarray(s.point, dtype=float) if s.point is not None else default.point
    if s.axis is not None:
        axis = np.asarray(s.axis, dtype=float)
    else:
        axis = default.axis
        if default.note is not None:
            where = f"{file}: " if file is not None else ""
            warnings.warn(
                f"{where}shells[{i}] ({s.name}): {default.note}", ShellAxisWarning, stacklevel=4
            )
    axis = axis / np.linalg.norm(axis)
    placement = link_frame.placement * pin.SE3(_axis_rotation(axis), point)
    frame_name = f"{s.name}_shell"
    if model.existFrame(frame_name):
        problems.append((["shells", i, "name"], f"frame name {frame_name!r} already exists"))
    fid = model.addFrame(pin.Frame(frame_name, parent_joint, placement, pin.FrameType.OP_FRAME))
    own_is_mimic = model.joints[parent_joint].nv == 0 and parent_joint > 0
    try:
        direct = _direct_rotation_joint(
            model, s, i, placement, chain, joint_names, file, own_is_mimic
        )
    except ConfigError as exc:
        problems += exc.locations
    if problems:
        raise ConfigError(file, problems)
    return Shell.from_spec(
        s,
        frame_id=int(fid),
        point=point,
        axis=axis,
        reacting=np.asarray(reacting, dtype=np.intp),
        direct_rotation_joint=direct,
    )


def _reacting_joints(
    s: ShellSpec, i: int, chain_v: Sequence[int], joint_names: Sequence[str]
) -> tuple[list[int], list[Problem]]:
    """The velocity indices of shell ``i``'s ``reacting_joints`` (default: every joint that
    moves its link, ``chain_v``) and every problem of the list."""
    if s.reacting_joints is None:
        return list(chain_v), []
    joint_index = {name: k for k, name in enumerate(joint_names)}
    reacting: list[int] = []
    problems: list[Problem] = []
    for k, jn in enumerate(s.reacting_joints):
        where: list[str | int] = ["shells", i, "reacting_joints", k]
        if jn not in joint_index:
            problems.append((where, f"unknown joint {jn!r}; valid joints are {list(joint_names)}"))
        elif joint_index[jn] not in chain_v:
            moving = [joint_names[v] for v in chain_v]
            problems.append(
                (where, f"joint {jn!r} does not move link {s.link!r}; joints that do: {moving}")
            )
        else:
            reacting.append(joint_index[jn])
    if len(set(reacting)) != len(reacting):
        problems.append((["shells", i, "reacting_joints"], "a joint is listed twice"))
    return reacting, problems


def _axis_angle_deg(model: pin.Model, joint: int, parent: int, shell: pin.SE3) -> float:
    """Angle (deg) between ``joint``'s axis and the shell axis (``shell``: its placement in
    joint ``parent``'s frame) at the neutral configuration."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    joint_axis = data.oMi[joint].rotation @ joint_axis_local(model, joint)
    shell_axis = (data.oMi[parent] * shell).rotation[:, 2]
    cos = abs(float(joint_axis @ shell_axis)) / float(np.linalg.norm(joint_axis))
    return math.degrees(math.acos(min(1.0, cos)))


def _direct_rotation_joint(
    model: pin.Model,
    s: ShellSpec,
    i: int,
    placement: pin.SE3,
    chain: Sequence[int],
    joint_names: Sequence[str],
    file: str | Path | None,
    own_is_mimic: bool = False,
) -> int | None:
    """The joint ``direct_rotations`` turns for shell ``s`` (eq. 28), or None.

    By default the link's own joint, if its axis lies within :data:`DIRECT_ROTATION_ANGLE` of
    the shell axis (a fixed angle: the joint turns the link rigidly); none when that joint is a
    mimic (its driver turns two joints at once) or no joint is aligned, and
    ``direct_rotations`` keeps the shell's rotation task. A joint named in the file must move
    the link; one whose axis is farther than that angle from the shell axis at the neutral
    configuration gets a :class:`DirectRotationWarning`.
    """
    chain_v = [int(model.joints[j].idx_v) for j in chain]
    field: list[str | int] = ["shells", i, "direct_rotation_joint"]
    if s.direct_rotation_joint is None:
        if not chain or own_is_mimic:
            return None
        own = chain[-1]
        aligned = _axis_angle_deg(model, own, own, placement) <= math.degrees(DIRECT_ROTATION_ANGLE)
        return int(model.joints[own].idx_v) if aligned else None
    if s.direct_rotation_joint not in joint_names:
        raise _err(
            file,
            field,
            f"unknown joint {s.direct_rotation_joint!r}; valid joints are {list(joint_names)}",
        )
    direct = list(joint_names).index(s.direct_rotation_joint)
    if direct not in chain_v:
        raise _err(
            file,
            field,
            f"joint {s.direct_rotation_joint!r} does not move link {s.link!r}; "
            f"joints that do: {[joint_names[v] for v in chain_v]}",
        )
    angle = _axis_angle_deg(model, chain[chain_v.index(direct)], chain[-1], placement)
    if angle > math.degrees(DIRECT_ROTATION_ANGLE):
        where = f"{file}: " if file is not None else ""
        warnings.warn(
            f"{where}shells[{i}].direct_rotation_joint: joint {s.direct_rotation_joint!r}'s axis "
            f"is {angle:.0f} deg from shell {s.name!r}'s axis at the neutral pose (more than "
            f"{math.degrees(DIRECT_ROTATION_ANGLE):.0f}): turning it does not turn the shell "
            "about its axis",
            DirectRotationWarning,
            stacklevel=5,
        )
    return direct
