"""Per-tick history that grows with the ticks actually simulated (issue 9, item 8).

A runner used to allocate every per-tick array for the scenario's whole ``n_ticks`` before
its first tick: a run stopped early (an exception, Ctrl-C, a physics divergence) had still
paid for all of it, and ``duration: 1e5`` asked for gigabytes up front. :class:`History`
starts small and doubles its capacity (never past ``limit``) when a tick needs a row that is
not there yet, so

* memory is proportional to the ticks simulated (at most twice what they need, exactly what
  they need when the run reaches ``limit``);
* only ``log2(ticks / initial)`` ticks allocate; every other tick's :meth:`History.reserve`
  is one comparison, and each row is copied about once on average (amortised O(1));
* the arrays a runner hands on are plain C-contiguous NumPy arrays (views ``[:ticks]`` of
  the buffers), so :class:`~shellguide.sim.runner.RunResult`, the report, the view and the
  physics code see the same arrays as before.

A runner keeps no reference to a buffer across ticks: it indexes the mappings
:meth:`History.column` and :meth:`History.group` return (``cols["q"][k] = q``,
``deflection[shell][k] = d``); :meth:`History.reserve` replaces the arrays inside those
mappings when it grows them.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import DTypeLike, NDArray

__all__ = ["INITIAL_TICKS", "History"]

#: Rows a history holds before it first grows: 1 s at 1 kHz, about 60 kB per
#: (nq + nv + 3 x shells) columns; a run of fewer ticks allocates only what it has.
INITIAL_TICKS = 1024


class History:
    """Growable per-tick arrays sharing one capacity.

    Parameters
    ----------
    limit
        Most rows ever needed (the scenario's tick count); the capacity never exceeds it.
    initial
        Capacity before the first growth (clipped to ``limit``).

    Examples
    --------
    >>> h = History(limit=10, initial=4)
    >>> cols = h.column("q", (2,))
    >>> for k in range(6):
    ...     h.reserve(k)
    ...     cols["q"][k] = (k, -k)
    >>> h.capacity
    8
    >>> h.trim(6)
    >>> cols["q"].shape
    (6, 2)
    """

    def __init__(self, limit: int, initial: int = INITIAL_TICKS) -> None:
        if limit < 0:
            raise ValueError(f"History: limit must be >= 0, got {limit}")
        if initial < 1:
            raise ValueError(f"History: initial must be >= 1, got {initial}")
        self.limit = int(limit)
        self.capacity = min(int(initial), self.limit)
        # every (mapping, key) the history owns, with its fill value (None: np.empty)
        self._slots: list[tuple[dict[str, NDArray[Any]], str, float | int | None]] = []
        self.columns: dict[str, NDArray[Any]] = {}

    def _new(
        self, shape: tuple[int, ...], dtype: DTypeLike, fill: float | int | None, rows: int
    ) -> NDArray[Any]:
        if fill is None:
            return np.empty((rows, *shape), dtype=dtype)
        if fill == 0:
            return np.zeros((rows, *shape), dtype=dtype)
        return np.full((rows, *shape), fill, dtype=dtype)

    def _add(
        self,
        target: dict[str, NDArray[Any]],
        key: str,
        shape: tuple[int, ...],
        dtype: DTypeLike,
        fill: float | int | None,
    ) -> None:
        if key in target:
            raise ValueError(f"History: {key!r} is already a series of this history")
        target[key] = self._new(shape, dtype, fill, self.capacity)
        self._slots.append((target, key, fill))

    def column(
        self,
        name: str,
        shape: tuple[int, ...] = (),
        dtype: DTypeLike = np.float64,
        fill: float | int | None = None,
    ) -> dict[str, NDArray[Any]]:
        """Add the series ``name`` (rows of ``shape``) to :attr:`columns` and return it.

        ``fill=None`` leaves new rows uninitialised (``np.empty``: the runner writes every
        row); a number fills them (``0``: ``np.zeros``, for series a tick accumulates into).
        """
        self._add(self.columns, name, shape, dtype, fill)
        return self.columns

    def group(
        self,
        keys: Iterable[str] | Mapping[str, tuple[int, ...]],
        dtype: DTypeLike = np.float64,
        fill: float | int | None = None,
    ) -> dict[str, NDArray[Any]]:
        """A new mapping key -> series, one per key (e.g. per shell), kept current on growth.

        ``keys`` is either the keys (scalar rows) or a mapping key -> row shape.
        """
        shapes = dict(keys) if isinstance(keys, Mapping) else {k: () for k in keys}
        out: dict[str, NDArray[Any]] = {}
        for key, shape in shapes.items():
            self._add(out, key, tuple(shape), dtype, fill)
        return out

    def row_bytes(self) -> int:
        """Bytes one row takes over all series."""
        return sum(
            target[key].dtype.itemsize * _size(target[key]) for target, key, _ in self._slots
        )

    def check_fits(self, extra_row_bytes: int = 0) -> None:
        """Raise :class:`MemoryError` if ``limit`` rows can never fit in this machine's memory.

        The history is held in memory until the run ends, so a run whose full history (plus
        ``extra_row_bytes`` per row held elsewhere, e.g. per-tick lists) exceeds the physical
        memory would fail only after hours; this refuses it before the first tick. A run that
        fits physically but not in the memory free at the time still fails when it grows.
        """
        total = _physical_memory()
        need = self.limit * (self.row_bytes() + extra_row_bytes)
        if total is not None and need > total:
            raise MemoryError(
                f"the history of {self.limit} ticks needs {need / 1e9:.3g} GB, more than this "
                f"machine's {total / 1e9:.3g} GB of memory (lower duration / dt)"
            )

    def reserve(self, k: int) -> None:
        """Make row ``k`` writable in every series (grows by doubling, up to ``limit``)."""
        if k < self.capacity:
            return
        if k >= self.limit:
            raise IndexError(f"History: row {k} is past the limit of {self.limit} rows")
        capacity = max(self.capacity, 1)
        while capacity <= k:
            capacity *= 2
        self._resize(min(capacity, self.limit))

    def _resize(self, capacity: int) -> None:
        keep = min(self.capacity, capacity)
        for target, key, fill in self._slots:
            old = target[key]
            new = self._new(old.shape[1:], old.dtype, fill, capacity)
            new[:keep] = old[:keep]
            target[key] = new
        self.capacity = capacity

    def trim(self, rows: int) -> None:
        """Cut every series to its first ``rows`` rows (views: no copy)."""
        if not 0 <= rows <= self.capacity:
            raise ValueError(f"History: cannot trim to {rows} rows (capacity {self.capacity})")
        if rows == self.capacity:
            return  # a run that reached its limit keeps the buffers themselves
        for target, key, _ in self._slots:
            target[key] = target[key][:rows]
        self.capacity = rows


def _size(array: NDArray[Any]) -> int:
    """Elements per row of a series."""
    return int(np.prod(array.shape[1:], dtype=np.int64))


def _physical_memory() -> int | None:
    """This machine's physical memory in bytes (``None`` where the OS does not say)."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None
