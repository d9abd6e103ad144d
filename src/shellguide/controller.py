"""One control tick: shell readings to a joint-velocity command inside the hard limits.

Fallback chain (``StepInfo.fallback`` says when it was used):

1. the requested solver (the QP on its back-end, or a closed-form strategy followed by the
   limiter);
2. if it fails (a back-end error, an infeasible or inaccurate QP, a singular matrix for
   ``inverse``/``pseudo_inverse``, a non-finite result, or the QP over its time budget): the
   fallback closed-form strategy (default damped least squares), limited to the box;
3. if that fails too: no demand, i.e. the command in the box closest to rest (the robot
   decelerates as fast as its acceleration limits allow).

Whatever the inputs, the command returned is finite and inside the box of
:class:`shellguide.limits.LimitSet` (exactly: it is clipped to it last).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from shellguide.kinematics import ShellKinematics
from shellguide.limits import AccelerationLimit, Limit, LimitSet, PositionLimit, VelocityLimit
from shellguide.robot import Robot
from shellguide.solvers.closed_form import STRATEGIES, ClosedFormParameters, ClosedFormSolver
from shellguide.solvers.limiting import LIMITERS, limit_to_box
from shellguide.solvers.qp import QPSolver, available_backends
from shellguide.tasks import PostureTask, ShellTask, TaskTerm, TermStack

__all__ = ["SOLVERS", "Controller", "ControllerConfig", "StepInfo", "StepResult"]

Array = NDArray[np.float64]

#: Every value ``solver=`` accepts.
SOLVERS: tuple[str, ...] = ("qp", *sorted(STRATEGIES))


@dataclass(frozen=True)
class ControllerConfig:
    """Controller parameters (all have the documented defaults of docs/conventions.md).

    Attributes
    ----------
    solver
        ``"qp"`` or a closed-form strategy: ``inverse``, ``pseudo_inverse``, ``dls``,
        ``jacobian_transpose``, ``svd``, ``damped_svd``, ``variable_damping_svd``, ``sdls``.
    backend
        QP back-end (``daqp``, ``proxqp``, ``osqp``, ``quadprog``, ...).
    damping
        ``lambda^2``: damping of eqs. 9/19/29 and the QP's regularisation (paper: 0.1).
    weights
        Per-shell QP weights ``{shell: (translation, rotation)}`` overriding the robot file.
    direct_rotations
        Map each shell's rotation reading to its aligned joint (eq. 28).
    direct_rotation_gain
        ``eta`` of eq. 28 (1/s); default: each shell's rotation gain.
    split_rotation_translation
        Closed form only: solve rotation and translation separately and sum (eqs. 25-27);
        ``False`` solves the stacked ``W_i`` of eq. 23.
    limiter
        How closed-form outputs are brought inside the limits: ``"clip"`` per joint or
        ``"scale"`` (direction-keeping, falls back to clipping).
    fallback
        Closed-form strategy used when the requested solver fails.
    sigma0, svd_tolerance, gamma_max
        Variable-damping threshold (eq. 29), zero threshold of eq. 17, SDLS clamp (rad/s).
    position_limit_gain
        Fraction of the distance to a position limit one tick may cover.
    position_limit_return
        Whether a joint beyond a position limit is driven back inside with no demand
        (``True``, mink's behaviour) or only kept from going further (``False``: the robot
        never moves by itself).
    posture_weight, posture_gain, posture_reference
        Optional low-weight posture task of the QP (weight 0 disables it).
    time_budget
        Optional QP solve budget in seconds; a slower solve is replaced by the fallback.
    input_timeout
        Optional: a shell whose last fresh reading is older than this (s) makes no demand;
        when no shell has a fresh reading, the robot decelerates to rest.
    bound_tolerance
        A QP solution is accepted if within this of the box (rad/s), then clipped exactly.
    """

    solver: str = "qp"
    backend: str = "daqp"
    damping: float = 0.1
    weights: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    direct_rotations: bool = False
    direct_rotation_gain: float | None = None
    split_rotation_translation: bool = True
    limiter: Literal["clip", "scale"] = "clip"
    fallback: str = "dls"
    sigma0: float = 1.0
    svd_tolerance: float = 1e-6
    gamma_max: float = math.pi / 4
    position_limit_gain: float = 0.5
    position_limit_return: bool = False
    posture_weight: float = 0.0
    posture_gain: float = 1.0
    posture_reference: Sequence[float] | None = None
    time_budget: float | None = None
    input_timeout: float | None = None
    bound_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        if self.solver not in SOLVERS:
            raise ValueError(f"solver must be one of {list(SOLVERS)}, got {self.solver!r}")
        if self.fallback not in STRATEGIES or self.fallback in ("inverse", "pseudo_inverse"):
            valid = sorted(set(STRATEGIES) - {"inverse", "pseudo_inverse"})
            raise ValueError(
                f"fallback must be a strategy that never fails: {valid}, got {self.fallback!r}"
            )
        if self.limiter not in LIMITERS:
            raise ValueError(f"limiter must be one of {list(LIMITERS)}, got {self.limiter!r}")
        for name in ("damping", "svd_tolerance", "posture_weight", "bound_tolerance"):
            v = getattr(self, name)
            if not (_is_real(v) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        for name in ("sigma0", "gamma_max", "posture_gain"):
            v = getattr(self, name)
            if not (_is_real(v) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        v = self.position_limit_gain
        if not (_is_real(v) and 0.0 < v <= 1.0):
            raise ValueError(f"position_limit_gain must be a number in (0, 1], got {v!r}")
        for name in ("time_budget", "input_timeout", "direct_rotation_gain"):
            v = getattr(self, name)
            if v is not None and not (_is_real(v) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be None or a finite number > 0, got {v!r}")
        for name in ("direct_rotations", "split_rotation_translation", "position_limit_return"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not isinstance(self.weights, Mapping):
            raise ValueError(
                f"weights must map shell names to (translation, rotation), got {self.weights!r}"
            )
        for shell, w in self.weights.items():
            ok = isinstance(w, (tuple, list)) and len(w) == 2
            if not (ok and all(_is_real(x) and math.isfinite(x) and x >= 0 for x in w)):
                raise ValueError(
                    f"weights[{shell!r}] must be (translation, rotation), "
                    f"two finite numbers >= 0; got {w!r}"
                )
        if self.posture_weight > 0 and self.solver != "qp":
            raise ValueError(
                f"posture_weight > 0 needs solver='qp': the closed-form strategy {self.solver!r} "
                "has no posture term"
            )


@dataclass(frozen=True, slots=True)
class StepInfo:
    """Diagnostics of one tick.

    Attributes
    ----------
    solver
        What produced the command: ``"qp/<backend>"``, a strategy name, or ``"rest"``.
    requested
        The solver that was asked for.
    status
        The solver's status text (``"solved"`` or why it failed).
    fallback
        Whether the command came from the fallback chain.
    fallback_reason
        Why the requested solver's answer was not used.
    limiter
        For closed-form commands: ``"none"``, ``"clip"``, ``"scale"`` or ``"scale->clip"``.
    active_limits
        ``"<joint>:<limit>_<lower|upper>"`` for each bound the command touches.
    flags
        Input problems handled this tick: ``reading_nonfinite:<shell>``,
        ``reading_clamped:<shell>``, ``no_reading:<shell>``, ``reading_stale:<shell>``,
        ``input_timeout``, ``q_nonfinite``, ``<limit>_unreachable:<joint>`` (the previous
        command is outside today's box: decelerating at the acceleration limit).
    active_tasks
        Task terms that made a demand.
    solve_time
        Seconds spent in the solver (QP or closed form) this tick.
    """

    solver: str
    requested: str
    status: str
    fallback: bool
    fallback_reason: str | None
    limiter: str
    active_limits: tuple[str, ...]
    flags: tuple[str, ...]
    active_tasks: tuple[str, ...]
    solve_time: float


@dataclass(frozen=True, slots=True)
class StepResult:
    """Output of :meth:`Controller.step`: ``qdot`` (nv,) to command, and ``info``."""

    qdot: Array
    info: StepInfo


class Controller:
    """Shell guidance controller: one :meth:`step` per control tick.

    Parameters
    ----------
    robot
        The robot (see :func:`shellguide.load_robot`).
    solver
        Shortcut for ``config.solver``.
    config
        Parameters; keyword arguments override its fields.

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
        **overrides: Any,
    ) -> None:
        config = config or ControllerConfig()
        valid = {f.name for f in fields(ControllerConfig)}
        unknown = set(overrides) - valid
        if unknown:
            raise ValueError(
                f"unknown controller parameter(s) {sorted(unknown)}; valid: {sorted(valid)}"
            )
        if solver is not None:
            overrides["solver"] = solver
        self.config = replace(config, **overrides) if overrides else config
        cfg = self.config
        for weighted in cfg.weights:
            if weighted not in robot.shells:
                raise ValueError(
                    f"weights: unknown shell {weighted!r}; this robot's shells are "
                    f"{sorted(robot.shells)}"
                )
        if cfg.solver == "qp" and cfg.backend not in available_backends():
            raise ValueError(
                f"QP back-end {cfg.backend!r} is not installed; available: {available_backends()}"
            )
        self.robot = robot
        nv = robot.nv
        self.nv = nv
        self.kinematics = ShellKinematics(robot)
        self.shell_tasks: dict[str, ShellTask] = {}
        for name, shell in robot.shells.items():
            w = cfg.weights.get(name)
            self.shell_tasks[name] = ShellTask(
                shell,
                nv,
                weight_translation=None if w is None else w[0],
                weight_rotation=None if w is None else w[1],
                direct_rotation=cfg.direct_rotations,
                direct_rotation_gain=cfg.direct_rotation_gain,
            )
        self.terms: list[TaskTerm] = [t for task in self.shell_tasks.values() for t in task.terms]
        self.posture: PostureTask | None = None
        if cfg.posture_weight > 0:
            given = None if cfg.posture_reference is None else _real_array(cfg.posture_reference)
            if cfg.posture_reference is not None and (
                given is None or given.shape != (robot.nq,) or not np.all(np.isfinite(given))
            ):
                raise ValueError(
                    f"posture_reference must be {robot.nq} finite joint angles, "
                    f"got {cfg.posture_reference!r}"
                )
            ref = robot.neutral() if given is None else given
            self.posture = PostureTask(nv, cfg.posture_weight, cfg.posture_gain, ref)
            self.terms.append(self.posture)
        # One stacked J and t for every term (the QP builds H and g from it in two products).
        self._stack = TermStack(self.terms)
        self._groups = [task.terms for task in self.shell_tasks.values()]
        limits: list[Limit] = [
            AccelerationLimit(robot.acceleration_limit),
            VelocityLimit(robot.velocity_limit),
        ]
        if robot.position_lower is not None and robot.position_upper is not None:
            limits.append(
                PositionLimit(
                    robot.position_lower,
                    robot.position_upper,
                    robot.acceleration_limit,
                    cfg.position_limit_gain,
                    cfg.position_limit_return,
                )
            )
        self.limits = LimitSet(limits)
        params = ClosedFormParameters(cfg.damping, cfg.sigma0, cfg.svd_tolerance, cfg.gamma_max)
        split = cfg.split_rotation_translation
        self.closed_form = (
            None if cfg.solver == "qp" else ClosedFormSolver(cfg.solver, params, split=split)
        )
        self.fallback_solver = ClosedFormSolver(cfg.fallback, params, split=split)
        self.qp = QPSolver(nv, cfg.backend, cfg.damping) if cfg.solver == "qp" else None
        self._solver_label = f"qp/{cfg.backend}" if cfg.solver == "qp" else cfg.solver
        self.qdot_prev = np.zeros(nv)
        self._buffer = np.zeros(nv)
        # Sanitised readings as Python floats (what ShellTask.update reads), None: no demand.
        self._readings: dict[str, list[float] | None] = {}
        self._clock = 0.0
        self._last_fresh: dict[str, float] = {}
        # Per-tick constants, built once: flag texts, active-task tuples by activity pattern.
        self._flag_texts = {
            name: {
                kind: f"{kind}:{name}"
                for kind in ("no_reading", "reading_nonfinite", "reading_stale", "reading_clamped")
            }
            for name in self.shell_tasks
        }
        self._active_names: dict[int, tuple[str, ...]] = {}
        self._active_labels: dict[tuple[int, str], str] = {}
        self._task_inputs = [
            (name, task, self.kinematics.jacobians[name]) for name, task in self.shell_tasks.items()
        ]
        self._shell_inputs = [
            (
                name,
                task.shell,
                (task.shell.n_dofs,),
                tuple(task.shell.translation_index.tolist()),
                tuple(task.shell.rotation_index.tolist()),
                self._flag_texts[name],
            )
            for name, task in self.shell_tasks.items()
        ]
        self._slack = np.zeros(nv)
        self._slack_upper = np.zeros(nv)

    # ------------------------------------------------------------------ public API
    def reset(self, qdot: ArrayLike | None = None) -> None:
        """Forget the previous command (acceleration limits are relative to it).

        ``qdot`` is the joint velocity the robot has now (default: at rest).
        """
        if qdot is None:
            self.qdot_prev[:] = 0.0
        else:
            arr = np.asarray(qdot, dtype=np.float64)
            if arr.shape != (self.nv,) or not np.all(np.isfinite(arr)):
                raise ValueError(f"qdot must be a finite array of shape ({self.nv},), got {arr!r}")
            self.qdot_prev[:] = arr
        self._clock = 0.0
        self._last_fresh.clear()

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
            Wrong shapes, unknown shell names, non-numeric values (strings, booleans,
            complex), ``dt`` not a finite number > 0, ``now`` not finite, malformed
            ``stamps``: programming errors; they leave the previous command and the clock
            unchanged. Numerical trouble never raises: see the fallback chain in the module
            docstring and docs/safety.md.
        """
        q_arr = self._check_inputs(q, dt)
        stamp_values = self._check_clock(now, stamps)
        flags: list[str] = []
        clock = self._clock
        self._clock = self._clock + dt if now is None else float(now)
        try:
            self._sanitise(readings, stamp_values, flags)
        except ValueError:
            self._clock = clock  # a rejected call is not a tick
            raise
        # The sum is finite exactly when every entry is (an inf or nan propagates); only an
        # overflow of finite entries needs the elementwise test.
        q_finite = math.isfinite(sum(q_arr.tolist())) or bool(np.all(np.isfinite(q_arr)))
        if not q_finite:
            flags.append("q_nonfinite")
        lim = self.limits
        lim.compute(q_arr, self.qdot_prev, dt)  # position limits ignore joints with unknown q
        for name, joints in lim.conflicts.items():
            flags.extend(f"{name}_unreachable:{self.robot.joint_names[j]}" for j in joints)
        lower, upper = lim.lower, lim.upper

        any_active = False
        mask = 0
        if q_finite:
            self.kinematics.update(q_arr)
            readings_now = self._readings
            for name, task, jacobian in self._task_inputs:
                task.update(jacobian, readings_now.get(name))
            if self.posture is not None:
                self.posture.update(q_arr)
                if "input_timeout" in flags:
                    self.posture.active = False  # no fresh input at all: brake to rest
            mask = self._active_mask()
            any_active = mask != 0
        else:
            for task in self.shell_tasks.values():
                task.deactivate()
            if self.posture is not None:
                self.posture.active = False
            mask = self._active_mask()

        fallback_reason: str | None = None
        limiter = "none"
        status = "solved"
        label = self._solver_label
        out = self._buffer
        clipped = False  # whether ``out`` already holds the command clipped to the box
        t0 = time.perf_counter()
        qdot: Array | None
        if not any_active:
            qdot, label, status = None, "rest", "no demand"
        elif self.qp is not None:
            qdot, status, fallback_reason = self._solve_qp(lower, upper, t0, out)
            clipped = qdot is not None
        else:
            assert self.closed_form is not None
            qdot, fallback_reason, limiter = self._closed_form(self.closed_form, lower, upper)

        if qdot is None and fallback_reason is not None:
            qdot, reason2, limiter = self._closed_form(self.fallback_solver, lower, upper)
            label = self.fallback_solver.name
            if qdot is None:
                label, fallback_reason = "rest", f"{fallback_reason}; fallback failed: {reason2}"
        solve_time = time.perf_counter() - t0

        if not clipped:
            if qdot is None:
                out[:] = 0.0
            else:
                out[:] = qdot
            # np.clip(out, lower, upper) as two ufuncs (np.clip's overhead dominates here).
            np.maximum(out, lower, out=out)
            np.minimum(out, upper, out=out)
        result = out.copy()
        self.qdot_prev[:] = result

        labels = self._active_labels
        active_list = []
        for key in lim.active(result):
            text = labels.get(key)
            if text is None:
                text = labels[key] = f"{self.robot.joint_names[key[0]]}:{key[1]}"
            active_list.append(text)
        active = tuple(active_list)
        info = StepInfo(
            solver=label,
            requested=self._solver_label,
            status=status,
            fallback=fallback_reason is not None,
            fallback_reason=fallback_reason,
            limiter=limiter,
            active_limits=active,
            flags=tuple(flags),
            active_tasks=self._active_names[mask],
            solve_time=solve_time,
        )
        return StepResult(result, info)

    # ------------------------------------------------------------------ internals
    def _active_mask(self) -> int:
        """Bit ``k`` set if term ``k`` is active; caches the matching tuple of term names."""
        mask = 0
        bit = 1
        for term in self.terms:
            if term.active:
                mask |= bit
            bit <<= 1
        if mask not in self._active_names:
            self._active_names[mask] = tuple(t.name for t in self.terms if t.active)
        return mask

    def _clip_within_tolerance(self, x: Array, lower: Array, upper: Array, out: Array) -> bool:
        """Write ``clip(x, lower, upper)`` into ``out``; whether ``x`` was finite and within
        ``bound_tolerance`` of the box.

        The clipping distance ``d = out - x`` gives fast accepts: ``d == 0`` (an exact solver's
        answer, on or inside the box), else ``||d||_2 <= tol``, which implies ``max |d| <= tol``
        (a nan or inf in ``x`` makes ``d`` non-zero and ``d.d`` nan or inf); only otherwise is
        the exact per-joint test run.
        """
        np.maximum(x, lower, out=out)
        np.minimum(out, upper, out=out)
        d = self._slack
        np.subtract(out, x, out=d)
        if not np.count_nonzero(d):
            return True
        tol = self.config.bound_tolerance
        with np.errstate(over="ignore", invalid="ignore"):  # a garbage x overflows d.d: inf
            if float(d @ d) <= tol * tol:
                return True
        return self._within_box(x, lower, upper)

    def _within_box(self, x: Array, lower: Array, upper: Array) -> bool:
        """``lower - tol <= x <= upper + tol`` with ``x`` finite (NaN compares false)."""
        below, above = self._slack, self._slack_upper
        np.subtract(lower, x, out=below)
        np.subtract(x, upper, out=above)
        np.maximum(below, above, out=below)
        return bool(below.max() <= self.config.bound_tolerance)

    def _solve_qp(
        self, lower: Array, upper: Array, t0: float, out: Array
    ) -> tuple[Array | None, str, str | None]:
        """``(qdot, status, None)``, or ``(None, status, reason)`` when the QP's answer is not
        usable: the back-end raised, gave no, a malformed, a non-finite or an out-of-box
        solution, or took longer than the time budget. Never raises for a back-end failure.
        On success ``out`` holds the solution clipped to the box."""
        assert self.qp is not None
        try:
            with np.errstate(all="ignore"):
                raw, status = self.qp.solve(self._stack, lower, upper, self.qdot_prev)
        except Exception as exc:  # a back-end failure is a status, never a crash
            reason = f"{self._solver_label} raised {type(exc).__name__}: {exc}"
            return None, reason, reason
        status = str(status)
        if raw is None:
            return None, status, status
        qdot = _real_array(raw)
        if qdot is None or qdot.shape != (self.nv,):
            shape = getattr(raw, "shape", None)
            return (
                None,
                status,
                (
                    f"QP returned a malformed solution ({type(raw).__name__}, shape {shape}; "
                    f"expected {self.nv} numbers)"
                ),
            )
        if not self._clip_within_tolerance(qdot, lower, upper, out):  # clipped into out
            if not np.all(np.isfinite(qdot)):
                return None, status, "QP returned a non-finite solution"
            return None, status, "QP solution violates the bounds beyond tolerance"
        budget = self.config.time_budget
        if budget is not None and time.perf_counter() - t0 > budget:
            return None, status, f"QP solve over its time budget of {budget} s"
        return qdot, status, None

    def _closed_form(
        self, solver: ClosedFormSolver, lower: Array, upper: Array
    ) -> tuple[Array | None, str | None, str]:
        try:
            with np.errstate(all="ignore"):
                solver.solve(self._groups, self._buffer)
        # ValueError included: a strategy's failure is flagged with its type, never a crash
        # (configuration mistakes are rejected at construction instead).
        except (np.linalg.LinAlgError, ValueError, ArithmeticError) as exc:
            return None, f"{solver.name}: {type(exc).__name__}: {exc}", "none"
        if not np.all(np.isfinite(self._buffer)):
            return None, f"{solver.name} returned a non-finite command", "none"
        qdot, limiter = limit_to_box(self._buffer, lower, upper, self.config.limiter)
        return qdot, None, limiter

    def _check_inputs(self, q: ArrayLike, dt: float) -> Array:
        q_arr = _real_array(q)
        if q_arr is None:
            raise ValueError(f"q must be an array of {self.robot.nq} real numbers, got {q!r}")
        if q_arr.shape != (self.robot.nq,):
            raise ValueError(f"q must have shape ({self.robot.nq},), got shape {q_arr.shape}")
        if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating, np.integer)):
            raise ValueError(f"dt must be a number of seconds > 0, got {dt!r}")
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite number of seconds > 0, got {dt!r}")
        return q_arr

    def _check_clock(
        self, now: float | None, stamps: Mapping[str, float] | None
    ) -> dict[str, float] | None:
        if now is not None and not (_is_real(now) and math.isfinite(now)):
            raise ValueError(f"now must be a finite number of seconds or None, got {now!r}")
        if stamps is None:
            return None
        if not isinstance(stamps, Mapping):
            raise ValueError(
                f"stamps must be a mapping of shell name to time (s), got {type(stamps).__name__}"
            )
        out: dict[str, float] = {}
        for name, stamp in stamps.items():
            if name not in self.shell_tasks:
                raise ValueError(
                    f"stamps: unknown shell {name!r}; "
                    f"this robot's shells are {sorted(self.shell_tasks)}"
                )
            if not _is_real(stamp):
                raise ValueError(f"stamps[{name!r}] must be a time in seconds, got {stamp!r}")
            out[name] = float(stamp)  # a non-finite stamp makes the reading stale
        return out

    def _sanitise(
        self,
        readings: Mapping[str, ArrayLike | None] | None,
        stamps: Mapping[str, float] | None,
        flags: list[str],
    ) -> None:
        if readings is None:
            readings = {}
        if not isinstance(readings, Mapping):
            raise ValueError(
                "readings must be a mapping of shell name to reading, "
                f"got {type(readings).__name__}"
            )
        for name in readings:
            if name not in self.shell_tasks:
                raise ValueError(
                    f"readings: unknown shell {name!r}; "
                    f"this robot's shells are {sorted(self.shell_tasks)}"
                )
        timeout = self.config.input_timeout
        store = self._readings
        fresh: dict[str, float] = {}  # committed only once every reading has been accepted
        for name, shell, shape, t_index, r_index, texts in self._shell_inputs:
            value = readings.get(name)
            if value is None:
                store[name] = None
                flags.append(texts["no_reading"])
                continue
            r = _real_array(value, copy=True)
            if r is None:
                raise ValueError(
                    f"readings[{name!r}] must be {shell.n_dofs} numbers {list(shell.dofs)}, "
                    f"got {value!r}"
                )
            if r.shape != shape:
                raise ValueError(
                    f"readings[{name!r}] must have shape ({shell.n_dofs},) for DOFs "
                    f"{list(shell.dofs)}, got shape {r.shape}"
                )
            # Python floats: a reading has a handful of entries, where NumPy calls cost more.
            values = r.tolist()
            if not all(map(math.isfinite, values)):
                store[name] = None
                flags.append(texts["reading_nonfinite"])
                continue
            if timeout is not None:
                stamp = self._clock if stamps is None or name not in stamps else float(stamps[name])
                if not math.isfinite(stamp) or self._clock - stamp > timeout:
                    store[name] = None
                    flags.append(texts["reading_stale"])
                    continue
                fresh[name] = stamp
            clamped = False
            if t_index:
                # math.hypot: no overflow for readings near 1e300
                norm = math.hypot(*[values[i] for i in t_index])
                if norm > shell.range_translation:
                    ti = shell.translation_index
                    r[ti] = r[ti] * (shell.range_translation / norm)
                    clamped = True
            if r_index:
                limit = shell.range_rotation
                for i in r_index:
                    if abs(values[i]) > limit:
                        ri = shell.rotation_index
                        r[ri] = np.clip(r[ri], -limit, limit)
                        clamped = True
                        break
            if clamped:
                flags.append(texts["reading_clamped"])
                values = r.tolist()
            store[name] = values
        self._last_fresh.update(fresh)
        if timeout is not None and all(v is None for v in self._readings.values()):
            newest = max(self._last_fresh.values(), default=-math.inf)
            if self._clock - newest > timeout:
                flags.append("input_timeout")


def _is_real(x: object) -> bool:
    """A real number (Python or NumPy), not a bool, string or complex."""
    real = isinstance(x, (int, float, np.integer, np.floating))
    return real and not isinstance(x, (bool, np.bool_))


def _real_array(value: object, copy: bool = False) -> Array | None:
    """``value`` as a float64 array if it holds only real numbers (no strings, booleans,
    complex numbers or objects), else ``None``."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return None
    if arr.dtype.kind not in "iuf":
        return None
    return np.array(arr, dtype=np.float64) if copy else arr.astype(np.float64, copy=False)
