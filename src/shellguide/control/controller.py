"""One control tick: shell readings to a joint-velocity command inside the hard limits.

:meth:`Controller.step` reads as the tick: input gate (:mod:`~shellguide.control.gate`) ->
limit box (:class:`~shellguide.limits.LimitSet`) -> collision rows when obstacles are
configured (:mod:`shellguide.limits.collision`, docs/obstacles.md) -> kinematics and tasks
(:mod:`shellguide.tasks`) -> solve (:class:`~shellguide.solvers.qp.QPSolver`, which accepts or
rejects its answer, or a closed form) -> fallback chain (:mod:`~shellguide.control.fallback`)
-> clip -> result (:mod:`~shellguide.control.result`).

Fallback chain (``StepInfo.fallback`` says when it was used):

1. the requested solver (the QP on its back-end, or a closed-form strategy followed by the
   limiter);
2. if it fails (a back-end error, an infeasible or inaccurate QP, a singular matrix for
   ``inverse``/``pseudo_inverse``, a non-finite result, or the QP or SNS over its time
   budget): the
   fallback closed-form strategy (default damped least squares), limited to the box;
3. if that fails too: no demand, i.e. the command in the box closest to rest (the robot
   decelerates as fast as its acceleration limits allow).

Whatever the inputs, the command returned is finite and inside the box of
:class:`shellguide.limits.LimitSet` (exactly: it is clipped to it last).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from shellguide.control.controller_config import SOLVERS, ControllerConfig
from shellguide.control.fallback import Decision, FallbackChain
from shellguide.control.gate import InputGate, real_array
from shellguide.control.guidance_defaults import reading_time_constant
from shellguide.control.reading_filter import ReadingFilter
from shellguide.control.result import StepResult
from shellguide.control.wiring import (
    build_collision,
    build_limits,
    build_tasks,
    label_caches,
    strategy_inputs,
)
from shellguide.core.diagnostics import Flag
from shellguide.core.errors import ConcurrentStepError, short_repr
from shellguide.engine import attach
from shellguide.limits import Limit
from shellguide.model.kinematics import Configuration
from shellguide.model.robot import Robot
from shellguide.solvers.strategy import STRATEGIES, Status, Strategy
from shellguide.tasks import ShellTask, Task, TermStack, TickContext

__all__ = ["SOLVERS", "Controller"]

Array = NDArray[np.float64]


class Controller:
    """Shell guidance controller: one :meth:`step` per control tick.

    Parameters
    ----------
    robot
        The robot (see :func:`shellguide.load_robot`).
    solver
        Shortcut for ``config.solver``: ``"qp"`` (default; ``objective`` chooses its shell
        objective, docs/guidance.md), ``"sns"`` (Saturation in the Null Space, Flacco et al.
        2015) or a closed-form strategy, ``inverse``, ``pseudo_inverse``, ``dls``,
        ``jacobian_transpose``, ``svd``, ``damped_svd``, ``variable_damping_svd``, ``sdls``.
    config
        A :class:`ControllerConfig`; keyword arguments override its fields (every field is
        documented in docs/api.md and in ``help(shellguide.ControllerConfig)``).
    tasks
        Extra :class:`~shellguide.tasks.Task` objects, after the shell tasks and the posture
        task (see the task protocol in docs/api.md).
    limits
        Extra :class:`~shellguide.limits.Limit` objects, intersected after the acceleration,
        velocity and position limits (acceleration always wins; conflicts are flagged).
    **overrides
        ``ControllerConfig`` fields, e.g. ``backend="proxqp"`` or ``backend=my_backend``
        (a :class:`~shellguide.solvers.backends.QPBackend` instance).

    Examples
    --------
    >>> ctrl = Controller(robot, solver="qp")               # doctest: +SKIP
    >>> out = ctrl.step(q, {"link3": [0.01, 0.0, 0.0]}, dt=0.001)  # doctest: +SKIP
    >>> out.qdot, out.info.solver                           # doctest: +SKIP
    """

    def __init__(
        self,
        robot: Robot,
        solver: str | None = None,
        config: ControllerConfig | None = None,
        *,
        tasks: Sequence[Task] = (),
        limits: Sequence[Limit] = (),
        **overrides: Any,
    ) -> None:
        config = config or ControllerConfig()
        ControllerConfig.check_keys(overrides)
        if solver is not None:
            overrides["solver"] = solver
        self.config = cfg = replace(config, **overrides) if overrides else config
        self.robot = robot
        self.nv = nv = robot.nv
        self.kinematics = Configuration(robot)
        self.shell_tasks, self.posture, self.tasks = build_tasks(robot, cfg, tasks)
        self.terms = [term for task in self.tasks for term in task.terms]
        self._stack = TermStack(self.terms)  # the QP's stacked rows (terms bound to them)
        self.limits = build_limits(robot, cfg, limits)
        self.qdot_prev = np.zeros(nv)
        self._command = np.zeros(nv)
        arrays = (self.qdot_prev, self.limits.bounds, self._command)
        #: The collision limit (rows ``G qdot <= h`` after the box), ``None`` without obstacles.
        self.collision = build_collision(robot, cfg)
        limit = None if self.collision is None else self.collision.limit
        inputs = strategy_inputs(cfg, self._stack, self.shell_tasks, self.tasks, arrays, limit)
        #: This controller's strategy (``config.solver`` looked up in the registry).
        self.strategy: Strategy = STRATEGIES[cfg.solver].make(inputs)
        self.chain = FallbackChain(cfg.fallback, inputs)
        self.fallback_solver = self.chain.fallback.solver
        self._solver_label = self.strategy.label
        self.gate = InputGate(robot, cfg.input_timeout)
        self.reading_filter = ReadingFilter(
            ((name, s.n_dofs) for name, s in robot.shells.items()), reading_time_constant(cfg)
        )
        self.context = TickContext(
            nv, robot.neutral(), self.qdot_prev, jacobians=self.kinematics.jacobians
        )
        self._labels = label_caches(robot, self.terms)
        # Fast path: shell tasks updated straight from their Jacobian and reading (what
        # ShellTask.update(ctx) does, without the per-shell lookups); other tasks via update.
        self._shell_updates = [
            (task.update_from, self.kinematics.jacobians[name], name)
            for name, task in self.shell_tasks.items()
        ]
        self._other_tasks = [t for t in self.tasks if not isinstance(t, ShellTask)]
        self._term_bits = tuple((term, 1 << k) for k, term in enumerate(self.terms))
        # One tick at a time: a second thread entering step/reset is refused, not serialised
        # (its caller holds a command that would be computed from a moving state).
        self._busy = threading.Lock()
        #: The compiled tick (:mod:`shellguide.engine`), or ``None``: the Python path runs.
        self.engine = attach(self, StepResult)

    def _enter(self, what: str) -> None:
        if not self._busy.acquire(blocking=False):
            raise ConcurrentStepError(
                f"Controller.{what} called while another thread is inside step() or reset() "
                "of the same controller; use one Controller per thread (or serialise the "
                "calls with your own lock)"
            )

    def reset(self, qdot: ArrayLike | None = None) -> None:
        """Forget the previous command (acceleration limits are relative to it) and the clock.

        ``qdot`` is the joint velocity the robot has now (default: at rest): ``nv`` finite real
        numbers (no booleans, strings or complex numbers), else a ``ValueError`` naming it.
        """
        arr = None
        if qdot is not None:
            arr = real_array(qdot)
            if arr is None or arr.shape != (self.nv,) or not np.all(np.isfinite(arr)):
                raise ValueError(
                    f"qdot must be {self.nv} finite real numbers (shape ({self.nv},)), "
                    f"got {short_repr(qdot)}"
                )
        self._enter("reset")
        try:
            self.qdot_prev[:] = 0.0 if arr is None else arr
            self.gate.reset()
            self.reading_filter.reset()
            if self.engine is not None:
                self.engine.reset()
        finally:
            self._busy.release()

    def step(
        self,
        q: ArrayLike,
        readings: Mapping[str, ArrayLike | None] | None,
        dt: float,
        *,
        now: float | None = None,
        stamps: Mapping[str, float] | None = None,
    ) -> StepResult:
        """Compute the joint-velocity command for one tick.

        Parameters
        ----------
        q
            Joint configuration, shape ``(nq,)``.
        readings
            Shell readings by shell name: the shell's displacement from neutral in its own
            frame, one entry per DOF in the shell's DOF order (default ``[tx, ty, rz]``, m and
            rad). A shell left out or given ``None`` makes no demand.
        dt
            Control period in seconds (> 0).
        now, stamps
            For the input timeout: the current time and, per shell, when its reading was
            taken (default: now). Without ``now`` the controller's clock advances by ``dt``.

        Raises
        ------
        ValueError
            Wrong shapes, unknown shell names (:class:`~shellguide.core.errors.UnknownShellError`),
            non-numeric values (strings, booleans, complex), ``dt`` not a finite number > 0,
            ``now`` not finite, malformed ``stamps``: programming errors; they leave the
            previous command and the clock unchanged. Numerical trouble never raises: see the
            fallback chain in the module docstring and docs/safety.md.
        ConcurrentStepError
            (a ``RuntimeError``) when another thread is inside ``step`` or ``reset`` of this
            controller (docs/safety.md, "Threads").
        """
        busy = self._busy
        if not busy.acquire(False):  # (inline: this is every tick)
            self._enter("step")
        try:
            return self._tick(q, readings, dt, now, stamps)
        finally:
            busy.release()

    def _tick(
        self,
        q: ArrayLike,
        readings: Mapping[str, ArrayLike | None] | None,
        dt: float,
        now: float | None,
        stamps: Mapping[str, float] | None,
    ) -> StepResult:
        """:meth:`step` inside the controller's lock."""
        if self.engine is not None:  # the same tick, compiled (shellguide.engine)
            return self.engine.step(q, readings, dt, now, stamps)  # type: ignore[no-any-return]
        flags: list[Flag] = []
        ctx = self.context
        q_finite = self.gate.admit(q, readings, dt, now, stamps, ctx, flags)
        self.reading_filter.apply(ctx.readings, ctx.dt)
        lower, upper = self._limit_box(ctx.q, ctx.dt, flags)  # dt as a Python float
        collision = self.collision
        rows_ok = collision is None or collision.compute(
            ctx.q, self.qdot_prev, ctx.dt, (lower, upper), flags
        )
        mask = self._update_tasks(ctx, q_finite, flags) if rows_ok else 0
        t0 = time.perf_counter()
        if mask == 0:
            decision = Decision(None, "rest", None, "none", Status.NO_DEMAND)
        else:
            decision = self.strategy.solve(lower, upper)
        status, iterations = decision.status, decision.iterations
        if decision.reason is not None:
            decision = self.chain.recover(decision.reason, lower, upper)
        solve_time = time.perf_counter() - t0
        qdot = self._clip(decision.qdot, lower, upper, decision.qdot is self._command)
        if collision is not None:
            collision.flag(qdot, flags)
        # StepInfo's fields in order; the StepResult makes the StepInfo when it is read.
        fields = (
            decision.label,  # solver
            self._solver_label,  # requested
            status,
            decision.reason is not None,  # fallback
            decision.reason,  # fallback_reason
            decision.limiter,
            self._labels.active_bounds(self.limits.active(qdot)),  # active_limits
            tuple(flags),
            self._labels.active_tasks(mask),
            solve_time,
            iterations,
        )
        return StepResult(qdot, fields=fields)

    # ------------------------------------------------------------------ the tick's stages
    def _limit_box(self, q: Array, dt: float, flags: list[Flag]) -> tuple[Array, Array]:
        """This tick's box; a limit the previous command cannot reach is flagged per joint."""
        lim = self.limits
        lim.compute(q, self.qdot_prev, dt)  # position limits ignore joints with unknown q
        if lim.conflicts:
            for name, joints in lim.conflicts.items():
                flags.extend(self._labels.unreachable(name, j) for j in joints.tolist())
        if lim.failed:  # a user limit that raised or gave NaN: no constraint this tick
            flags.extend(Flag("limit_failed", name) for name in lim.failed)
        return lim.lower, lim.upper

    def _update_tasks(self, ctx: TickContext, q_finite: bool, flags: list[Flag]) -> int:
        """Kinematics at ``q`` and every task updated (deactivated on a non-finite ``q``);
        the bit mask of the active terms. A task whose ``update`` raises is deactivated for
        this tick and flagged ``task_failed:<name>``: it makes no demand."""
        if q_finite:
            self.kinematics.update(ctx.q, frames=False)
            readings = ctx.readings
            for update_from, jacobian, name in self._shell_updates:
                update_from(jacobian, readings.get(name))
            for task in self._other_tasks:
                try:
                    task.update(ctx)
                except Exception:  # a user task must not take the tick down (docs/safety.md)
                    task.deactivate()
                    flags.append(Flag("task_failed", task.name))
        else:
            for task in self.tasks:
                task.deactivate()
        mask = 0
        for term, bit in self._term_bits:
            if term.active:
                mask |= bit
        return mask

    def _clip(self, qdot: Array | None, lower: Array, upper: Array, clipped: bool) -> Array:
        """The command clipped exactly into the box (rest's nearest point for ``None``),
        recorded as the previous command; a fresh array. ``clipped``: ``qdot`` is the QP
        solver's accepted answer, already clipped into ``self._command``."""
        out = self._command
        if not clipped:
            if qdot is None:  # rest, or the rows' relaxation point when rows are set
                rows = None if self.collision is None else self.collision.limit
                out[:] = 0.0 if rows is None or rows.rows.count == 0 else rows.rest
            else:
                out[:] = qdot
            # np.clip(out, lower, upper) as two ufuncs (np.clip's overhead dominates here).
            np.maximum(out, lower, out=out)
            np.minimum(out, upper, out=out)
        result: Array = out.copy()
        self.qdot_prev[:] = result
        return result
