"""Passive link shells: which DOFs they sense (S), which joints react (R), gains and range.

Twist convention
----------------
Inside shellguide every twist is ordered **[linear; angular]**, as in Pinocchio:
``[vx, vy, vz, wx, wy, wz]``. The paper orders ``t = [omega; p_dot]`` (eq. 2); functions that
speak the paper's language take ``convention="paper"`` and convert at that boundary only.

A shell's reading is a vector with one entry per DOF, in the order the shell lists its DOFs
(default ``[tx, ty, rz]``): the displacement of the shell from its neutral pose, expressed in
the shell frame (the link frame moved to the shell point, z along the link axis), in metres
and radians.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from shellguide.model.robot_file import ShellSpec

__all__ = ["DOF_ROWS", "WEIGHT_KEYS", "Shell", "reduction_matrix", "selection_matrix"]

#: The per-shell weights a controller's ``weights`` entry may set, in tuple order.
WEIGHT_KEYS: tuple[str, ...] = ("translation", "rotation", "along", "across", "axial")

#: Row of each DOF in a twist ordered [linear; angular] (shellguide's internal convention).
DOF_ROWS: dict[str, int] = {"tx": 0, "ty": 1, "tz": 2, "rx": 3, "ry": 4, "rz": 5}
_PAPER_ROWS: dict[str, int] = {"rx": 0, "ry": 1, "rz": 2, "tx": 3, "ty": 4, "tz": 5}


def selection_matrix(dofs: Sequence[str], convention: str = "internal") -> NDArray[np.float64]:
    """Selection matrix S of eq. 21 (``len(dofs) x 6``).

    Parameters
    ----------
    dofs
        DOF names among ``tx, ty, tz, rx, ry, rz``.
    convention
        ``"internal"`` for twists ordered [linear; angular] (Pinocchio), ``"paper"`` for the
        paper's [angular; linear] (eq. 2).
    """
    if convention not in ("internal", "paper"):
        raise ValueError(f"convention must be 'internal' or 'paper', got {convention!r}")
    rows = DOF_ROWS if convention == "internal" else _PAPER_ROWS
    S = np.zeros((len(dofs), 6))
    for i, d in enumerate(dofs):
        if d not in rows:
            raise ValueError(f"unknown DOF {d!r}; valid DOFs are {sorted(rows)}")
        S[i, rows[d]] = 1.0
    return S


def reduction_matrix(reacting: Sequence[int], nv: int) -> NDArray[np.float64]:
    """Reduction matrix R of eq. 22 (``nv x k``): column c is the unit vector of reacting[c]."""
    R = np.zeros((nv, len(reacting)))
    for c, j in enumerate(reacting):
        R[j, c] = 1.0
    return R


def _int_array(values: Sequence[int]) -> NDArray[np.intp]:
    return np.asarray(values, dtype=np.intp)


@dataclass(frozen=True, eq=False)
class Shell:
    """A shell mounted on a link, resolved against a robot model.

    Attributes
    ----------
    name, link
        The shell's name (the key of its reading) and the link it sits on.
    frame_id
        Pinocchio frame at the shell point, z along the link axis.
    point, axis
        Reference point and link axis in the link frame.
    dofs
        Sensed DOFs, in reading order; S of eq. 21 selects these rows.
    reacting
        Velocity indices of the joints that react to the shell (R of eq. 22).
    gain_translation, gain_rotation
        Reading-to-twist gains (1/s): desired link twist = gain * reading.
    range_translation, range_rotation
        Mechanical range: ``p_max`` (m) on the norm of the translation, and radians.
    deadband_translation, deadband_rotation
        Readings whose norm is within the deadband make no demand.
    hold
        If true, a reading within the deadband asks the link to stay still (a hold task)
        instead of making no demand.
    direct_rotation_joint
        Velocity index of the joint aligned with the shell's rotation axis (eq. 28), if any.
    weight_translation, weight_rotation
        Default QP weights of the two parts of the shell task.
    weight_along, weight_across
        Relative weights of the translation error along the demanded direction and across it
        (the QP's ``direction`` objective, docs/guidance.md).
    weight_axial
        QP weight of the shell point's velocity along the components the shell cannot sense
        (along the link axis for a ``tx, ty`` shell), while the shell is pushed.
    ramp_translation, ramp_rotation
        Width (m, rad) beyond the deadband over which a part's QP weight rises from 0 to
        full (0: a step at the deadband).
    stiffness_translation, stiffness_rotation, damping_translation, damping_rotation, mass
        The passive mechanism (N/m, N m/rad, N s/m, N m s/rad, kg): used only by the physics
        simulation (:mod:`shellguide.physics`).
    """

    name: str
    link: str
    frame_id: int
    point: NDArray[np.float64]
    axis: NDArray[np.float64]
    dofs: tuple[str, ...]
    reacting: NDArray[np.intp]
    gain_translation: float
    gain_rotation: float
    range_translation: float
    range_rotation: float
    deadband_translation: float
    deadband_rotation: float
    hold: bool
    direct_rotation_joint: int | None
    weight_translation: float
    weight_rotation: float
    weight_along: float
    weight_across: float
    weight_axial: float
    ramp_translation: float
    ramp_rotation: float
    stiffness_translation: float
    stiffness_rotation: float
    damping_translation: float
    damping_rotation: float
    mass: float
    #: Indices into the reading of its translational / rotational components.
    translation_index: NDArray[np.intp] = field(init=False)
    rotation_index: NDArray[np.intp] = field(init=False)
    #: Twist rows ([linear; angular]) selected by the translational / rotational DOFs.
    translation_rows: NDArray[np.intp] = field(init=False)
    rotation_rows: NDArray[np.intp] = field(init=False)

    def __post_init__(self) -> None:
        t_idx = [i for i, d in enumerate(self.dofs) if d.startswith("t")]
        r_idx = [i for i, d in enumerate(self.dofs) if d.startswith("r")]
        object.__setattr__(self, "translation_index", _int_array(t_idx))
        object.__setattr__(self, "rotation_index", _int_array(r_idx))
        object.__setattr__(
            self, "translation_rows", _int_array([DOF_ROWS[self.dofs[i]] for i in t_idx])
        )
        object.__setattr__(
            self, "rotation_rows", _int_array([DOF_ROWS[self.dofs[i]] for i in r_idx])
        )

    @classmethod
    def from_spec(
        cls,
        spec: ShellSpec,
        *,
        frame_id: int,
        point: NDArray[np.float64],
        axis: NDArray[np.float64],
        reacting: NDArray[np.intp],
        direct_rotation_joint: int | None,
    ) -> Shell:
        """The runtime shell of a robot file's ``spec`` (its defaults are the schema's, the
        only place they are written): every number and flag is the spec's field of the same
        name; the rest is what resolving the spec against the model gave."""
        resolved: dict[str, Any] = {
            "frame_id": frame_id,
            "point": point,
            "axis": axis,
            "reacting": reacting,
            "direct_rotation_joint": direct_rotation_joint,
            "dofs": tuple(spec.dofs),
        }
        copied: dict[str, Any] = {
            name: getattr(spec, name) for name in _SPEC_FIELDS if name not in resolved
        }
        return cls(**copied, **resolved)

    def resolved_weights(self, given: Mapping[str, float | None]) -> tuple[float, ...]:
        """``(translation, rotation, along, across, axial)``: ``given``'s weight where it sets
        one, this shell's (the robot file's) where it leaves it out or gives ``None`` (the
        one place a per-shell weight is resolved)."""
        own = (
            self.weight_translation,
            self.weight_rotation,
            self.weight_along,
            self.weight_across,
            self.weight_axial,
        )
        return tuple(
            o if given.get(k) is None else float(given[k] or 0.0)
            for o, k in zip(own, WEIGHT_KEYS, strict=True)
        )

    @property
    def n_dofs(self) -> int:
        """Number of sensed DOFs (length of a reading), the paper's ell_i."""
        return len(self.dofs)

    def selection_matrix(self, convention: str = "internal") -> NDArray[np.float64]:
        """S of eq. 21 for this shell."""
        return selection_matrix(self.dofs, convention)

    def reduction_matrix(self, nv: int) -> NDArray[np.float64]:
        """R of eq. 22 for this shell."""
        return reduction_matrix(self.reacting.tolist(), nv)


#: The fields a :class:`Shell` is constructed with (all but the derived index arrays).
_SPEC_FIELDS = tuple(f.name for f in fields(Shell) if f.init)
