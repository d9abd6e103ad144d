"""Sweep axes: what one axis of a sweep varies and which scenario overrides each value makes.

Every axis has a ``name`` (its column in the result table), a number of values, and for
value ``k`` the parameter columns it records and the dotted-path overrides
(:mod:`shellguide.overrides`) it applies to the scenario mapping. The method axis is special:
it chooses which controller a cell runs (see :class:`MethodChoice`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "Axis",
    "JointAxis",
    "MethodAxis",
    "MethodChoice",
    "PathAxis",
    "PoseAxis",
    "PushAxis",
    "VariantAxis",
    "column_value",
]

Override = tuple[str, Any]


def column_value(value: Any) -> Any:
    """A value as stored in a parameter column: scalars as they are, others as JSON text."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return json.dumps(value, sort_keys=True)


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int | float):
        return "number"
    return "str" if isinstance(value, str) else "other"


@dataclass(frozen=True)
class Axis:
    """Base: ``values`` are what the column records, one per position on the axis."""

    name: str
    values: tuple[Any, ...]

    def __len__(self) -> int:
        return len(self.values)

    def columns(self, k: int) -> dict[str, Any]:
        """Parameter columns of value ``k`` (JSON text when the values mix kinds)."""
        kinds = {_kind(v) for v in self.values}
        value = self.values[k]
        if len(kinds) > 1 and not isinstance(value, str):
            return {self.name: json.dumps(value, sort_keys=True)}
        return {self.name: column_value(value)}

    def overrides(self, k: int) -> list[Override]:
        """Dotted-path overrides of value ``k`` (none by default)."""
        return []


@dataclass(frozen=True)
class PathAxis(Axis):
    """Any scenario or controller field by dotted path (``controller.damping``)."""

    def overrides(self, k: int) -> list[Override]:
        return [(self.name, self.values[k])]


@dataclass(frozen=True)
class MethodChoice:
    """One method a cell may run.

    ``controller`` is the scenario method's own controller mapping (merged over the base
    controller), or ``{"solver": name}`` for a strategy of the registry the scenario does not
    list.
    """

    name: str
    label: str | None
    controller: dict[str, Any]


@dataclass(frozen=True)
class MethodAxis(Axis):
    """The methods to run (column ``method``); ``skipped``: optional ones not registered."""

    choices: tuple[MethodChoice, ...] = ()
    skipped: tuple[str, ...] = ()


@dataclass(frozen=True)
class JointAxis(Axis):
    """One joint's initial angle on a grid (column ``q0.<joint>``); other joints unchanged."""

    joint_index: int = 0

    def overrides(self, k: int) -> list[Override]:
        return [(f"initial_q.{self.joint_index}", self.values[k])]


@dataclass(frozen=True)
class PoseAxis(Axis):
    """Random initial poses (column ``pose``: the pose's number) with every joint recorded."""

    joints: tuple[str, ...] = ()
    poses: tuple[tuple[float, ...], ...] = ()

    def columns(self, k: int) -> dict[str, Any]:
        out: dict[str, Any] = {self.name: k}
        out.update({f"q0.{j}": v for j, v in zip(self.joints, self.poses[k], strict=True)})
        return out

    def overrides(self, k: int) -> list[Override]:
        return [("initial_q", list(self.poses[k]))]


@dataclass(frozen=True)
class PushAxis(Axis):
    """Push direction on the shell's plane (column ``push_deg``): ``u_d = [cos a, sin a, 0]``.

    The angle ``a`` is measured in the shell frame from its x axis towards its y axis, in the
    plane perpendicular to the link axis (the plane eq. 30's ``u_d`` must lie in).
    """

    input_index: int = 0
    shell: str = ""

    def overrides(self, k: int) -> list[Override]:
        a = math.radians(float(self.values[k]))
        return [(f"inputs.{self.input_index}.direction", [math.cos(a), math.sin(a), 0.0])]


@dataclass(frozen=True)
class VariantAxis(Axis):
    """Named sets of overrides, e.g. the trajectories of Table 3 (column: the set's name)."""

    sets: tuple[tuple[Override, ...], ...] = field(default_factory=tuple)

    def overrides(self, k: int) -> list[Override]:
        return list(self.sets[k])


def product_size(axes: Sequence[Axis]) -> int:
    """Number of cells of the Cartesian product of ``axes``."""
    n = 1
    for a in axes:
        n *= len(a)
    return n
