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

A hand may also follow a world waypoint path (:class:`~shellguide.hand.paths.WaypointPath`, the
physics simulation's ``physics.paths``): it then moves the shell by the path's world increment;
the axial part is lost in step 2 (the mechanism has no axial motion).

A shell without an input is not held: its springs keep it at neutral, reading zero.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.hand.inputs import LinePath, harmonic
from shellguide.hand.paths import WaypointPath
from shellguide.model.kinematics import Configuration
from shellguide.model.robot import Robot
from shellguide.model.shells import Shell

__all__ = ["HandInput", "ShellHand", "hand_inputs"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class HandInput:
    """A person moving one shell (eq. 30): ``d(t) = D sin(2 pi f (t - start))`` along ``u_d``.

    The harmonic fields are those of a scenario's classic ``inputs`` entry; ``path`` (a
    :class:`~shellguide.hand.inputs.LinePath`: ramp, step, recording, world direction...)
    replaces them when given (:func:`hand_inputs` builds them from a scenario). ``direction``
    is ``u_d`` in the shell frame (perpendicular to the link axis); the optional rotation
    turns the shell about the axis by ``R sin(2 pi f_r (t - start))``. Several inputs on one
    shell add up.
    """

    shell: str
    direction: Sequence[float] = (1.0, 0.0, 0.0)
    amplitude: float = 0.0
    frequency: float = 0.0
    start: float = 0.0
    rotation_amplitude: float = 0.0
    rotation_frequency: float | None = None
    hold_rotation: bool = False
    path: LinePath | WaypointPath | None = None

    def line_path(self) -> LinePath | WaypointPath:
        """This input's path: ``path``, or the harmonic fields as a
        :class:`~shellguide.hand.inputs.LinePath`."""
        if self.path is not None:
            return self.path
        u = np.asarray(self.direction, dtype=np.float64)
        f_r = self.frequency if self.rotation_frequency is None else self.rotation_frequency
        rot = harmonic(self.rotation_amplitude, f_r, self.start)
        return LinePath(
            u / np.linalg.norm(u),
            harmonic(self.amplitude, self.frequency, self.start),
            rot,
            "shell",
            self.hold_rotation or self.rotation_amplitude > 0,
        )


def hand_inputs(spec_inputs: Sequence[Any], recordings: Mapping[int, Any]) -> list[HandInput]:
    """:class:`HandInput` values for a scenario's ``inputs`` (and its recorded columns)."""
    out = []
    for i, inp in enumerate(spec_inputs):
        path = LinePath.from_fields(inp, recordings.get(i))
        out.append(
            HandInput(
                inp.shell,
                hold_rotation=inp.hold_rotation,
                path=path,
            )
        )
    return out


def _rot_z(angle: float) -> Array:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class _DrivenShell:
    """World state of one shell a hand holds: position of its reference point, its rotation."""

    def __init__(self, shell: Shell, specs: Sequence[HandInput]) -> None:
        self.shell = shell
        self.paths = [spec.line_path() for spec in specs]
        rotates = any(isinstance(p, LinePath) and p.rotates for p in self.paths)
        self.has_rotation = rotates and "rz" in shell.dofs
        self.hold_rotation = any(s.hold_rotation for s in specs) and "rz" in shell.dofs
        self.position = np.zeros(3)
        self.angle = 0.0  # rotation of the shell about the link axis, relative to the link
        self.last_step = 0.0  # the one path's signed step (single-path shells)
        self.last_delta = np.zeros(3)  # the hand's world move this tick (all paths)
        self.last_turn = 0.0  # the hand's turn about the axis this tick (rad)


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
    The instance has its own kinematic state
    (a :class:`~shellguide.model.kinematics.Configuration`).
    """

    def __init__(self, robot: Robot, inputs: Sequence[HandInput]) -> None:
        self.robot = robot
        self.model = robot.model
        self.state = Configuration(robot)
        by_shell: dict[str, list[HandInput]] = {}
        for i in inputs:
            by_shell.setdefault(i.shell, []).append(i)
        self.driven = [_DrivenShell(robot.shell(name), specs) for name, specs in by_shell.items()]
        self.readings: dict[str, Array] = {
            name: np.zeros(s.n_dofs) for name, s in robot.shells.items()
        }
        #: Clamps at ``p_max`` (translation) or at the rotation range, per shell, since reset.
        self.clamps: dict[str, int] = {d.shell.name: 0 for d in self.driven}

    # ------------------------------------------------------------------ frames
    def update(self, q: Array) -> None:
        """Forward kinematics at ``q`` (shell frames)."""
        self.state.update_frames(q)

    def frame(self, shell: Shell) -> pin.SE3:
        """World pose of a shell's neutral frame at the last :meth:`update`."""
        return self.state.frame_pose(shell.frame_id)

    # ------------------------------------------------------------------ procedure
    def reset(self, q: Array) -> None:
        """Every shell at its neutral pose at ``q`` (eq. 31); clamp counters to zero."""
        self.update(q)
        for d in self.driven:
            d.position[:] = self.frame(d.shell).translation
            d.angle = 0.0
            d.last_step = 0.0
            d.last_delta[:] = 0.0
            self.clamps[d.shell.name] = 0
        for r in self.readings.values():
            r[:] = 0.0

    def push(self, t_prev: float, t: float) -> None:
        """The hand moves each shell by ``d(t) - d(t_prev)`` along ``Q_l u_d`` (eqs. 32-33).

        Shell-frame paths move along the current shell axes ``Q_l``, world-frame paths along
        their fixed world direction; several paths on one shell add up. Call after
        :meth:`update` at the current configuration. Readings are then refreshed
        (:meth:`sense`).
        """
        for d in self.driven:
            rotation = self.frame(d.shell).rotation
            delta = d.last_delta
            delta[:] = 0.0
            turn = 0.0
            for p in d.paths:
                if not isinstance(p, LinePath):  # a world path: the hand's world position
                    delta += p.sample(t).position - p.sample(t_prev).position
                    continue
                step = p.displacement(t) - p.displacement(t_prev)
                d.last_step = step
                if step:
                    delta += step * (rotation @ p.direction if p.frame == "shell" else p.direction)
                turn += p.rotation(t) - p.rotation(t_prev)
            d.position += delta
            d.last_turn = turn
            if d.has_rotation:
                d.angle += turn
        self.sense()

    def hand_direction(self, shell: str) -> tuple[Array, float]:
        """World direction of the hand's last move of ``shell`` and its signed length.

        One line path: ``Q_l u_d`` (or its world direction) and the signed step along it, as in
        the paper; several, or a world waypoint path: the direction of the move and its length.
        """
        for d in self.driven:
            if d.shell.name == shell:
                p = d.paths[0]
                if len(d.paths) == 1 and isinstance(p, LinePath):
                    u = (
                        self.frame(d.shell).rotation @ p.direction
                        if p.frame == "shell"
                        else p.direction
                    )
                    return u, d.last_step
                length = float(np.linalg.norm(d.last_delta))
                if length == 0.0:
                    return np.zeros(3), 0.0
                return d.last_delta / length, length
        driven = [d.shell.name for d in self.driven]
        raise ValueError(f"shell {shell!r} has no input; driven shells: {driven}")

    def hand_turn(self, shell: str) -> float:
        """How far (rad) the hand turned ``shell`` about its axis in the last :meth:`push`."""
        for d in self.driven:
            if d.shell.name == shell:
                return d.last_turn if d.has_rotation else 0.0
        return 0.0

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
        """Spring force (N) and torque (N m) of a shell: its own stiffness (the robot file's,
        the one the physics plant uses) times its deflection; NaN for an undriven shell."""
        lin, ang = self.deflection(shell)
        for d in self.driven:
            if d.shell.name == shell:
                return d.shell.stiffness_translation * lin, d.shell.stiffness_rotation * abs(ang)
        return math.nan, math.nan
