"""The Python side of the compiled tick: inputs in, :class:`StepResult` out.

The usual call (``q`` and every reading float64 arrays of the right shapes, ``dt`` a float,
no ``now``, ``stamps`` or ``input_timeout``) goes straight into the buffers and the compiled
gate; any other call goes through the Python :class:`~shellguide.control.gate.InputGate`
first (its checks and messages, its clock and stamps), whose cleaned readings the compiled
tick then takes as they are.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from shellguide.core.diagnostics import Flag
from shellguide.engine import layout as ly
from shellguide.engine.pack import Packed
from shellguide.engine.tick import tick

if TYPE_CHECKING:
    from shellguide.control.controller import Controller

__all__ = ["CompiledTick"]

_F64 = np.dtype(np.float64)
_READING_KINDS = (
    "no_reading",
    "reading_nonfinite",
    "reading_stale",
    "reading_future",
    "reading_clamped",
)
_SIDES = ("lower", "upper")


class CompiledTick:
    """One controller's compiled tick (:func:`shellguide.engine.tick.tick`).

    Parameters
    ----------
    ctrl
        A controller :func:`shellguide.engine.pack.unsupported` accepts.
    result_type
        The :class:`~shellguide.control.result.StepResult` class (the engine sits below the
        control layer).
    """

    def __init__(self, ctrl: Controller, result_type: Any) -> None:
        self.ctrl = ctrl
        self.packed = p = Packed(ctrl)
        self._result = result_type
        self._q_shape = (ctrl.robot.nq,)
        self._names = set(ctrl.robot.shells)
        self._shells = [
            (name, p.readings[k, : s.n_dofs], (s.n_dofs,))
            for k, (name, s) in enumerate(ctrl.robot.shells.items())
        ]
        self._reading_flags = [
            [Flag(kind, name) for kind in _READING_KINDS] for name in ctrl.robot.shells
        ]
        self._q_nonfinite = Flag("q_nonfinite")
        self._limit_names = [lim.name for lim in ctrl.limits.limits]
        self._solver_label = ctrl.strategy.label
        self._fallback_label = ctrl.chain.fallback.label
        # The controller's box is this tick's box (controller_box and the live loop read it).
        limits = ctrl.limits
        limits.bounds = p.box
        limits.lower, limits.upper = p.box[0], p.box[1]
        self._pregated = p.opts[ly.O_PREGATED : ly.O_PREGATED + 1]
        # Load (or compile) the tick now, on copies: the first step of a loop is then as
        # fast as the others (a live loop's clock starts after the controller is built).
        q0 = np.asarray(ctrl.robot.neutral(), dtype=np.float64)
        tick(p.F.copy(), p.ints.copy(), q0, np.zeros(ctrl.robot.nv), 1e-3)

    def reset(self) -> None:
        """Forget the readings' filter state (with :meth:`Controller.reset`)."""
        self.packed.filter_state[:] = 0

    def _fast_inputs(self, q: object, readings: object, dt: object, rest: bool) -> bool:
        """Whether this call is the usual one; if so, its readings are in the buffers."""
        if not (rest and type(dt) is float and type(q) is np.ndarray):
            return False
        if q.dtype is not _F64 or q.shape != self._q_shape or not (0.0 < dt < math.inf):
            return False
        present = self.packed.present
        if readings is None:
            present[:] = 0
            return True
        if type(readings) is not dict or not readings.keys() <= self._names:
            return False
        for k, (name, row, shape) in enumerate(self._shells):
            value = readings.get(name)
            if value is None:
                present[k] = 0
            elif type(value) is np.ndarray and value.dtype is _F64 and value.shape == shape:
                row[:] = value
                present[k] = 1
            else:
                return False
        return True

    def _gated_inputs(
        self, q: ArrayLike, readings: Any, dt: float, now: Any, stamps: Any, flags: list[Flag]
    ) -> tuple[np.ndarray, float]:
        """The Python gate's checks and cleaning (it raises on a programming error)."""
        ctrl = self.ctrl
        ctx = ctrl.context
        finite = ctrl.gate.admit(q, readings, dt, now, stamps, ctx, flags)
        p = self.packed
        for k, (name, row, _shape) in enumerate(self._shells):
            value = ctx.readings.get(name)
            if value is None:
                p.present[k] = 0
            else:
                row[:] = value
                p.present[k] = 2
        p.opts[ly.O_Q_FINITE] = 1 if finite else 0
        return ctx.q, ctx.dt

    def step(
        self,
        q: ArrayLike,
        readings: Mapping[str, ArrayLike | None] | None,
        dt: float,
        now: float | None,
        stamps: Mapping[str, float] | None,
    ) -> Any:
        """:meth:`Controller.step` (inside its lock) on the compiled engine."""
        ctrl = self.ctrl
        p = self.packed
        p.sync()
        flags: list[Flag] = []
        rest = now is None and stamps is None and ctrl.gate.timeout is None
        if self._fast_inputs(q, readings, dt, rest):
            gate = ctrl.gate
            gate.clock = gate.clock + dt
            self._pregated[0] = 0
            q_arr: np.ndarray = q  # type: ignore[assignment]
            dt_value = dt
        else:
            q_arr, dt_value = self._gated_inputs(q, readings, dt, now, stamps, flags)
            self._pregated[0] = 1
        t0 = time.perf_counter()
        mask = tick(p.F, p.ints, q_arr, ctrl.qdot_prev, dt_value)
        solve_time = time.perf_counter() - t0
        self._decode_flags(flags)
        res = p.result
        fallback = int(res[ly.R_FALLBACK])
        status = ("solved", "no demand", "failed")[int(res[ly.R_STATUS])]
        label, reason = self._solver_label, None
        if mask == 0:
            label = "rest"
        elif fallback:
            reason = "compiled box QP: not positive definite or not finite"
            label = self._fallback_label
            if fallback == 2:
                label = "rest"
                reason += f"; fallback failed: {self._fallback_label} returned a non-finite command"
        labels = ctrl._labels
        bounds = p.bounds
        names = self._limit_names
        keys = [
            (int(bounds[1 + 3 * n]), names[bounds[2 + 3 * n]], _SIDES[bounds[3 + 3 * n]])
            for n in range(int(bounds[0]))
        ]
        fields = (
            label,
            self._solver_label,
            status,
            reason is not None,
            reason,
            "clip" if res[ly.R_LIMITER] else "none",
            labels.active_bounds(keys),
            tuple(flags),
            labels.active_tasks(int(mask)),
            solve_time,
            int(res[ly.R_ITERATIONS]) if mask else None,
            "compiled",
        )
        return self._result(ctrl.qdot_prev.copy(), fields=fields)

    def _decode_flags(self, flags: list[Flag]) -> None:
        codes = self.packed.flags
        labels = self.ctrl._labels
        for n in range(int(codes[0])):
            code, subject, extra = (int(c) for c in codes[1 + 3 * n : 4 + 3 * n])
            if code < 5:
                flags.append(self._reading_flags[subject][code])
            elif code == 6:
                flags.append(self._q_nonfinite)
            else:
                flags.append(labels.unreachable(self._limit_names[extra], subject))
