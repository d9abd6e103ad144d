"""The cells still to run, decoded lazily: a 10^9-cell sweep never lists them in memory.

:class:`Todo` holds only the sorted cells already on disk; it iterates the others in index
order and cuts them into chunks of consecutive cells (issue 21 item 9: the list of a
10^9-cell sweep took 7.4 GB).
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

__all__ = ["Todo", "iter_chunks"]


def iter_chunks(todo: Iterable[int], size: int) -> Iterator[list[int]]:
    """``todo`` (ascending) cut into chunks of at most ``size`` consecutive cells, lazily."""
    chunk: list[int] = []
    for i in todo:
        if chunk and (len(chunk) >= size or chunk[-1] != i - 1):
            yield chunk
            chunk = []
        chunk.append(i)
    if chunk:
        yield chunk


@dataclass(frozen=True)
class Todo:
    """Cells ``0..n_cells-1`` not in ``done`` (the sorted cells on disk)."""

    n_cells: int
    done: tuple[int, ...] = ()

    @classmethod
    def of(cls, n_cells: int, done: Iterable[int]) -> Todo:
        """The cells of ``range(n_cells)`` missing from ``done`` (others in it are ignored)."""
        return cls(n_cells, tuple(sorted({i for i in done if 0 <= i < n_cells})))

    def __len__(self) -> int:
        return self.n_cells - len(self.done)

    def __bool__(self) -> bool:
        return len(self) > 0

    def __iter__(self) -> Iterator[int]:
        start = 0
        for d in (*self.done, self.n_cells):
            yield from range(start, d)
            start = d + 1

    def __contains__(self, index: object) -> bool:
        if not isinstance(index, int) or not 0 <= index < self.n_cells:
            return False
        k = bisect.bisect_left(self.done, index)
        return not (k < len(self.done) and self.done[k] == index)

    def chunks(self, size: int) -> Iterator[list[int]]:
        """Chunks of at most ``size`` consecutive cells, in index order."""
        return iter_chunks(self, size)
