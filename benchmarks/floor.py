"""The floor: a hand-written Pinocchio + daqp tick of shellguide's QP, with no checks.

What a competent user would write by hand for exactly the benchmark's problem (issue 12):
``computeJointJacobians``, one ``getFrameJacobian`` per shell, the task rows and reacting
columns selected, the deadbands, ``H = A^T A + lambda^2 I`` and ``f = -A^T b`` (``A = sqrt(w)
J``, ``b = sqrt(w) t``; with the QP's default ``direction`` objective, docs/guidance.md, the
rows of the deadband ramps, the translation turned along and across the push and the axial
rows), the acceleration and velocity box (and the position box of
:class:`shellguide.limits.PositionLimit` where the robot has position limits, for joints
inside them), and one ``daqp.solve``. No input checks, no range clamp (the recorded readings
are within range: :func:`benchmarks.baselines.within_range`), no flags or diagnostics, no
fallback, no acceptance test of the answer. :func:`floor_agreement` checks that it commands
what ``Controller.step`` commands on the same recording.
"""

from __future__ import annotations

import math
from typing import Any

import daqp
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

import shellguide as sg
from benchmarks.baselines import term_specs
from benchmarks.scenarios import Recording

__all__ = ["FloorTick", "floor_agreement"]

Array = NDArray[np.float64]


