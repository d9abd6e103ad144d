"""Flatten a controller (its robot, tasks, limits and solver) into the engine's buffers.

Every parameter is read from the controller's own objects (the shell tasks' weights, the
yield ratio, the relative damping, the filter's time constant, the limits, the QP's and the
fallback's damping), so the engine computes what the Python path computes with the same
configuration. :func:`unsupported` says why a controller must run the Python path.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from shellguide.engine import guidance as gd
from shellguide.engine import layout as ly
from shellguide.engine.kinematics import JOINT_FLOATS, PRISMATIC, REVOLUTE
from shellguide.limits import AccelerationLimit, PositionLimit, VelocityLimit
from shellguide.limits.intersection import CONFLICT_TOLERANCE
from shellguide.solvers.backends import DaqpBackend
from shellguide.solvers.strategy import ClosedFormStrategy, QPStrategy
from shellguide.tasks import AxialTask, ShellTask
from shellguide.tasks.damping import RelativeDamping
from shellguide.tasks.dominance import ShellYield
from shellguide.tasks.shaping import unsensed_rows

if TYPE_CHECKING:
    from shellguide.control.controller import Controller

__all__ = ["Packed", "pack", "unsupported"]

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _joint_kind(jm: Any) -> tuple[int, tuple[float, ...]] | None:
    """``(kind, axis)`` of a 1-DOF revolute or prismatic Pinocchio joint, else ``None``."""
    short = jm.shortname()
    for prefix, kind in (("JointModelR", REVOLUTE), ("JointModelP", PRISMATIC)):
        if short in (f"{prefix}X", f"{prefix}Y", f"{prefix}Z"):
            return kind, _AXES[short[-1]]
    if short in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        kind = REVOLUTE if short.startswith("JointModelR") else PRISMATIC
        return kind, tuple(float(a) for a in np.asarray(jm.extract().axis))
    return None


def _model_reason(model: pin.Model) -> str | None:
    if model.nq != model.nv:
        return "the model has joints with nq != nv"
    for j in range(1, model.njoints):
        if model.joints[j].nv != 1 or _joint_kind(model.joints[j]) is None:
            return f"joint {model.names[j]!r} is a {model.joints[j].shortname()}"
    return None


def _task_reason(ctrl: Controller) -> str | None:
    shells = list(ctrl.robot.shells)
    tasks = ctrl.tasks
    if [t.name for t in tasks[: len(shells)]] != shells or not all(
        type(t) is ShellTask for t in tasks[: len(shells)]
    ):
        return "the tasks do not start with one shell task per shell"
    for task in tasks[len(shells) :]:
        if type(task) not in (ShellYield, AxialTask, RelativeDamping):
            return f"task {task.name!r} ({type(task).__name__}) runs in Python only"
    for task in ctrl.shell_tasks.values():
        if task.direct_rotation:
            return "direct rotations (eq. 28)"
        s = task.shell
        if len(s.translation_rows) > 3 or len(s.rotation_rows) > 3:
            return f"shell {s.name!r} has more than three translations or rotations"
    return None


def unsupported(ctrl: Controller) -> str | None:
    """Why ``ctrl`` must run the Python path (``None``: the engine can run it)."""
    if ctrl.collision is not None:
        return "collision rows (obstacles or a collision: section)"
    strategy = ctrl.strategy
    if type(strategy) is not QPStrategy:
        return f"solver {ctrl.config.solver!r}"
    qp = strategy.qp
    if type(qp.backend) is not DaqpBackend or qp.time_budget is not None:
        return "a QP back-end other than daqp, or a time budget"
    if any(type(t) is not RelativeDamping for t in qp.objective_tasks):
        return "a task with its own QP objective"
    fb = ctrl.chain.fallback
    if type(fb) is not ClosedFormStrategy or fb.label != "dls" or fb.limiter != "clip":
        return "a fallback other than dls with the clip limiter"
    if not fb.solver.split or not fb.solver.params.damping > 0.0:
        return "an unsplit or undamped fallback"
    kinds = [type(lim) for lim in ctrl.limits.limits]
    if kinds not in (
        [AccelerationLimit, VelocityLimit],
        [AccelerationLimit, VelocityLimit, PositionLimit],
    ):
        return "limits other than acceleration, velocity and position"
    return _model_reason(ctrl.robot.model) or _task_reason(ctrl)


class Packed:
    """A controller's engine buffers and the Python-side views the wrapper reads."""

    def __init__(self, ctrl: Controller) -> None:
        robot, model = ctrl.robot, ctrl.robot.model
        nv, ns, nj = robot.nv, len(robot.shells), model.njoints - 1
        self.F, self.ints = ly.allocate(nv, ns, nj)
        F, ints = self.F, self.ints
        self.nv, self.ns = nv, ns
        self._pack_joints(
            model,
            ly.fview(F, ints, ly.F_JOINT).reshape(nj, JOINT_FLOATS),
            ly.iview(ints, ly.I_JINT).reshape(nj, 3),
        )
        self._pack_shells(ctrl)
        self.cfg = ly.fview(F, ints, ly.F_CFG)
        self.opts = ly.iview(ints, ly.I_OPTS)
        self.limits = ly.fview(F, ints, ly.F_LIM).reshape(5, nv)
        self._limit_objects = ctrl.limits.limits
        self._seen: tuple[Any, ...] = ()
        self.sync()
        cfg = self.cfg
        qp = ctrl.strategy.qp  # type: ignore[attr-defined]
        cfg[ly.C_QP_DAMPING] = qp.damping
        cfg[ly.C_DLS_DAMPING] = ctrl.chain.fallback.solver.params.damping
        cfg[ly.C_TAU] = ctrl.reading_filter.time_constant if ctrl.reading_filter.enabled else 0.0
        cfg[ly.C_CONFLICT_TOL] = CONFLICT_TOLERANCE
        for task in ctrl.tasks:
            if type(task) is RelativeDamping:
                cfg[ly.C_RHO] = task.rho
            if type(task) is ShellYield:
                cfg[ly.C_YIELD_HIGH], cfg[ly.C_YIELD_LOW] = task.high, task.low
                self.opts[ly.O_YIELD] = 1
        self.readings = ly.fview(F, ints, ly.F_READ).reshape(ns, 6)
        self.present = ly.iview(ints, ly.I_PRESENT)
        self.box = ly.fview(F, ints, ly.F_BOX).reshape(2, nv)
        self.out = ly.fview(F, ints, ly.F_OUT)
        self.flags = ly.iview(ints, ly.I_FLAGS)
        self.bounds = ly.iview(ints, ly.I_ABOUND)
        self.result = ly.iview(ints, ly.I_OUT)
        self.filter_state = ly.iview(ints, ly.I_HASSTATE)

    def sync(self) -> None:
        """Re-read the limits' parameters if any was reassigned (``hold_time`` by the live
        loop, ``q_min``... by a user)."""
        limits = self._limit_objects
        acc, vel = limits[0], limits[1]
        pos = limits[2] if len(limits) > 2 else None
        assert isinstance(acc, AccelerationLimit) and isinstance(vel, VelocityLimit)
        seen: tuple[Any, ...] = (acc.a_max, vel.v_max)
        if pos is not None:
            assert isinstance(pos, PositionLimit)
            seen += (pos.q_min, pos.q_max, pos.a_max, pos.gain, pos.hold_time, pos.return_inside)
        if len(seen) == len(self._seen) and all(
            a is b or a == b for a, b in zip(seen, self._seen, strict=True)
        ):
            return
        self._seen = seen
        lim = self.limits
        lim[1] = acc.a_max
        lim[0] = vel.v_max
        self.opts[ly.O_HAS_POSITION] = 0
        if pos is not None:
            lim[2], lim[3], lim[4] = pos.q_min, pos.q_max, pos.a_max
            self.cfg[ly.C_POS_GAIN] = pos.gain
            self.cfg[ly.C_HOLD_TIME] = pos.hold_time
            self.cfg[ly.C_RETURN_INSIDE] = 1.0 if pos.return_inside else 0.0
            self.opts[ly.O_HAS_POSITION] = 1

    @staticmethod
    def _pack_joints(model: pin.Model, rows: np.ndarray, ints: np.ndarray) -> None:
        for j in range(1, model.njoints):
            jm = model.joints[j]
            kind_axis = _joint_kind(jm)
            assert kind_axis is not None
            placement = model.jointPlacements[j]
            rows[j - 1, :9] = np.asarray(placement.rotation).reshape(-1)
            rows[j - 1, 9:12] = placement.translation
            rows[j - 1, 12:15] = kind_axis[1]
            ints[j - 1] = (int(model.parents[j]) - 1, kind_axis[0], jm.idx_v)

    def _pack_shells(self, ctrl: Controller) -> None:
        F, ints, nv, ns = self.F, self.ints, self.nv, self.ns
        sf = ly.fview(F, ints, ly.F_SHELL).reshape(ns, gd.SHELL_FLOATS)
        si = ly.iview(ints, ly.I_SINT).reshape(ns, gd.SHELL_INTS)
        masks = ly.iview(ints, ly.I_MASK).reshape(ns, 2, nv)
        cols = ly.iview(ints, ly.I_COLS).reshape(ns, 2, nv + 1)
        place = ly.fview(F, ints, ly.F_PLACE).reshape(ns, 12)
        model = ctrl.robot.model
        bit = {id(term): k for k, term in enumerate(ctrl.terms)}
        axial = {t.shell_task.name: t for t in ctrl.tasks if type(t) is AxialTask}
        damping = next((t for t in ctrl.tasks if type(t) is RelativeDamping), None)
        for k, task in enumerate(ctrl.shell_tasks.values()):
            shell = task.shell
            frame = model.frames[shell.frame_id]
            place[k, :9] = np.asarray(frame.placement.rotation).reshape(-1)
            place[k, 9:] = frame.placement.translation
            row = sf[k]
            row[gd.S_GAIN_T], row[gd.S_GAIN_R] = shell.gain_translation, shell.gain_rotation
            row[gd.S_RANGE_T], row[gd.S_RANGE_R] = shell.range_translation, shell.range_rotation
            row[gd.S_DEADBAND_T] = shell.deadband_translation
            row[gd.S_DEADBAND_R] = shell.deadband_rotation
            row[gd.S_RAMP_T], row[gd.S_RAMP_R] = shell.ramp_translation, shell.ramp_rotation
            row[gd.S_WEIGHT_T] = task.translation.weight
            row[gd.S_WEIGHT_R] = task.rotation.weight
            weights = task._row_weights  # the along/across (or unit) row weights
            row[gd.S_ROW_W0 : gd.S_ROW_W0 + len(weights)] = weights
            row[gd.S_HOLD] = task._hold
            ints = si[k]
            ints[gd.I_PARENT] = int(frame.parentJoint) - 1
            ints[gd.I_NDOFS] = shell.n_dofs
            ints[gd.I_MT], ints[gd.I_MR] = len(shell.translation_rows), len(shell.rotation_rows)
            for first, values in (
                (gd.I_TINDEX, shell.translation_index),
                (gd.I_RINDEX, shell.rotation_index),
                (gd.I_TROWS, shell.translation_rows),
                (gd.I_RROWS, shell.rotation_rows),
            ):
                ints[first : first + len(values)] = values
            unsensed = unsensed_rows(shell.translation_rows)
            ints[gd.I_NUNSENSED] = len(unsensed)
            ints[gd.I_UNSENSED : gd.I_UNSENSED + len(unsensed)] = unsensed
            ints[gd.I_SPLIT] = 1 if task.split else 0
            ints[gd.I_DAMPING_ROW] = -1
            if damping is not None:
                ints[gd.I_DAMPING_ROW] = damping._axial_rows.get(task.name, -1)
            ints[gd.I_BIT_ROT] = bit[id(task.rotation)]
            ints[gd.I_BIT_TRANS] = bit[id(task.translation)]
            axial_task = axial.get(task.name)
            if axial_task is not None:
                ints[gd.I_AXIAL_TASK] = 1
                ints[gd.I_BIT_AXIAL] = bit[id(axial_task.terms[0])]
                row[gd.S_WEIGHT_AXIAL] = axial_task.terms[0].weight
            for part, term in enumerate((task.translation, task.rotation)):
                masks[k, part, term.reacting] = 1
                cols[k, part, 0] = len(term.reacting)
                cols[k, part, 1 : 1 + len(term.reacting)] = term.reacting


def pack(ctrl: Controller) -> Packed:
    """The engine buffers of a supported controller (see :func:`unsupported`)."""
    return Packed(ctrl)
