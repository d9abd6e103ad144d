"""The same tick solved by other means: mink, pink, and a bare Pinocchio + NumPy DLS tick.

Equivalent problem
------------------
shellguide's QP is ``min sum_terms w ||J qdot - t||^2 + lambda^2 ||qdot||^2`` within the box.
mink and pink solve for ``dq = qdot dt``: ``min sum ||C (J dq + alpha e)||^2 + damping ||dq||^2``
with ``C = diag(cost)``. A task with ``cost = sqrt(w)``, ``alpha = 1``, ``e = -t dt`` and the
same rows and zeroed non-reacting columns of ``J`` as shellguide's term, and ``damping =
lambda^2``, gives ``dt^2`` times shellguide's objective: the same minimiser. mink and pink have
velocity limits (``|dq| <= v_max dt``) but no acceleration limits; the benchmark checks their
answers against shellguide's QP restricted to the velocity box on the same inputs. On a robot
with position limits both also get their ``ConfigurationLimit`` (gain 0.5, shellguide's
``position_limit_gain``), the counterpart of shellguide's position box.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

import shellguide as sg
from shellguide.model.export import robot_to_mjcf
from shellguide.tasks.shaping import deadband_ramp

Array = NDArray[np.float64]


class ShellTermSpec:
    """The rows, columns and weight of one shellguide task term, for the other libraries."""

    def __init__(
        self,
        shell: sg.Shell,
        rows: NDArray[np.intp],
        index: NDArray[np.intp],
        weight: float,
        gain: float,
        deadband: float,
        nv: int,
        ramp: float = 0.0,
    ) -> None:
        self.shell = shell
        self.rows = np.asarray(rows, dtype=np.intp)
        self.index = np.asarray(index, dtype=np.intp)
        self.sqrt_weight = float(np.sqrt(weight))
        self.gain = gain
        self.mask = np.zeros(nv)
        self.mask[shell.reacting] = 1.0
        self.deadband = deadband
        self.ramp = ramp
        self.target = np.zeros(len(rows))
        self.active = False
        #: ``sqrt`` of the deadband ramp's weight factor: rows and error scaled by it.
        self.row_factor = 1.0

    def set_reading(self, reading: Array | None) -> None:
        """``t = gain * (|r| - deadband) r / |r|`` with the deadband ramp's weight factor
        (as shellguide's ShellTask, :func:`shellguide.tasks.shaping.deadband_ramp`), inactive
        within the deadband.

        The reading must already be within the shell's range (the benchmark's recorded
        readings are: :func:`within_range` checks it once, outside the timed region).
        """
        if reading is None:
            self.active = False
            return
        part = reading[self.index]
        norm = math.sqrt(float(part @ part))
        excess, weight = deadband_ramp(norm, self.deadband, self.ramp)
        self.active = excess > 0.0
        if self.active:
            np.multiply(part, self.gain * excess / norm, out=self.target)
            self.row_factor = math.sqrt(weight)


def term_specs(robot: sg.Robot) -> list[ShellTermSpec]:
    """Two specs per shell (translation, rotation), as shellguide's ShellTask builds them."""
    out: list[ShellTermSpec] = []
    for shell in robot.shells.values():
        out.append(
            ShellTermSpec(
                shell,
                shell.translation_rows,
                shell.translation_index,
                shell.weight_translation,
                shell.gain_translation,
                shell.deadband_translation,
                robot.nv,
                shell.ramp_translation,
            )
        )
        out.append(
            ShellTermSpec(
                shell,
                shell.rotation_rows,
                shell.rotation_index,
                shell.weight_rotation,
                shell.gain_rotation,
                shell.deadband_rotation,
                robot.nv,
                shell.ramp_rotation,
            )
        )
    return out


def within_range(shell: sg.Shell, reading: Array) -> bool:
    """Whether shellguide's range clamp leaves ``reading`` unchanged (so the libraries without
    one see the same targets)."""
    r = np.asarray(reading, dtype=np.float64)
    norm = float(np.linalg.norm(r[shell.translation_index]))
    return norm <= shell.range_translation and bool(
        np.all(np.abs(r[shell.rotation_index]) <= shell.range_rotation)
    )


