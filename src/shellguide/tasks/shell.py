"""The shell task: a shell's reading as a demanded link twist (eqs. 23-26, 28).

A shell gives two terms, its rotation and its translation (eqs. 24-26), because they have
different units and scales; how a reading becomes a continuous demand is in
:mod:`shellguide.tasks.shaping` and docs/guidance.md.
"""

from __future__ import annotations

import math
import warnings
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from shellguide.model.shells import Shell
from shellguide.tasks.shaping import along_across_rows, deadband_ramp
from shellguide.tasks.task import Task, TaskTerm, TickContext

__all__ = ["ShellTask"]


class ShellTask(Task):
    """The task of one shell: a translation term and a rotation term (eqs. 24-26).

    The reading (shell displacement from neutral, shell frame) becomes a desired link twist.
    Each part (translation, rotation) asks ``gain * (|r| - deadband) r / |r|`` beyond its
    deadband and nothing within it, so the demand is a continuous function of the reading;
    its QP weight rises smoothly from 0 at the deadband to full weight ``ramp`` beyond it
    (:func:`shellguide.tasks.shaping.deadband_ramp`), so no term switches on or off. A shell
    configured as a hold task keeps full weight within its deadband (the link stays still).

    With ``objective="direction"`` (the QP's default) the translation rows are turned into
    the demanded direction ``d`` and its normal, and weighted ``weight_along`` and
    ``weight_across`` (times the translation weight): when the box binds, the QP slows the
    link down along the push rather than turning it (docs/guidance.md). The closed forms are
    invariant under this rotation of rows and ignore the weights.
    A hold shell holds whether its reading is zero, ``None`` or left out of the readings (a
    non-finite or stale reading, which the gate turns into ``None``, holds too: holding still
    is the conservative answer).

    Parameters
    ----------
    shell
        The shell.
    nv
        Number of joint velocities.
    weight_translation, weight_rotation, weight_along, weight_across
        QP weights (default: the shell's configured weights).
    objective
        ``"direction"`` (along/across split) or ``"least_squares"`` (isotropic rows).
    direct_rotation
        Map the rotational reading straight to the shell's aligned joint, eq. 28:
        ``qdot_j = eta * r``; the translation then reacts with the preceding joints only.
    direct_rotation_gain
        ``eta`` of eq. 28 (1/s); default: the shell's rotation gain.

    Attributes
    ----------
    translation_ramp
        This tick's translation weight factor in ``[0, 1]`` (1 for a held shell within its
        deadband); the axial task (:class:`~shellguide.tasks.AxialTask`) follows it.
    """

    def __init__(
        self,
        shell: Shell,
        nv: int,
        *,
        weight_translation: float | None = None,
        weight_rotation: float | None = None,
        weight_along: float | None = None,
        weight_across: float | None = None,
        objective: Literal["direction", "least_squares"] = "least_squares",
        direct_rotation: bool = False,
        direct_rotation_gain: float | None = None,
    ) -> None:
        if objective not in ("direction", "least_squares"):
            raise ValueError(f"objective must be 'direction' or 'least_squares', got {objective!r}")
        self.shell = shell
        self.name = shell.name
        given = {
            "translation": weight_translation,
            "rotation": weight_rotation,
            "along": weight_along,
            "across": weight_across,
        }
        w_t, w_r, along, across, _ = shell.resolved_weights(given)
        self.direct_rotation = bool(direct_rotation) and shell.direct_rotation_joint is not None
        if direct_rotation and shell.direct_rotation_joint is None:
            warnings.warn(
                f"shell {shell.name!r}: no joint turns it about its axis (none within "
                "loading.DIRECT_ROTATION_ANGLE, docs/urdf.md): direct_rotations keeps its rotation "
                "task; name one with direct_rotation_joint",
                UserWarning,
                stacklevel=2,
            )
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
        m_t = len(shell.translation_rows)
        self.translation = TaskTerm(f"{shell.name}.translation", m_t, nv, reacting_t, w_t)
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
        self.translation.row_scale = np.zeros(m_t)
        self.rotation.row_scale = np.zeros(len(shell.rotation_rows))
        # Direction split only for the usual two in-plane translations.
        self.split = objective == "direction" and m_t == 2
        self._row_weights = (along, across) if self.split else (1.0,) * m_t
        self._hold = 1.0 if shell.hold else 0.0
        self._raw_t = np.zeros((m_t, nv))  # unrotated rows (the split rotates them)
        self._rotation_buffer = np.zeros((2, 2))
        self._copy_t = _BlockCopy(shell.translation_rows, self.translation.reacting)
        self._copy_r = _BlockCopy(shell.rotation_rows, self.rotation.reacting)
        self._t_index = tuple(int(i) for i in shell.translation_index)
        self._r_index = tuple(int(i) for i in shell.rotation_index)
        self.terms = (self.rotation, self.translation)
        self.translation_ramp = 0.0
        self._zeros = [0.0] * shell.n_dofs

    def deactivate(self) -> None:
        """Make no demand this tick (no reading, or a reading that could not be used)."""
        self.translation.active = False
        self.rotation.active = False
        self.translation_ramp = 0.0

    def update(self, ctx: TickContext) -> None:
        """Refresh both terms from this shell's Jacobian and sanitised reading in ``ctx``."""
        self.update_from(ctx.jacobians[self.name], ctx.readings.get(self.name))

    def update_from(
        self, J_local: NDArray[np.float64], reading: NDArray[np.float64] | list[float] | None
    ) -> None:
        """Refresh both terms from the shell Jacobian (link frame) and a sanitised reading
        (an array, or a list of Python floats as the controller hands it over)."""
        if reading is None:
            if not self.shell.hold:
                self.deactivate()
                return
            # A hold shell holds whatever way "not pushed" is spelled: absent, None or zeros.
            reading = self._zeros
        # Python floats: a reading has a handful of entries, where NumPy calls cost more.
        values = reading if isinstance(reading, list) else reading.tolist()
        if self._t_index:
            self.translation_ramp = self._translation(values, J_local)
        if self._r_index:
            self._rotation(values, J_local)

    def _translation(self, values: list[float], J_local: NDArray[np.float64]) -> float:
        """The translation part (eq. 26); returns its weight factor."""
        s, term, index = self.shell, self.translation, self._t_index
        norm = _norm(values, index)
        excess, ramp = deadband_ramp(norm, s.deadband_translation, s.ramp_translation)
        hold = self._hold
        term.active = excess > 0.0 or hold > 0.0
        if not term.active:
            return 0.0
        factor = hold + ramp * (1.0 - hold)
        scale = term.row_scale
        assert scale is not None
        for k, w in enumerate(self._row_weights):
            scale[k] = hold + ramp * (w - hold)
        target = term.target
        if excess == 0.0:  # a held shell within its deadband: stay still, isotropic
            self._copy_t(J_local, term.jacobian)
            target[:] = 0.0
            return factor
        speed = s.gain_translation * excess
        if self.split:
            raw = self._raw_t
            self._copy_t(J_local, raw)
            dx, dy = values[index[0]] / norm, values[index[1]] / norm
            along_across_rows(raw, (dx, dy), term.jacobian, self._rotation_buffer)
            target[0], target[1] = speed, 0.0
            return factor
        self._copy_t(J_local, term.jacobian)
        for k, i in enumerate(index):
            target[k] = values[i] * (speed / norm)
        return factor

    def _rotation(self, values: list[float], J_local: NDArray[np.float64]) -> None:
        """The rotation part (eq. 25, or eq. 28's direct assignment)."""
        s, term, index = self.shell, self.rotation, self._r_index
        norm = _norm(values, index)
        excess, ramp = deadband_ramp(norm, s.deadband_rotation, s.ramp_rotation)
        hold = self._hold
        term.active = excess > 0.0 or hold > 0.0
        if not term.active:
            return
        scale = term.row_scale
        assert scale is not None
        factor = hold + ramp * (1.0 - hold)
        for k in range(len(index)):  # (item assignment: a slice fill costs more here)
            scale[k] = factor
        if not self.direct_rotation:
            self._copy_r(J_local, term.jacobian)
        gain = (self.eta if self.direct_rotation else s.gain_rotation) * excess
        target = term.target
        for k, i in enumerate(index):
            target[k] = values[i] * (gain / norm) if excess > 0.0 else 0.0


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
