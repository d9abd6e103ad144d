"""Tasks: the least-squares terms that the QP and the closed-form strategies share.

A task term asks ``J qdot = t`` over its reacting joints with a weight ``w``. The QP adds
``w ||J qdot - t||^2`` to its objective (:meth:`TaskTerm.compute_qp_objective`); the closed-form
strategies solve each term on its own with ``J`` restricted to the reacting joints and sum the
solutions (eq. 27). A shell gives two terms, its rotation and its translation (eqs. 24-26),
because they have different units and scales.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import overload

import numpy as np
from numpy.typing import NDArray

from shellguide.shells import Shell

__all__ = ["PostureTask", "ShellTask", "TaskTerm", "TermStack"]


class TaskTerm:
    """One weighted least-squares term ``w ||J qdot - t||^2``.

    Attributes
    ----------
    name
        ``"<shell>.translation"``, ``"<shell>.rotation"`` or ``"posture"``.
    jacobian
        ``J`` (m x nv). Columns of joints that do not react are zero (``J R R^T``, eq. 22).
    target
        ``t`` (m,), the desired selected twist (eq. 23) or joint velocity.
    weight
        ``w >= 0``.
    reacting
        Velocity indices of the joints this term may move (R of eq. 22).
    active
        Whether the term makes a demand this tick. An inactive term is left out of both the QP
        and the closed-form sum.
    direct
        The term is a joint-velocity assignment (``J`` selects joints): closed-form strategies
        assign ``t`` instead of inverting (direct rotations, eq. 28).
    qp_only
        The closed-form strategies ignore this term (the posture task).
    """

    __slots__ = ("active", "direct", "jacobian", "name", "qp_only", "reacting", "target", "weight")

    def __init__(
        self,
        name: str,
        m: int,
        nv: int,
        reacting: Sequence[int] | NDArray[np.intp],
        weight: float,
        *,
        direct: bool = False,
        qp_only: bool = False,
    ) -> None:
        self.name = name
        self.jacobian = np.zeros((m, nv))
        self.target = np.zeros(m)
        self.weight = float(weight)
        self.reacting = np.asarray(reacting, dtype=np.intp)
        self.active = False
        self.direct = direct
        self.qp_only = qp_only

    def compute_error(self) -> NDArray[np.float64]:
        """The target ``t`` (the demanded selected twist)."""
        return self.target

    def compute_jacobian(self) -> NDArray[np.float64]:
        """The term's Jacobian ``J`` (full width, non-reacting columns zero)."""
        return self.jacobian

    def reduced_jacobian(self) -> NDArray[np.float64]:
        """``J R`` (m x k): only the reacting joints' columns (``W`` of eq. 23)."""
        return self.jacobian[:, self.reacting]

    def compute_qp_objective(self, H: NDArray[np.float64], g: NDArray[np.float64]) -> None:
        """Add ``w J^T J`` to ``H`` and ``-w J^T t`` to ``g`` in place (if active).

        With the QP written as ``min 1/2 x^T H x + g^T x``, this is ``w ||J x - t||^2`` up to a
        constant and a factor 2 common to every term.
        """
        if not self.active or self.weight == 0.0:
            return
        J = self.jacobian
        H += self.weight * (J.T @ J)
        g -= self.weight * (J.T @ self.target)


