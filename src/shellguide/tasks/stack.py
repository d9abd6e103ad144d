"""The stacked task terms the QP builds its objective from."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import overload

import numpy as np
from numpy.typing import NDArray

from shellguide.tasks.task import TaskTerm

__all__ = ["TermStack"]


class TermStack(Sequence[TaskTerm]):
    """The task terms with their Jacobians and targets stored as rows of one matrix.

    On construction the stack hands each term its rows of the stacked ``jacobian`` (M x nv)
    and ``target`` (M,) through :meth:`TaskTerm.bind` (values kept): a term updated in place
    updates the stack, and the QP builds ``H`` and ``g`` with two matrix products instead of
    one pair per term (:meth:`shellguide.solvers.qp.QPSolver.build`). This is part of the task
    protocol: terms are updated in place (``term.jacobian[...] = ...``), never rebound.

    Attributes
    ----------
    jacobian, target
        The stacked ``J`` and ``t``.
    row_sqrt_weight
        ``sqrt(w)`` of each row's term, 0 for inactive terms; refreshed by
        :meth:`refresh_weights`.
    """

    def __init__(self, terms: Sequence[TaskTerm]) -> None:
        if not terms:
            raise ValueError("a TermStack needs at least one task term")
        self.terms = tuple(terms)
        nv = self.terms[0].jacobian.shape[1]
        m = sum(t.target.shape[0] for t in self.terms)
        self.jacobian = np.zeros((m, nv))
        self.target = np.zeros(m)
        self.row_sqrt_weight = np.zeros(m)
        #: ``-sqrt(w)`` per row, and ``sqrt(w)`` as an (M x 1) column view for row scaling.
        self.row_negative_sqrt_weight = np.zeros(m)
        self.row_sqrt_weight_column = self.row_sqrt_weight[:, None]
        self._ranges: list[tuple[TaskTerm, int, int]] = []
        #: Per-row factors (``TaskTerm.row_scale``, 1 for terms without), bound like the rows.
        self._row_scale = np.ones(m)
        self._row_weight = np.zeros(m)  # term weight where active, else 0
        self._scaled = False
        start = 0
        for term in self.terms:
            if term.jacobian.shape[1] != nv:
                raise ValueError(
                    f"term {term.name!r} has {term.jacobian.shape[1]} columns, expected {nv}"
                )
            stop = start + term.target.shape[0]
            term.bind(self.jacobian[start:stop], self.target[start:stop])
            if term.row_scale is not None:
                view = self._row_scale[start:stop]
                view[...] = term.row_scale
                term.row_scale = view  # updated in place by the task from now on
                self._scaled = True
            self._ranges.append((term, start, stop))
            start = stop
        self._last = [-1.0] * len(self._ranges)

    def refresh_weights(self) -> NDArray[np.float64]:
        """Fill and return ``row_sqrt_weight`` from the terms' weights, ``row_scale`` and
        ``active`` flags (``sqrt(w c_i)`` per row, 0 for inactive terms)."""
        w = self.row_sqrt_weight
        base = self._row_weight
        last = self._last
        changed = False
        for k, (term, start, stop) in enumerate(self._ranges):
            value = term.weight if term.active else 0.0
            if value != last[k]:
                base[start:stop] = value
                last[k] = value
                changed = True
        if self._scaled:  # row factors change every tick: three vector operations
            np.multiply(base, self._row_scale, out=w)
            np.sqrt(w, out=w)
        elif changed:
            np.sqrt(base, out=w)
        else:
            return w
        np.negative(w, out=self.row_negative_sqrt_weight)
        return w

    def __len__(self) -> int:
        return len(self.terms)

    @overload
    def __getitem__(self, index: int) -> TaskTerm: ...

    @overload
    def __getitem__(self, index: slice) -> Sequence[TaskTerm]: ...

    def __getitem__(self, index: int | slice) -> TaskTerm | Sequence[TaskTerm]:
        return self.terms[index]

    def __iter__(self) -> Iterator[TaskTerm]:
        return iter(self.terms)
