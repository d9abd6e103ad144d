"""A loaded sweep: its axes and how cell ``i`` becomes one scenario mapping.

Cells are the Cartesian product of the axes in file order, the first axis outermost (as
nested loops); cell ``i`` is decoded from its index by mixed-radix arithmetic, so a sweep of a
million cells is never held in memory. The plan is small and picklable: it is what a worker
receives.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from shellguide.core.guards import MAX_TICKS
from shellguide.scenarios.overrides import apply_overrides
from shellguide.sweep.axes import Axis, MethodAxis, MethodChoice, product_size

__all__ = ["Cell", "SweepPlan", "deep_merge", "method_mapping"]


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``over`` merged into a copy of ``base``, mappings recursively, other values replaced."""
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def method_mapping(base: Mapping[str, Any], choice: MethodChoice) -> dict[str, Any]:
    """The scenario mapping with one method whose controller is folded into the base one.

    After this, ``controller.<field>`` overrides reach the method's controller even where
    the scenario's method entry set that field itself (the cell's value wins).
    """
    data = dict(base)
    data["controller"] = deep_merge(base.get("controller") or {}, choice.controller)
    entry: dict[str, Any] = {"name": choice.name}
    if choice.label is not None:
        entry["label"] = choice.label
    data["methods"] = [entry]
    return data


@dataclass(frozen=True)
class Cell:
    """One run of a sweep: its index, parameter columns, method and scenario mapping."""

    index: int
    params: dict[str, Any]
    method: str
    mapping: dict[str, Any]


@dataclass(frozen=True)
class SweepPlan:
    """A validated sweep (see :func:`shellguide.sweep.spec.load_sweep`).

    Attributes
    ----------
    name
        The sweep's name.
    sweep_file, scenario_file
        Absolute paths of the sweep file and of its base scenario.
    base
        The base scenario's raw mapping with the sweep's fixed ``set`` overrides applied.
    axes
        The axes in product order; exactly one is a :class:`MethodAxis`.
    digest
        SHA-256 over the sweep file, the scenario file and the robot file: ``--resume`` only
        continues a directory started from the same inputs.
    files
        ``(path, sha256)`` of the files a worker reads (the robot file, its URDF): a cluster's
        workers must see the same files at the same paths.
    max_ticks
        The most control ticks a cell may have (``--max-ticks``, as ``shellguide run``'s).
    """

    name: str
    sweep_file: str
    scenario_file: str
    base: dict[str, Any]
    axes: tuple[Axis, ...]
    digest: str
    files: tuple[tuple[str, str], ...] = ()
    max_ticks: int = MAX_TICKS

    @property
    def n_cells(self) -> int:
        """Number of cells (product of the axis sizes)."""
        return product_size(self.axes)

    @property
    def method_axis(self) -> MethodAxis:
        """The method axis."""
        return next(a for a in self.axes if isinstance(a, MethodAxis))

    @property
    def param_columns(self) -> list[str]:
        """Parameter column names, in axis order."""
        cols: list[str] = []
        for axis in self.axes:
            cols.extend(c for c in axis.columns(0) if c not in cols)
        return cols

    def digits(self, index: int) -> tuple[int, ...]:
        """Position of cell ``index`` on every axis (first axis outermost)."""
        if not 0 <= index < self.n_cells:
            raise IndexError(f"cell {index} out of range 0..{self.n_cells - 1}")
        out = []
        for axis in reversed(self.axes):
            index, k = divmod(index, len(axis))
            out.append(k)
        return tuple(reversed(out))

    def params(self, index: int) -> dict[str, Any]:
        """The parameter columns of cell ``index`` (without building its scenario)."""
        params: dict[str, Any] = {}
        for axis, k in zip(self.axes, self.digits(index), strict=True):
            params.update(axis.columns(k))
        return params

    def cell(self, index: int) -> Cell:
        """Cell ``index``: parameters, method and the scenario mapping it runs."""
        params: dict[str, Any] = {}
        overrides: list[tuple[str, Any]] = []
        choice: MethodChoice | None = None
        for axis, k in zip(self.axes, self.digits(index), strict=True):
            params.update(axis.columns(k))
            if isinstance(axis, MethodAxis):
                choice = axis.choices[k]
            else:
                overrides.extend(axis.overrides(k))
        assert choice is not None
        mapping = apply_overrides(method_mapping(self.base, choice), overrides)
        return Cell(index, params, choice.name, mapping)

    def cells(self, start: int = 0, stop: int | None = None) -> Iterator[Cell]:
        """Cells ``start..stop-1`` in index order."""
        for i in range(start, self.n_cells if stop is None else stop):
            yield self.cell(i)