class MinkTick:
    """One ``mink.solve_ik`` tick on the MJCF exported from the same robot."""

    label = "mink.solve_ik"

    def __init__(
        self,
        robot: sg.Robot,
        damping: float = 0.1,
        solver: str = "daqp",
        position_gain: float = 0.5,
    ) -> None:
        import mink
        import mujoco

        self.robot = robot
        self.mj_model = mujoco.MjModel.from_xml_string(robot_to_mjcf(robot))
        self.configuration = mink.Configuration(self.mj_model)
        self.specs = term_specs(robot)
        self.tasks = [_mink_task(mink, spec) for spec in self.specs]
        velocities = {name: robot.velocity_limit[i] for i, name in enumerate(robot.joint_names)}
        self.limits = [mink.VelocityLimit(self.mj_model, velocities)]
        if robot.has_position_limits:  # mink's counterpart of shellguide's PositionLimit
            self.limits.append(mink.ConfigurationLimit(self.mj_model, gain=position_gain))
        self.damping = damping
        self.solver = solver
        self._solve_ik = mink.solve_ik

    def step(self, q: Array, readings: dict[str, Array | None], dt: float) -> Array:
        """Update kinematics at ``q``, set the shell targets, solve."""
        self.configuration.update(q)
        for spec, task in zip(self.specs, self.tasks, strict=True):
            r = readings.get(spec.shell.name)
            spec.set_reading(r)
            task.dt = dt
        active = [t for s, t in zip(self.specs, self.tasks, strict=True) if s.active]
        v: Array = self._solve_ik(
            self.configuration, active, dt, self.solver, damping=self.damping, limits=self.limits
        )
        return v


def _mink_task(mink: object, spec: ShellTermSpec) -> object:
    base = mink.Task  # type: ignore[attr-defined]

    class ShellTermTask(base):  # type: ignore[misc, valid-type]
        """shellguide's task term as a mink task (see the module docstring)."""

        def __init__(self) -> None:
            super().__init__(cost=np.full(len(spec.rows), spec.sqrt_weight), gain=1.0)
            self.dt = 0.001
            self.site = f"{spec.shell.name}_shell"

        def compute_error(self, configuration: object) -> Array:
            return -spec.target * (self.dt * spec.row_factor)

        def compute_jacobian(self, configuration: object) -> Array:
            J = configuration.get_frame_jacobian(self.site, "site")  # type: ignore[attr-defined]
            return np.asarray(J[spec.rows] * (spec.mask * spec.row_factor))

    return ShellTermTask()


class PinkTick:
    """One ``pink.solve_ik`` tick on the same Pinocchio model."""

    label = "pink.solve_ik"

    def __init__(
        self,
        robot: sg.Robot,
        damping: float = 0.1,
        solver: str = "daqp",
        position_gain: float = 0.5,
    ) -> None:
        import pink
        from pink.limits import ConfigurationLimit, VelocityLimit

        self.robot = robot
        model = robot.model
        self.configuration = pink.Configuration(model, model.createData(), robot.neutral())
        self.specs = term_specs(robot)
        self.tasks = [_pink_task(pink, spec) for spec in self.specs]
        self.limits = [VelocityLimit(model, robot.velocity_limit)]
        if robot.has_position_limits:  # pink's counterpart of shellguide's PositionLimit
            self.limits.append(ConfigurationLimit(model, config_limit_gain=position_gain))
        self.damping = damping
        self.solver = solver
        self._solve_ik = pink.solve_ik

    def step(self, q: Array, readings: dict[str, Array | None], dt: float) -> Array:
        """Update kinematics at ``q``, set the shell targets, solve."""
        self.configuration.update(q)
        for spec, task in zip(self.specs, self.tasks, strict=True):
            r = readings.get(spec.shell.name)
            spec.set_reading(r)
            task.dt = dt
        active = [t for s, t in zip(self.specs, self.tasks, strict=True) if s.active]
        v: Array = self._solve_ik(
            self.configuration,
            active,
            dt,
            self.solver,
            damping=self.damping,
            limits=self.limits,
            safety_break=False,
        )
        return v


