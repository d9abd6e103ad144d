"""Sweep axes: what one axis of a sweep varies and which scenario overrides each value makes.

Every axis has a ``name`` (its column in the result table), a number of values, and for
value ``k`` the parameter columns it records and the dotted-path overrides
(:mod:`shellguide.scenarios.overrides`) it applies to the scenario mapping. The method axis is
special:
it chooses which controller a cell runs (see :class:`MethodChoice`).
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "MAX_CHECKED",
    "Axis",
    "JointAxis",
    "MethodAxis",
    "MethodChoice",
    "PathAxis",
    "PoseAxis",
    "PushAxis",
    "VariantAxis",
    "column_value",
    "product_size",
    "values_to_check",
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
    values: Sequence[Any]

    def __len__(self) -> int:
        return len(self.values)

    @functools.cached_property
    def mixed_kinds(self) -> bool:
        """Whether the values mix kinds (numbers, text ...): computed once, not per cell."""
        if not isinstance(self.values, list | tuple):  # a lazy grid: numbers only
            return False
        return len({_kind(v) for v in self.values}) > 1

    def columns(self, k: int) -> dict[str, Any]:
        """Parameter columns of value ``k`` (JSON text when the values mix kinds)."""
        value = self.values[k]
        if self.mixed_kinds and not isinstance(value, str):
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
    """Random initial poses (column ``pose``: the pose's number) with every joint recorded.

    ``values`` is ``range(n)``; pose ``k`` is drawn when asked for, never all ``n`` at once (a
    10^12-pose axis is a few numbers): the ``k``-th row of ``default_rng(seed).uniform(lo,
    hi, size=(n, joints))``, reached by advancing the PCG64 stream ``k * joints`` draws.
    """

    joints: tuple[str, ...] = ()
    seed: int = 0
    lower: tuple[float, ...] = ()
    upper: tuple[float, ...] = ()

    def pose(self, k: int) -> tuple[float, ...]:
        """Pose ``k`` (one value per joint, uniform in ``[lower, upper)``)."""
        if not 0 <= k < len(self.values):
            raise IndexError(f"pose {k} out of range 0..{len(self.values) - 1}")
        bits = np.random.PCG64(self.seed)
        bits.advance(k * len(self.joints))
        row = np.random.Generator(bits).uniform(self.lower, self.upper, size=len(self.joints))
        return tuple(float(v) for v in row)

    def columns(self, k: int) -> dict[str, Any]:
        out: dict[str, Any] = {self.name: k}
        out.update({f"q0.{j}": v for j, v in zip(self.joints, self.pose(k), strict=True)})
        return out

    def overrides(self, k: int) -> list[Override]:
        return [("initial_q", list(self.pose(k)))]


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


#: Most values of one axis validated before any work (see :func:`values_to_check`).
MAX_CHECKED = 200


def values_to_check(axis: Axis) -> list[int]:
    """Positions of ``axis`` validated before any work: all of an axis of at most
    :data:`MAX_CHECKED` values; of a longer one both ends, its smallest and largest number
    and evenly spaced others (a value left unchecked that fails is its cells' error). Random
    poses are drawn inside the limits: the first is checked."""
    n = len(axis)
    if isinstance(axis, PoseAxis):
        return [0]
    if n <= MAX_CHECKED:
        return list(range(n))
    picks = {0, n - 1, *(round(i * (n - 1) / (MAX_CHECKED - 3)) for i in range(MAX_CHECKED - 3))}
    if isinstance(axis.values, list | tuple):  # an explicit list: its extremes too
        numbers = [
            (v, i)
            for i, v in enumerate(axis.values)
            if isinstance(v, int | float) and v is not True
        ]
        if numbers:
            picks |= {min(numbers)[1], max(numbers)[1]}
    return sorted(picks)


def product_size(axes: Sequence[Axis]) -> int:
    """Number of cells of the Cartesian product of ``axes``."""
    n = 1
    for a in axes:
        n *= len(a)
    return n
