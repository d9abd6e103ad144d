"""Singularity-proximity scaling of the shell readings (MoveIt Servo's scheme).

For each pushed shell, ``kappa`` is the condition number of its task Jacobian
``W_i = S_i J_i R_i`` (eq. 23: the shell's DOF rows, its reacting joints' columns). The factor
is MoveIt Servo's::

    s(kappa) = 1                                            kappa <= lower
             = 1 - (kappa - lower) / (hard - lower)          lower < kappa < hard
             = 0                                            kappa >= hard

and it multiplies the shell's demanded link twist before the controller sees it, so the
controller's hard limits still hold exactly (MoveIt Servo scales the Cartesian command before
its inverse kinematics in the same way). Each part of the reading (translation, rotation)
demands ``gain * (|r| - deadband)`` along ``r / |r|``
(:func:`shellguide.tasks.shaping.deadband_ramp`),
so scaling the reading by ``s`` would cut the demand by more than ``s``; the scaler scales the
part's *excess* beyond its deadband instead (:func:`scale_demand`)::

    r' = r (d + s (|r| - d)) / |r|          |r| > d     (r' = r within the deadband)

after the controller's clamp to the shell's range, so the demanded twist is exactly ``s`` times
the unscaled one. ``r'`` is continuous in ``r`` (it tends to ``r`` at the deadband) and in ``s``;
within its ramp width the part's QP weight follows the scaled excess too.

With ``approach_only`` (MoveIt Servo's default behaviour) the factor applies in proportion to
how much the push moves toward the singularity: the joint motion the push asks for,
``d = W_i^+ t`` (eq. 21's pseudo-inverse), is probed by central differences of ``kappa`` over
``+-h d/|d|``; with the slope ``D`` (1/rad) the factor becomes ``1 - w (1 - s)``,
``w = clip(D / (hard - lower), 0, 1)``. A push away from the singularity (``D <= 0``) is not
slowed, so a person can always lead the robot out. ``w`` is invariant to the sign ambiguity
of the SVD and continuous in the reading.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from shellguide.model.kinematics import ShellKinematics, integrate, selected_reduced_jacobian
from shellguide.model.robot import Robot
from shellguide.model.shells import Shell

__all__ = ["SingularityScaler", "scale_demand", "scale_factor"]

Array = NDArray[np.float64]

#: Step of the central difference (rad).
PROBE_STEP = 1e-3


def scale_factor(kappa: float, lower: float, hard: float) -> float:
    """MoveIt Servo's linear factor between the two thresholds (``kappa`` may be inf)."""
    if kappa <= lower:
        return 1.0
    if not kappa < hard:
        return 0.0
    return 1.0 - (kappa - lower) / (hard - lower)


def scale_demand(reading: tuple[float, ...], s: float, shell: Shell) -> tuple[float, ...]:
    """``reading`` with each part's excess beyond its deadband scaled by ``s`` (see above).

    The translation part is first clamped to ``range_translation`` (on its norm) and the
    rotation part to ``range_rotation`` (per DOF), as the controller does, so that the demand
    the controller computes from the result is ``s`` times the one from ``reading``."""
    out = list(reading)
    parts = (
        (shell.translation_index, shell.deadband_translation, shell.range_translation, True),
        (shell.rotation_index, shell.deadband_rotation, shell.range_rotation, False),
    )
    for index, deadband, limit, on_norm in parts:
        if index.size == 0:
            continue
        part = np.array([out[i] for i in index])
        if on_norm:
            norm = float(np.linalg.norm(part))
            if norm > limit:
                part *= limit / norm
        else:
            np.clip(part, -limit, limit, out=part)
        norm = float(np.linalg.norm(part))
        if not norm > deadband:
            continue  # no demand to scale: the reading is left as it is
        part *= (deadband + s * (norm - deadband)) / norm
        for i, v in zip(index.tolist(), part.tolist(), strict=True):
            out[i] = v
    return tuple(out)


class SingularityScaler:
    """Scales each pushed shell's reading by its singularity factor.

    Parameters
    ----------
    robot
        The robot.
    lower, hard
        The two condition-number thresholds.
    approach_only
        Scale only in proportion to the push's approach to the singularity.
    """

    def __init__(self, robot: Robot, lower: float, hard: float, approach_only: bool) -> None:
        self.robot = robot
        self.lower, self.hard = lower, hard
        self.approach_only = approach_only
        self._kin = ShellKinematics(robot)
        self._probe = ShellKinematics(robot)
        self._gains: dict[str, Array] = {}
        for name, shell in robot.shells.items():
            self._gains[name] = np.array(
                [
                    shell.gain_rotation if d.startswith("r") else shell.gain_translation
                    for d in shell.dofs
                ]
            )
        #: Last factor and condition number per shell (1.0 / nan when not evaluated).
        self.factors: dict[str, float] = dict.fromkeys(robot.shells, 1.0)
        self.kappa: dict[str, float] = dict.fromkeys(robot.shells, math.nan)

    def scale(
        self, q: Array, readings: Mapping[str, tuple[float, ...] | None]
    ) -> dict[str, tuple[float, ...] | None]:
        """The readings with each shell's factor applied to its demand (:func:`scale_demand`;
        ``None`` and zero left alone)."""
        self._kin.update(q)
        out: dict[str, tuple[float, ...] | None] = {}
        for name, reading in readings.items():
            self.factors[name] = 1.0
            if reading is None or not any(reading) or not all(map(math.isfinite, reading)):
                out[name] = reading
                continue
            shell = self.robot.shells[name]
            W = selected_reduced_jacobian(self._kin.jacobians[name], shell)
            kappa = _condition(W)
            self.kappa[name] = kappa
            s = scale_factor(kappa, self.lower, self.hard)
            if s < 1.0 and self.approach_only:
                w = self._approach(q, name, W, np.asarray(reading))
                s = 1.0 - w * (1.0 - s)
            self.factors[name] = s
            out[name] = reading if s == 1.0 else scale_demand(reading, s, shell)
        return out

    def _approach(self, q: Array, name: str, W: Array, reading: Array) -> float:
        """``w`` in [0, 1]: how much the push moves toward the singularity."""
        shell = self.robot.shells[name]
        d, *_ = np.linalg.lstsq(W, self._gains[name] * reading, rcond=None)
        norm = float(np.linalg.norm(d))
        if not (norm > 0.0 and math.isfinite(norm)):
            return 1.0  # no usable direction: scale (the conservative choice)
        v = np.zeros(self.robot.nv)
        v[shell.reacting] = d * (PROBE_STEP / norm)
        k_plus = self._kappa_at(integrate(self.robot.model, q, v, 1.0), name)
        k_minus = self._kappa_at(integrate(self.robot.model, q, -v, 1.0), name)
        slope = (k_plus - k_minus) / (2.0 * PROBE_STEP)
        if math.isnan(slope):
            return 1.0
        return min(1.0, max(0.0, slope / (self.hard - self.lower)))

    def _kappa_at(self, q: Array, name: str) -> float:
        self._probe.update(np.asarray(q))
        shell = self.robot.shells[name]
        return _condition(selected_reduced_jacobian(self._probe.jacobians[name], shell))


def _condition(W: Array) -> float:
    """``sigma_max / sigma_min`` (inf when rank deficient)."""
    sv = np.linalg.svd(W, compute_uv=False)
    if sv.size == 0 or not np.all(np.isfinite(sv)):
        return math.inf
    smin = float(sv[-1])  # the smallest of the min(m, n) singular values, either shape
    return math.inf if smin <= 0.0 else float(sv[0]) / smin
