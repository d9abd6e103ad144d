"""The shell task: a shell's reading as a demanded link twist (eqs. 23-26, 28).

A shell gives two terms, its rotation and its translation (eqs. 24-26), because they have
different units and scales.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from shellguide.shells import Shell
from shellguide.tasks.base import Task, TaskTerm, TickContext

__all__ = ["ShellTask"]


class ShellTask(Task):
    """The task of one shell: a translation term and a rotation term (eqs. 24-26).

    The reading (shell displacement from neutral, shell frame) becomes a desired link twist
    ``t = gain * reading``. A part whose reading norm is within its deadband makes no demand
    (the term is inactive), unless the shell is configured as a hold task, in which case it asks
    the link to stay still along that part. A hold shell holds whether its reading is zero,
    ``None`` or left out of the readings (a non-finite or stale reading, which the gate turns
    into ``None``, holds too: holding still is the conservative answer).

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
        self.name = shell.name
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
        self._zeros = [0.0] * shell.n_dofs

    def deactivate(self) -> None:
        """Make no demand this tick (no reading, or a reading that could not be used)."""
        self.translation.active = False
        self.rotation.active = False

    def update(self, ctx: TickContext) -> None:
        """Refresh both terms from this shell's Jacobian and sanitised reading in ``ctx``."""
        self.update_from(ctx.jacobians[self.name], ctx.readings.get(self.name))

    def update_from(
        self, J_local: NDArray[np.float64], reading: NDArray[np.float64] | list[float] | None
    ) -> None:
        """Refresh both terms from the shell Jacobian (link frame) and a sanitised reading
        (an array, or a list of Python floats as the controller hands it over)."""
        s = self.shell
        if reading is None:
            if not s.hold:
                self.deactivate()
                return
            # A hold shell holds whatever way "not pushed" is spelled: absent, None or zeros.
            reading = self._zeros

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
