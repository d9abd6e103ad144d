"""Shell frames in world coordinates: ``shellguide frames ROBOT [--q ...]`` and push checks.

A shell's frame (``<shell>_shell``, :meth:`Robot.frame_pose`) has its z axis along the link
(the shell axis); its readings are ``tx, ty`` (translations along its x and y) and ``rz``
(rotation about z). What it does not sense: a translation along z, rotations about x and y,
and any of ``tx, ty, rz`` left out of its ``dofs``. A push along an unsensed direction moves
the hand without a reading, so the controller never follows it: :func:`unsensed_pushes`
finds a scenario's pushes that lie within :data:`UNSENSED_ANGLE` of an unsensed translation
axis (at the initial pose for ``frame: world`` inputs).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from shellguide.model.robot import Robot
    from shellguide.scenarios.scenario import Scenario

__all__ = [
    "UNSENSED_ANGLE",
    "ShellFrame",
    "UnsensedPushWarning",
    "register",
    "shell_frames",
    "unsensed_pushes",
    "warn_unsensed_pushes",
]

Array = NDArray[np.float64]

#: A push within this angle (rad) of a shell's unsensed translation axis gets a warning.
UNSENSED_ANGLE = math.radians(30.0)

_AXES = ("x", "y", "z")


class UnsensedPushWarning(UserWarning):
    """A push lies (nearly) along a direction its shell does not sense."""


@dataclass(frozen=True)
class ShellFrame:
    """One shell at a pose, in world coordinates (m; axes are unit columns of ``rotation``)."""

    name: str
    link: str
    point: Array
    rotation: Array
    sensed: tuple[str, ...]
    unsensed: tuple[str, ...]
    joints: tuple[str, ...]

    def axis(self, letter: str) -> Array:
        """The frame's ``x``, ``y`` or ``z`` axis in world coordinates."""
        return np.asarray(self.rotation[:, _AXES.index(letter)], dtype=np.float64)

    def unsensed_translations(self) -> list[str]:
        """Axes (``x``, ``y``, ``z``) along which a translation gives no reading."""
        return [a for a in _AXES if f"t{a}" in self.unsensed]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: point, axes, sensed and unsensed directions, joints."""
        out: dict[str, Any] = {"name": self.name, "link": self.link}
        out["point"] = [round(float(v), 6) for v in self.point]
        for a in _AXES:
            out[f"{a}_axis"] = [round(float(v), 6) for v in self.axis(a)]
        out.update(sensed=list(self.sensed), unsensed=list(self.unsensed))
        out["joints"] = list(self.joints)
        return out


def shell_frames(robot: Robot, q: Array) -> list[ShellFrame]:
    """Every shell of ``robot`` at configuration ``q``, in world coordinates."""
    out = []
    every = tuple(f"t{a}" for a in _AXES) + tuple(f"r{a}" for a in _AXES)
    for name, shell in robot.shells.items():
        pose = robot.frame_pose(np.asarray(q, dtype=np.float64), f"{name}_shell")
        sensed = tuple(d for d in every if d in shell.dofs)
        unsensed = tuple(d for d in every if d not in shell.dofs)
        joints = tuple(robot.joint_names[int(j)] for j in shell.reacting)
        rotation = np.asarray(pose.rotation, dtype=np.float64)
        point = np.asarray(pose.translation, dtype=np.float64)
        out.append(ShellFrame(name, shell.link, point, rotation, sensed, unsensed, joints))
    return out


def _fmt(v: Array) -> str:
    return "[" + ", ".join(f"{float(x):+.3f}" for x in v) + "]"


def format_frames(robot: Robot, q: Array, frames: list[ShellFrame]) -> str:
    """The text ``shellguide frames`` prints."""
    lines = [f"robot {robot.name} at q = {_fmt(q)} (world frame, m)"]
    lines += [  # not in q: they move with their drivers (docs/urdf.md, mimic joints)
        f"mimic joint {m.name} = {m.multiplier:g} * {m.driver} + {m.offset:g} (not in q)"
        for m in robot.mimics
    ]
    for f in frames:
        lines.append(f"shell {f.name} on link {f.link}, moved by {', '.join(f.joints)}")
        lines.append(f"  point   {_fmt(f.point)}")
        for a in _AXES:
            reads = [d for d in (f"t{a}", f"r{a}") if d in f.sensed]
            what = "reads " + ", ".join(reads) if reads else "reads nothing"
            role = " (shell axis)" if a == "z" else ""
            lines.append(f"  {a} axis  {_fmt(f.axis(a))}{role}: {what}")
        lines.append(f"  unsensed: {', '.join(f.unsensed)}")
    return "\n".join(lines)


def unsensed_pushes(scenario: Scenario) -> list[str]:
    """One line per push of ``scenario`` within :data:`UNSENSED_ANGLE` of an unsensed axis.

    A ``frame: shell`` direction is checked as written; a ``frame: world`` one against the
    shell's axes at the initial pose (the robot moves, so later it may differ).
    """
    frames = {f.name: f for f in shell_frames(scenario.robot, scenario.q0)}
    found = []
    for i, inp in enumerate(scenario.spec.inputs):
        if inp.direction is None or inp.shell not in frames:
            continue
        d = np.asarray(inp.direction, dtype=np.float64)
        f = frames[inp.shell]
        world = d if inp.frame == "world" else f.rotation @ d
        world = world / float(np.linalg.norm(world))
        for a in f.unsensed_translations():
            angle = math.degrees(math.acos(min(1.0, abs(float(world @ f.axis(a))))))
            if angle <= math.degrees(UNSENSED_ANGLE):
                found.append(
                    f"{scenario.file}: inputs[{i}] pushes shell {inp.shell!r} along "
                    f"{list(inp.direction)} ({inp.frame} frame), {angle:.0f} deg from its "
                    f"unsensed {a} axis {_fmt(f.axis(a))} at the initial pose: the shell reads "
                    "(almost) nothing, the robot will not follow (see 'shellguide frames')"
                )
    return found


def warn_unsensed_pushes(scenario: Scenario) -> list[str]:
    """:func:`unsensed_pushes`, each also issued as an :class:`UnsensedPushWarning`."""
    found = unsensed_pushes(scenario)
    for line in found:
        warnings.warn(line, UnsensedPushWarning, stacklevel=2)
    return found


def register(subparsers: Any) -> None:
    """Add the ``frames`` sub-command (``args.handler`` returns the exit code)."""
    p = subparsers.add_parser(
        "frames",
        help="each shell's link, point, axes, sensed/unsensed directions at a pose",
        description="Print every shell's frame in world coordinates at a pose: its link, "
        "point, x/y/z axes (z along the link), what it senses and what not, the joints that "
        "move it. FILE is a robot file (pose: --q, else zeros) or a scenario (its initial_q; "
        "its pushes along an unsensed axis are warned about).",
    )
    p.add_argument("file", type=Path, help="robot or scenario YAML file")
    p.add_argument("--q", help="configuration, e.g. '0 -pi/2 pi/2 0 0 0' (rad or m)")
    p.add_argument("--json", action="store_true", help="JSON instead of text")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    p.set_defaults(handler=run_frames)


def run_frames(args: argparse.Namespace) -> int:
    """Handler of ``shellguide frames``."""
    from shellguide import load_robot
    from shellguide.model.robot_file import load_yaml
    from shellguide.results.cli_scenarios import UsageError, parse_joint_values

    path: Path = args.file
    if not path.is_file():
        raise UsageError(f"{path}: no such file (give a robot or scenario YAML file)")
    data = load_yaml(path)
    if isinstance(data, dict) and "robot" in data and "initial_q" in data:
        from shellguide.scenarios.scenario import load_scenario

        sc = load_scenario(path)
        robot, q = sc.robot, np.asarray(sc.q0, dtype=np.float64)
        for line in unsensed_pushes(sc):
            print(f"shellguide: warning: {line}", file=sys.stderr)
    else:
        robot = load_robot(path)
        q = np.zeros(robot.nq)
    if args.q is not None:
        try:
            q = np.array(parse_joint_values(args.q, robot.nq, "--q"))
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    frames = shell_frames(robot, q)
    if args.json:
        doc = {"robot": robot.name, "q": q.tolist(), "shells": [f.as_dict() for f in frames]}
        print(json.dumps(doc, indent=2))
    else:
        print(format_frames(robot, q, frames))
    return 0