def _pink_task(pink: object, spec: ShellTermSpec) -> object:
    base = pink.Task  # type: ignore[attr-defined]

    class ShellTermTask(base):  # type: ignore[misc, valid-type]
        """shellguide's task term as a pink task (see the module docstring)."""

        def __init__(self) -> None:
            super().__init__(cost=np.full(len(spec.rows), spec.sqrt_weight), gain=1.0)
            self.dt = 0.001
            self.frame = f"{spec.shell.name}_shell"

        def compute_error(self, configuration: object) -> Array:
            return -spec.target * (self.dt * spec.row_factor)

        def compute_jacobian(self, configuration: object) -> Array:
            J = configuration.get_frame_jacobian(self.frame)  # type: ignore[attr-defined]
            return np.asarray(J[spec.rows] * (spec.mask * spec.row_factor))

        def __repr__(self) -> str:
            return f"ShellTermTask({self.frame}, rows={spec.rows.tolist()})"

    return ShellTermTask()


class BareDlsTick:
    """The reference closed-form tick with no library: Pinocchio + NumPy, per-term DLS
    (eq. 9) summed (eq. 27), clipped to the velocity and acceleration box.

    No input checks, flags or fallback: the floor a Python controller tick can reach.
    """

    label = "bare pinocchio+numpy dls"

    def __init__(self, robot: sg.Robot, damping: float = 0.1) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        self.specs = term_specs(robot)
        self.damping = damping
        self.v_max = robot.velocity_limit.copy()
        self.a_max = robot.acceleration_limit.copy()
        self.qdot = np.zeros(robot.nv)
        self.ix = [np.ix_(s.rows, s.shell.reacting) for s in self.specs]

    def reset(self) -> None:
        """Start from rest."""
        self.qdot[:] = 0.0

    def step(self, q: Array, readings: dict[str, Array | None], dt: float) -> Array:
        """One tick."""
        pin.computeJointJacobians(self.model, self.data, q)
        out = np.zeros(len(self.qdot))
        jacobians: dict[str, Array] = {}
        for spec, ix in zip(self.specs, self.ix, strict=True):
            r = readings.get(spec.shell.name)
            spec.set_reading(r)
            if not spec.active:
                continue
            name = spec.shell.name
            if name not in jacobians:
                jacobians[name] = pin.getFrameJacobian(
                    self.model, self.data, spec.shell.frame_id, pin.LOCAL
                )
            W = jacobians[name][ix]
            A = W @ W.T
            A.flat[:: A.shape[0] + 1] += self.damping
            out[spec.shell.reacting] += W.T @ np.linalg.solve(A, spec.target)
        step = self.a_max * dt
        lo = np.maximum(self.qdot - step, -self.v_max)
        hi = np.minimum(self.qdot + step, self.v_max)
        np.clip(out, lo, hi, out=out)
        self.qdot[:] = out
        return out


def exact_box_qp(H: Array, g: Array, lower: Array, upper: Array) -> Array:
    """Exact solution of ``min 1/2 x'Hx + g'x, lower <= x <= upper`` by quadprog's dual
    active-set method (Goldfarb-Idnani), the benchmark's accuracy reference."""
    import quadprog

    from shellguide.solvers.qp import box_constraints_with_equalities

    C, b, meq = box_constraints_with_equalities(lower, upper, lower == upper)
    return np.asarray(quadprog.solve_qp(H, -g, C, b, meq)[0])


def exact_box_qp_daqp(H: Array, g: Array, lower: Array, upper: Array) -> Array:
    """The same reference by a fresh (cold) daqp solve, for checking quadprog itself."""
    import daqp

    x, _, flag, _ = daqp.solve(
        H,
        g,
        np.zeros((0, len(g))),
        upper,
        lower,
        np.zeros(len(g), dtype=np.int32),
        primal_tol=1e-12,
    )
    if flag < 1:
        raise RuntimeError(f"daqp reference failed with exitflag {flag}")
    return np.asarray(x)