class ShellTask:
    """The task of one shell: a translation term and a rotation term (eqs. 24-26).

    The reading (shell displacement from neutral, shell frame) becomes a desired link twist
    ``t = gain * reading``. A part whose reading norm is within its deadband makes no demand
    (the term is inactive), unless the shell is configured as a hold task, in which case it asks
    the link to stay still along that part.

    Parameters
    ----------
    shell
        The shell.
    nv
        Number of joint velocities.
    weight_translation, weight_rotation
        QP weights of the two terms (default: the shell's configured weights).
    direct_rotation
        Map the rotational reading straight to the shell's aligned joint, eq. 28:
        ``qdot_j = eta * r``; the translation then reacts with the preceding joints only.
    direct_rotation_gain
        ``eta`` of eq. 28 (1/s); default: the shell's rotation gain.
    """

    def __init__(
        self,
        shell: Shell,
        nv: int,
        *,
        weight_translation: float | None = None,
        weight_rotation: float | None = None,
        direct_rotation: bool = False,
        direct_rotation_gain: float | None = None,
    ) -> None:
        self.shell = shell
        w_t = shell.weight_translation if weight_translation is None else weight_translation
        w_r = shell.weight_rotation if weight_rotation is None else weight_rotation
        self.direct_rotation = bool(direct_rotation) and shell.direct_rotation_joint is not None
        rotations = [d for d in shell.dofs if d.startswith("r")]
        if self.direct_rotation and rotations != ["rz"]:
            raise ValueError(
                f"direct_rotations (eq. 28) maps a rotation about the link axis (rz) to one joint; "
                f"shell {shell.name!r} senses rotations {rotations}"
            )
        self.eta = shell.gain_rotation if direct_rotation_gain is None else direct_rotation_gain
        reacting_t = shell.reacting
        if self.direct_rotation:
            reacting_t = np.array(
                [j for j in shell.reacting if j != shell.direct_rotation_joint], dtype=np.intp
            )
        self.translation = TaskTerm(
            f"{shell.name}.translation", len(shell.translation_rows), nv, reacting_t, w_t
        )
        if self.direct_rotation:
            assert shell.direct_rotation_joint is not None
            j = shell.direct_rotation_joint
            self.rotation = TaskTerm(
                f"{shell.name}.rotation", len(shell.rotation_rows), nv, [j], w_r, direct=True
            )
            self.rotation.jacobian[:, j] = 1.0
        else:
            self.rotation = TaskTerm(
                f"{shell.name}.rotation", len(shell.rotation_rows), nv, shell.reacting, w_r
            )
        self._copy_t = _BlockCopy(shell.translation_rows, self.translation.reacting)
        self._copy_r = _BlockCopy(shell.rotation_rows, self.rotation.reacting)
        self._t_index = tuple(int(i) for i in shell.translation_index)
        self._r_index = tuple(int(i) for i in shell.rotation_index)
        self.terms = (self.rotation, self.translation)

    def deactivate(self) -> None:
        """Make no demand this tick (no reading, or a reading that could not be used)."""
        self.translation.active = False
        self.rotation.active = False

    def update(
        self, J_local: NDArray[np.float64], reading: NDArray[np.float64] | list[float] | None
    ) -> None:
        """Refresh both terms from the shell Jacobian (link frame) and a sanitised reading
        (an array, or already a list of Python floats as the controller hands it over)."""
        s = self.shell
        if reading is None:
            self.deactivate()
            return
        # Python floats: a reading has a handful of entries, where NumPy calls cost more.
        values = reading if isinstance(reading, list) else reading.tolist()
        if self._t_index:
            self._refresh(
                self.translation,
                self._copy_t,
                values,
                self._t_index,
                s.deadband_translation,
                s.gain_translation,
                J_local,
            )
        if self._r_index:
            copy = None if self.direct_rotation else self._copy_r
            gain = self.eta if self.direct_rotation else s.gain_rotation
            self._refresh(
                self.rotation, copy, values, self._r_index, s.deadband_rotation, gain, J_local
            )

    def _refresh(
        self,
        term: TaskTerm,
        copy: _BlockCopy | None,
        values: list[float],
        index: tuple[int, ...],
        deadband: float,
        gain: float,
        J_local: NDArray[np.float64],
    ) -> None:
        """One part (eqs. 25/26): active if pushed beyond its deadband (or held), Jacobian
        rows copied from ``J_local`` (unless a direct term), target ``gain * reading``."""
        pushed = _norm(values, index) > deadband
        term.active = pushed or self.shell.hold
        if not term.active:
            return
        if copy is not None:
            copy(J_local, term.jacobian)
        if not pushed:
            gain = 0.0
        target = term.target
        for k, i in enumerate(index):
            target[k] = values[i] * gain


def _norm(values: list[float], index: tuple[int, ...]) -> float:
    """Euclidean norm of ``values[index]`` on Python floats."""
    total = 0.0
    for i in index:
        v = values[i]
        total += v * v
    return math.sqrt(total)


_Index = (
    tuple[slice, slice] | tuple[NDArray[np.intp], NDArray[np.intp]] | tuple[slice, NDArray[np.intp]]
)


