"""Joint limits of a robot file (Table 2): its ``joints`` entries, the URDF's, the defaults."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from shellguide.model.file_validation import Problem
from shellguide.model.mimic import MimicJoint
from shellguide.model.robot_file import RobotFile

__all__ = ["Limits", "Problem", "limit_arrays"]

#: Velocity, acceleration, lower and upper position limits (the last two ``None`` if none).
Limits = tuple[
    NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None, NDArray[np.float64] | None
]


def _unknown_joint_entries(
    spec: RobotFile, joint_names: Sequence[str], mimics: dict[str, MimicJoint]
) -> list[Problem]:
    """A ``joints`` entry naming no joint of the chain (or a mimic, which has no limits of
    its own in the controller): one problem each."""
    problems: list[Problem] = []
    for i, js in enumerate(spec.joints):
        if js.name in mimics:
            m = mimics[js.name]
            problems.append(
                (
                    ["joints", i, "name"],
                    f"joint {js.name!r} mimics joint {m.driver!r} and has no command of its "
                    f"own: give the limits to {m.driver!r} (the URDF's limits of the mimic "
                    "tighten the driver's already)",
                )
            )
        elif js.name not in joint_names:
            problems.append(
                (
                    ["joints", i, "name"],
                    f"unknown joint {js.name!r}; joints are {list(joint_names)}",
                )
            )
    return problems


def limit_arrays(
    spec: RobotFile,
    joint_names: Sequence[str],
    urdf_velocity: NDArray[np.float64] | None = None,
    urdf_lower: NDArray[np.float64] | None = None,
    urdf_upper: NDArray[np.float64] | None = None,
    mimics: dict[str, MimicJoint] | None = None,
) -> tuple[Limits, list[Problem]]:
    """Velocity, acceleration and position limits per joint (Table 2): the file's ``joints``
    entries, else the URDF's, else the defaults; and every problem of the section (a joint
    without a limit gets NaN)."""
    n = len(joint_names)
    by_name = {j.name: (i, j) for i, j in enumerate(spec.joints)}
    problems = _unknown_joint_entries(spec, joint_names, mimics or {})
    vel, acc = np.empty(n), np.empty(n)
    lo = np.full(n, -np.inf) if urdf_lower is None else urdf_lower.copy()
    hi = np.full(n, np.inf) if urdf_upper is None else urdf_upper.copy()
    for k, name in enumerate(joint_names):
        idx, js = by_name.get(name, (None, None))
        v = js.velocity_limit if js is not None else None
        if v is None and urdf_velocity is not None and np.isfinite(urdf_velocity[k]):
            v = float(urdf_velocity[k]) if urdf_velocity[k] > 0 else None
        v = spec.default_velocity_limit if v is None else v
        a = js.acceleration_limit if js is not None else None
        a = spec.default_acceleration_limit if a is None else a
        path: list[str | int] = ["joints", idx] if idx is not None else []
        if v is None:
            problems.append(
                (
                    [*path, "velocity_limit"] if path else ["default_velocity_limit"],
                    f"joint {name!r} has no velocity limit: give a positive number (rad/s)",
                )
            )
        if a is None:
            problems.append(
                (
                    [*path, "acceleration_limit"] if path else ["default_acceleration_limit"],
                    f"joint {name!r} has no acceleration limit: give a positive number (rad/s^2)",
                )
            )
        vel[k], acc[k] = (math.nan if v is None else v), (math.nan if a is None else a)
        if js is not None and js.position_limit is not None:
            lo[k], hi[k] = js.position_limit
    if not (np.isfinite(lo).any() or np.isfinite(hi).any()):
        return (vel, acc, None, None), problems
    return (vel, acc, lo, hi), problems
