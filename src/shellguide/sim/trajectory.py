"""A person moving shells: the quasi-Cartesian procedure of section 6.2 (eqs. 30-33).

Each tick ``t_{k-1} -> t_k``:

1. the hand moves each driven shell in the world by ``d(t_k) - d(t_{k-1})`` along
   ``Q_l u_d`` (eqs. 32/33), ``Q_l`` being the shell frame's current orientation, and turns it
   about the link axis by the rotation input's increment;
2. the shell's offset from its neutral pose (the reading the encoders give, in the shell
   frame) is clamped to the mechanism's range ``p_max`` (every clamp is counted);
3. the controller turns the readings into ``qdot`` and the robot integrates it over ``dt``;
4. the shell, which stayed where the hand put it in the world while the link moved under it,
   is projected back onto the set its mechanism allows relative to the link (eq. 33's
   ``p_sp``): the plane through the shell's reference point perpendicular to the link axis,
   and rotations about that axis only; then clamped to ``p_max`` again (counted).

A shell without an input is not held: its springs keep it at neutral, reading zero.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.robot import Robot
from shellguide.shells import Shell

__all__ = ["HandInput", "HarmonicInput", "ShellHand"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class HarmonicInput:
    """Eq. 30: ``d(t) = D sin(2 pi f (t - start))`` for ``t >= start``, else 0."""

    amplitude: float
    frequency: float
    start: float = 0.0

    def __call__(self, t: float) -> float:
        """Displacement (m or rad) at time ``t``."""
        if t <= self.start:
            return 0.0
        return self.amplitude * math.sin(2.0 * math.pi * self.frequency * (t - self.start))


@dataclass(frozen=True)
class HandInput:
    """A person moving one shell (eq. 30): ``d(t) = D sin(2 pi f (t - start))`` along ``u_d``.

    The same fields as a scenario's ``inputs`` entry (docs/scenarios.md):
    ``HandInput(**spec.model_dump())`` converts one. ``direction`` is ``u_d`` in the shell
    frame (perpendicular to the link axis); the optional rotation turns the shell about the
    axis by ``R sin(2 pi f_r (t - start))``; stiffnesses only turn deflections into forces.
    """

    shell: str
    direction: Sequence[float]
    amplitude: float
    frequency: float
    start: float = 0.0
    rotation_amplitude: float = 0.0
    rotation_frequency: float | None = None
    stiffness_translation: float | None = None
    stiffness_rotation: float | None = None
    hold_rotation: bool = False


def _rot_z(angle: float) -> Array:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class _DrivenShell:
    """World state of one shell a hand holds: position of its reference point, its rotation."""

    def __init__(self, shell: Shell, spec: HandInput) -> None:
        self.shell = shell
        u = np.asarray(spec.direction, dtype=np.float64)
        self.u_d = u / np.linalg.norm(u)
        self.translation = HarmonicInput(spec.amplitude, spec.frequency, spec.start)
        freq_r = spec.frequency if spec.rotation_frequency is None else spec.rotation_frequency
        self.rotation = HarmonicInput(spec.rotation_amplitude, freq_r, spec.start)
        self.has_rotation = spec.rotation_amplitude > 0 and "rz" in shell.dofs
        self.hold_rotation = spec.hold_rotation and "rz" in shell.dofs
        self.stiffness_translation = spec.stiffness_translation
        self.stiffness_rotation = spec.stiffness_rotation
        self.position = np.zeros(3)
        self.angle = 0.0  # rotation of the shell about the link axis, relative to the link


class ShellHand:
    """The person of section 6.2, holding one or more shells of a robot.

    Parameters
    ----------
    robot
        The robot.
    inputs
        One :class:`HandInput` per driven shell (eq. 30 parameters and ``u_d``).

    Notes
    -----
    Keep one instance per simulation; :meth:`reset` puts every shell at neutral (eq. 31).
    The instance has its own ``pin.Data``.
    """

    def __init__(self, robot: Robot, inputs: Sequence[HandInput]) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.driven = [_DrivenShell(robot.shell(i.shell), i) for i in inputs]
        self.readings: dict[str, Array] = {
            name: np.zeros(s.n_dofs) for name, s in robot.shells.items()
        }
        #: Clamps at ``p_max`` (translation) or at the rotation range, per shell, since reset.
        self.clamps: dict[str, int] = {d.shell.name: 0 for d in self.driven}
        self._last_push = {d.shell.name: 0.0 for d in self.driven}

    # ------------------------------------------------------------------ frames
    def update(self, q: Array) -> None:
        """Forward kinematics at ``q`` (shell frames)."""
        pin.framesForwardKinematics(self.model, self.data, q)

    def frame(self, shell: Shell) -> pin.SE3:
        """World pose of a shell's neutral frame at the last :meth:`update`."""
        return self.data.oMf[shell.frame_id]

    # ------------------------------------------------------------------ procedure
    def reset(self, q: Array) -> None:
        """Every shell at its neutral pose at ``q`` (eq. 31); clamp counters to zero."""
        self.update(q)
        for d in self.driven:
            d.position[:] = self.frame(d.shell).translation
            d.angle = 0.0
            self.clamps[d.shell.name] = 0
            self._last_push[d.shell.name] = 0.0
        for r in self.readings.values():
            r[:] = 0.0

    def push(self, t_prev: float, t: float) -> None:
        """The hand moves each shell by ``d(t) - d(t_prev)`` along ``Q_l u_d`` (eqs. 32-33).

        Call after :meth:`update` at the current configuration. Readings are then refreshed
        (:meth:`sense`).
        """
        for d in self.driven:
            pose = self.frame(d.shell)
            step = d.translation(t) - d.translation(t_prev)
            self._last_push[d.shell.name] = step
            d.position += step * (pose.rotation @ d.u_d)
            if d.has_rotation:
                d.angle += d.rotation(t) - d.rotation(t_prev)
        self.sense()

    def hand_direction(self, shell: str) -> tuple[Array, float]:
        """World direction ``Q_l u_d`` of the last push of ``shell`` and its signed length."""
        for d in self.driven:
            if d.shell.name == shell:
                return self.frame(d.shell).rotation @ d.u_d, self._last_push[shell]
        driven = [d.shell.name for d in self.driven]
        raise ValueError(f"shell {shell!r} has no input; driven shells: {driven}")

    def sense(self) -> None:
        """Clamp every driven shell to its range, then write its reading (shell frame)."""
        for d in self.driven:
            pose = self.frame(d.shell)
            local = pose.rotation.T @ (d.position - pose.translation)
            local[2] = 0.0  # the mechanism has no motion along the axis
            self._clamp(d, local)
            d.position[:] = pose.translation + pose.rotation @ local
            reading = self.readings[d.shell.name]
            for i, dof in enumerate(d.shell.dofs):
                if dof == "tx":
                    reading[i] = local[0]
                elif dof == "ty":
                    reading[i] = local[1]
                elif dof == "rz":
                    reading[i] = d.angle
                else:
                    reading[i] = 0.0

    def project(self, q_prev_frames: dict[str, pin.SE3], q: Array) -> None:
        """Project each shell onto its feasible set after the robot moved (eq. 33's ``p_sp``).

        ``q_prev_frames`` are the shell frames before the move (the shells' world rotation is
        ``frame_prev.rotation Rz(angle)``); ``q`` is the new configuration. The translation is
        projected on the plane through the new reference point perpendicular to the new axis;
        the rotation on rotations about the new axis (closest in the Frobenius sense).
        """
        self.update(q)
        for d in self.driven:
            new = self.frame(d.shell)
            if d.has_rotation or d.hold_rotation:
                world = q_prev_frames[d.shell.name].rotation @ _rot_z(d.angle)
                rel = new.rotation.T @ world
                d.angle = math.atan2(rel[1, 0] - rel[0, 1], rel[0, 0] + rel[1, 1])
        self.sense()

    def snapshot_frames(self) -> dict[str, pin.SE3]:
        """Copies of the driven shells' frames at the last :meth:`update`."""
        return {d.shell.name: self.frame(d.shell).copy() for d in self.driven}

    def _clamp(self, d: _DrivenShell, local: Array) -> None:
        shell = d.shell
        clamped = False
        norm = math.hypot(local[0], local[1])
        if norm > shell.range_translation:
            local[:2] *= shell.range_translation / norm
            clamped = True
        if abs(d.angle) > shell.range_rotation:
            d.angle = math.copysign(shell.range_rotation, d.angle)
            clamped = True
        if clamped:
            self.clamps[shell.name] += 1

    # ------------------------------------------------------------------ metrics helpers
    def deflection(self, shell: str) -> tuple[float, float]:
        """Translation norm (m) and rotation (rad) of a shell's current reading."""
        for d in self.driven:
            if d.shell.name == shell:
                pose = self.frame(d.shell)
                local = pose.rotation.T @ (d.position - pose.translation)
                return float(math.hypot(local[0], local[1])), float(d.angle)
        return 0.0, 0.0

    def spring_force(self, shell: str) -> tuple[float, float]:
        """Spring force (N) and torque (N m) of a shell, NaN where no stiffness is configured."""
        lin, ang = self.deflection(shell)
        for d in self.driven:
            if d.shell.name == shell:
                kt, kr = d.stiffness_translation, d.stiffness_rotation
                return (
                    math.nan if kt is None else kt * lin,
                    math.nan if kr is None else kr * abs(ang),
                )
        return math.nan, math.nan