def _contiguous(index: NDArray[np.intp]) -> slice | None:
    """``index`` as a slice if it is a run of consecutive integers, else ``None``."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + int(index.size))
    return None


class _BlockCopy:
    """Copies ``J_local[rows][:, cols]`` into a term Jacobian's reacting columns.

    With consecutive rows and columns (the usual serial chain) the copy goes between cached
    slice views (no fancy-indexing temporaries; the views stay valid while both arrays do);
    otherwise through ``np.ix_``.
    """

    __slots__ = ("_dst", "_src", "_views", "contiguous")

    def __init__(self, rows: NDArray[np.intp], cols: NDArray[np.intp]) -> None:
        row_slice, col_slice = _contiguous(rows), _contiguous(cols)
        self.contiguous = row_slice is not None and col_slice is not None
        self._src: _Index
        self._dst: _Index
        if row_slice is not None and col_slice is not None:
            self._src, self._dst = (row_slice, col_slice), (slice(None), col_slice)
        else:
            ix = np.ix_(rows, cols)
            self._src, self._dst = (ix[0], ix[1]), (slice(None), cols)
        self._views: tuple[NDArray[np.float64], ...] | None = None

    def __call__(self, J_local: NDArray[np.float64], dst: NDArray[np.float64]) -> None:
        if not self.contiguous:
            dst[self._dst] = J_local[self._src]
            return
        views = self._views
        if views is None or views[0] is not J_local or views[1] is not dst:
            views = self._views = (J_local, dst, J_local[self._src], dst[self._dst])
        np.copyto(views[3], views[2])


class PostureTask(TaskTerm):
    """Low-weight joint-space regularisation towards a reference posture (QP only).

    Term ``w ||qdot - k (q_ref - q)||^2``: with a small ``w`` it uses redundancy to drift back to
    ``q_ref`` without disturbing the shell tasks.
    """

    def __init__(self, nv: int, weight: float, gain: float, reference: NDArray[np.float64]) -> None:
        super().__init__("posture", nv, nv, np.arange(nv), weight, qp_only=True)
        self.jacobian[:] = np.eye(nv)
        self.gain = float(gain)
        self.reference = np.asarray(reference, dtype=np.float64).copy()

    def update(self, q: NDArray[np.float64]) -> None:
        """Refresh the target from the current configuration."""
        self.active = self.weight > 0.0
        np.subtract(self.reference, q, out=self.target)
        self.target *= self.gain


class TermStack(Sequence[TaskTerm]):
    """The task terms with their Jacobians and targets stored as rows of one matrix.

    On construction, each term's ``jacobian`` and ``target`` are rebound to row views of the
    stacked ``jacobian`` (M x nv) and ``target`` (M,) (their values kept): a term updated in
    place updates the stack, and the QP builds ``H`` and ``g`` with two matrix products instead
    of one pair per term (:meth:`shellguide.solvers.qp.QPSolver.build`). It is a sequence of the
    terms, so it can be passed wherever a list of terms is expected. Terms must be updated in
    place from then on (``term.jacobian[...] = ...``), never rebound.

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
        start = 0
        for term in self.terms:
            if term.jacobian.shape[1] != nv:
                raise ValueError(
                    f"term {term.name!r} has {term.jacobian.shape[1]} columns, expected {nv}"
                )
            stop = start + term.target.shape[0]
            self.jacobian[start:stop] = term.jacobian
            self.target[start:stop] = term.target
            term.jacobian = self.jacobian[start:stop]
            term.target = self.target[start:stop]
            self._ranges.append((term, start, stop))
            start = stop
        self._last = [-1.0] * len(self._ranges)

    def refresh_weights(self) -> NDArray[np.float64]:
        """Fill and return ``row_sqrt_weight`` from the terms' weights and ``active`` flags."""
        w = self.row_sqrt_weight
        last = self._last
        for k, (term, start, stop) in enumerate(self._ranges):
            value = math.sqrt(term.weight) if term.active else 0.0
            if value != last[k]:
                w[start:stop] = value
                self.row_negative_sqrt_weight[start:stop] = -value
                last[k] = value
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