class FloorTick:
    """The floor tick (see the module docstring); ``step`` returns the command.

    Parameters
    ----------
    robot
        The robot; its position limits are used if it has them.
    damping
        ``lambda^2`` (shellguide's default 0.1).
    position_gain
        ``ControllerConfig.position_limit_gain`` (default 0.5).
    """

    label = "floor: pinocchio+daqp"

    def __init__(self, robot: sg.Robot, damping: float = 0.1, position_gain: float = 0.5) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        self.nv = nv = robot.nv
        self.damping = damping
        self.v_max = robot.velocity_limit.copy()
        self.a_max = robot.acceleration_limit.copy()
        self.qdot = np.zeros(nv)
        self.A_empty = np.zeros((0, nv))
        self.sense = np.zeros(nv, dtype=np.int32)
        # Per shell: frame id and its parts (rows, reading index, sqrt(w) * column mask,
        # sqrt(w) * gain, deadband), in shellguide's term order.
        self.shells: list[tuple[int, str, list[tuple[Any, ...]]]] = []
        for spec in term_specs(robot):
            if not self.shells or self.shells[-1][1] != spec.shell.name:
                self.shells.append((spec.shell.frame_id, spec.shell.name, []))
            self.shells[-1][2].append(
                (
                    spec.rows,
                    spec.index.tolist(),
                    spec.sqrt_weight * spec.mask,
                    spec.sqrt_weight * spec.gain,
                    spec.deadband,
                )
            )
        # The QP's default shell objective: "direction" (with the axial rows) once it exists.
        self.direction = getattr(sg.ControllerConfig(), "objective", "") == "direction"
        self.direction_shells = [
            (shell, np.isin(np.arange(nv), shell.reacting).astype(np.float64))
            for shell in robot.shells.values()
        ]
        self.position = robot.position_lower is not None
        if self.position:
            assert robot.position_lower is not None and robot.position_upper is not None
            self.q_min, self.q_max = robot.position_lower, robot.position_upper
            self.gain = position_gain

    def _direction_rows(
        self, readings: dict[str, Array | None], rows_a: list[Array], rows_b: list[float]
    ) -> None:
        """The ``direction`` objective's rows (docs/guidance.md), for ``tx, ty, rz`` shells:
        per shell the rotation (deadband ramp), the translation turned along and across the
        push (ramped, weighted ``w_along``/``w_across``), then per shell the axial row (the
        link-axis velocity of the shell point, yielding to the other shells' pushes)."""
        model, data = self.model, self.data
        ramps: list[float] = []
        axial_rows: list[Array] = []
        for shell, mask in self.direction_shells:
            r = readings.get(shell.name)
            J = pin.getFrameJacobian(model, data, shell.frame_id, pin.LOCAL)
            axial_rows.append(J[2])
            if r is None:
                ramps.append(0.0)
                continue
            tx, ty, rz = r.tolist()
            excess, ramp = _ramp(abs(rz), shell.deadband_rotation, shell.ramp_rotation)
            if excess > 0.0:
                sw = math.sqrt(shell.weight_rotation * ramp)
                rows_a.append(J[5] * mask * sw)
                rows_b.append(sw * rz * (shell.gain_rotation * excess / abs(rz)))
            norm = math.hypot(tx, ty)
            excess, ramp = _ramp(norm, shell.deadband_translation, shell.ramp_translation)
            ramps.append(ramp if excess > 0.0 else 0.0)
            if excess > 0.0:
                dx, dy = tx / norm, ty / norm
                along = (dx * J[0] + dy * J[1]) * mask
                across = (dx * J[1] - dy * J[0]) * mask
                w = shell.weight_translation * ramp
                s_along = math.sqrt(w * shell.weight_along)
                s_across = math.sqrt(w * shell.weight_across)
                rows_a += [along * s_along, across * s_across]
                rows_b += [s_along * shell.gain_translation * excess, 0.0]
        for k, (shell, _) in enumerate(self.direction_shells):
            ramp = ramps[k]
            for j, other in enumerate(ramps):
                if j != k:
                    ramp *= 1.0 - other
            if ramp > 0.0 and shell.weight_axial > 0.0:
                rows_a.append(axial_rows[k] * math.sqrt(shell.weight_axial * ramp))
                rows_b.append(0.0)

    def reset(self) -> None:
        """Start from rest."""
        self.qdot[:] = 0.0

    def step(self, q: Array, readings: dict[str, Array | None], dt: float) -> Array:
        """One tick: kinematics, task rows, H and f, the box, daqp."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        rows_a: list[Array] = []
        rows_b: list[float] = []
        if self.direction:
            self._direction_rows(readings, rows_a, rows_b)
        else:
            for frame_id, name, parts in self.shells:
                r = readings.get(name)
                if r is None:
                    continue
                values = r.tolist()
                J = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL)
                for rows, index, scaled_mask, scaled_gain, deadband in parts:
                    part = [values[i] for i in index]
                    if math.sqrt(sum(v * v for v in part)) > deadband:
                        rows_a.append(J[rows] * scaled_mask)
                        rows_b.extend(scaled_gain * v for v in part)
        if not rows_a:  # no demand: the point of the box nearest rest
            x = np.zeros(self.nv)
        else:
            A = np.vstack(rows_a)  # (1-D rows stack as rows too)
            H = A.T @ A
            H.flat[:: self.nv + 1] += self.damping
            f = -(A.T @ np.array(rows_b))
        a_dt = self.a_max * dt
        lower = np.maximum(self.qdot - a_dt, -self.v_max)
        upper = np.minimum(self.qdot + a_dt, self.v_max)
        if self.position:  # PositionLimit's box for joints inside their limits
            up, lo = self.q_max - q, self.q_min - q
            # braking bound: v dt + v^2 / (2a) <= d, i.e. v = hypot(a dt, sqrt(2ad)) - a dt
            brake_up = np.hypot(a_dt, np.sqrt(2.0 * self.a_max * up)) - a_dt
            brake_lo = np.hypot(a_dt, np.sqrt(-2.0 * self.a_max * lo)) - a_dt
            step_up = np.maximum(self.gain * up / dt, self.qdot - a_dt)
            step_lo = np.minimum(self.gain * lo / dt, self.qdot + a_dt)
            np.minimum(upper, np.minimum(step_up, brake_up), out=upper)
            np.maximum(lower, np.maximum(step_lo, -brake_lo), out=lower)
        if rows_a:
            x = daqp.solve(H, f, self.A_empty, upper, lower, self.sense)[0]
        else:
            x = np.clip(x, lower, upper)
        self.qdot = x
        return x


def _smoothstep(x: float) -> float:
    return 0.0 if x <= 0.0 else 1.0 if x >= 1.0 else x * x * (3.0 - 2.0 * x)


def _ramp(norm: float, deadband: float, width: float) -> tuple[float, float]:
    """``(excess, weight factor)`` of a reading part (docs/guidance.md's deadband ramp)."""
    excess = norm - deadband
    if not excess > 0.0:
        return 0.0, 0.0
    return excess, (1.0 if width <= 0.0 else _smoothstep(excess / width))


def floor_agreement(
    robot: sg.Robot, rec: Recording, floor: FloorTick | None = None
) -> dict[str, float]:
    """Worst difference (rad/s) between the floor's and ``Controller.step``'s (default QP)
    commands over the recording, each in its own closed loop of previous commands."""
    ctrl = sg.Controller(robot)
    floor = floor or FloorTick(robot)
    floor.reset()
    worst = 0.0
    for q, readings in zip(rec.q, rec.readings, strict=True):
        a = ctrl.step(q, readings, rec.dt).qdot
        b = floor.step(q, readings, rec.dt)
        worst = max(worst, float(np.max(np.abs(a - b))))
    return {"floor_worst_difference_rad_s": worst, "ticks": float(len(rec))}
