"""Building a controller's parts from its configuration: tasks, limits, diagnostic labels."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from shellguide.control.controller_config import ControllerConfig, shell_weights
from shellguide.control.gate import real_array
from shellguide.control.guidance_defaults import relative_damping, shell_yield
from shellguide.core.diagnostics import ActiveBound, Flag
from shellguide.core.errors import FieldError, check_shell
from shellguide.geometry import CollisionConstraint, collision_model_for
from shellguide.limits import AccelerationLimit, Limit, LimitSet, PositionLimit, VelocityLimit
from shellguide.limits.collision import CollisionLimit
from shellguide.model.robot import Robot
from shellguide.solvers.closed_form import ClosedFormParameters
from shellguide.solvers.strategy import STRATEGIES, StrategyInputs
from shellguide.tasks import AxialTask, PostureTask, ShellTask, Task, TaskTerm, TermStack
from shellguide.tasks.damping import RelativeDamping
from shellguide.tasks.dominance import ShellYield
from shellguide.tasks.frame import frame_tasks_from_specs

__all__ = [
    "CollisionWiring",
    "Labels",
    "axial_enabled",
    "build_collision",
    "build_limits",
    "build_tasks",
    "label_caches",
    "sns_levels",
    "strategy_inputs",
]


def build_tasks(
    robot: Robot, cfg: ControllerConfig, extra: Sequence[Task]
) -> tuple[dict[str, ShellTask], PostureTask | None, list[Task]]:
    """The shell tasks (one per shell), the posture task if ``posture_weight > 0``, then the
    user's tasks: ``(shell tasks by name, posture, every task in order)``."""
    for weighted in cfg.weights:
        check_shell(weighted, robot.shells, "weights")
    shell_tasks: dict[str, ShellTask] = {}
    # The objective shapes the QP's rows only (closed forms and SNS are invariant to it).
    whole_body = STRATEGIES[cfg.solver].whole_body
    objective = cfg.objective if whole_body else "least_squares"
    for name, shell in robot.shells.items():
        w = shell_weights(cfg, name)
        shell_tasks[name] = ShellTask(
            shell,
            robot.nv,
            weight_translation=w["translation"],
            weight_rotation=w["rotation"],
            weight_along=w["along"],
            weight_across=w["across"],
            objective=objective,
            direct_rotation=cfg.direct_rotations,
            direct_rotation_gain=cfg.direct_rotation_gain,
        )
    tasks: list[Task] = list(shell_tasks.values())
    ratio = shell_yield(cfg)
    if ratio > 0.0 and len(shell_tasks) > 1:  # before the axial tasks: they follow the ramps
        tasks.append(ShellYield(list(shell_tasks.values()), ratio))
    if whole_body and axial_enabled(cfg):
        others = list(shell_tasks.values())
        for name, shell_task in shell_tasks.items():
            tasks.append(AxialTask(shell_task, shell_weights(cfg, name)["axial"], others))
    rho = relative_damping(cfg)
    if rho > 0.0:
        tasks.append(RelativeDamping(list(shell_tasks.values()), rho))
    posture = None
    if cfg.posture_weight > 0:
        ref = cfg.posture_reference
        given = None if ref is None else real_array(ref)
        if ref is not None and (
            given is None or given.shape != (robot.nq,) or not np.all(np.isfinite(given))
        ):
            raise FieldError(
                ("posture_reference",),
                f"posture_reference must be {robot.nq} finite joint angles, got {ref!r}",
            )
        reference = robot.neutral() if given is None else given
        posture = PostureTask(robot.nv, cfg.posture_weight, cfg.posture_gain, reference)
        tasks.append(posture)
    if cfg.frames:
        if not whole_body:
            raise FieldError(("frames",), f"frame tasks need solver='qp', got {cfg.solver!r}")
        tasks.extend(frame_tasks_from_specs(robot, cfg.frames))
    for task in extra:
        if not isinstance(task, Task):
            raise ValueError(f"tasks must be shellguide.tasks.Task objects, got {task!r}")
        for term in task.terms:
            if term.jacobian.shape[1] != robot.nv:
                raise ValueError(
                    f"task {task.name!r}: term {term.name!r} has {term.jacobian.shape[1]} "
                    f"columns, the robot has nv = {robot.nv}"
                )
        tasks.append(task)
    return shell_tasks, posture, tasks


def axial_enabled(cfg: ControllerConfig) -> bool:
    """Whether the QP gets the axial tasks: ``cfg.axial``, by default on for the
    ``direction`` objective and off for ``least_squares``."""
    return cfg.objective == "direction" if cfg.axial is None else bool(cfg.axial)


def sns_levels(shell_tasks: dict[str, ShellTask], tasks: Sequence[Task]) -> list[TaskTerm]:
    """SNS priorities: every shell's translation, then every shell's rotation, then the
    other closed-form tasks' terms (in task order)."""
    levels = [t.translation for t in shell_tasks.values()]
    levels += [t.rotation for t in shell_tasks.values()]
    for task in tasks:
        if task.closed_form and not isinstance(task, ShellTask):
            levels.extend(task.terms)
    return levels


def strategy_inputs(
    cfg: ControllerConfig,
    stack: TermStack,
    shell_tasks: dict[str, ShellTask],
    tasks: Sequence[Task],
    arrays: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
    collision: CollisionLimit | None = None,
) -> StrategyInputs:
    """What the registry's factories build a controller's strategy and fallback from;
    ``arrays`` are the controller's previous command, limit box ``[lower; upper]`` and
    command buffer (updated in place every tick)."""
    qdot_prev, box, out = arrays
    nv = len(qdot_prev)
    return StrategyInputs(
        nv=nv,
        stack=stack,
        groups=[task.terms for task in tasks if task.closed_form],
        levels=sns_levels(shell_tasks, tasks),
        objective_tasks=[t for t in tasks if t.has_objective],
        qdot_prev=qdot_prev,
        box=box,
        out=out,
        closed_form=ClosedFormParameters(cfg.damping, cfg.sigma0, cfg.svd_tolerance, cfg.gamma_max),
        split_rotation_translation=cfg.split_rotation_translation,
        limiter=cfg.limiter,
        backend=cfg.backend,
        # the relative damping task (tasks.damping) replaces the QP's own when it is on
        damping=0.0 if relative_damping(cfg) > 0.0 else cfg.damping,
        bound_tolerance=cfg.bound_tolerance,
        time_budget=cfg.time_budget,
        collision=collision,
    )


def build_limits(robot: Robot, cfg: ControllerConfig, extra: Sequence[Limit]) -> LimitSet:
    """Acceleration, velocity, position (if the robot has position limits), then ``extra``."""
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
                # the common case (no joint near a limit) skips the position box (exactly)
                speed_bound=robot.velocity_limit,
            )
        )
    for lim in extra:
        if not isinstance(lim, Limit) or lim.lower.shape != (robot.nv,):
            raise ValueError(
                f"limits must be shellguide.limits.Limit objects over {robot.nv} joints, "
                f"got {lim!r}"
            )
        limits.append(lim)
    return LimitSet(limits)


class Labels:
    """Diagnostic values built once and reused every tick (no formatting per tick)."""

    def __init__(self, robot: Robot, terms: Sequence[TaskTerm]) -> None:
        self.joint_names = robot.joint_names
        self.terms = tuple(terms)
        self._tasks: dict[int, tuple[str, ...]] = {}
        self._bounds: dict[tuple[int, str, str], ActiveBound] = {}
        self._unreachable: dict[tuple[str, int], Flag] = {}

    def active_tasks(self, mask: int) -> tuple[str, ...]:
        """Names of the terms whose bit is set in ``mask``."""
        names = self._tasks.get(mask)
        if names is None:
            names = tuple(t.name for k, t in enumerate(self.terms) if mask >> k & 1)
            self._tasks[mask] = names
        return names

    def active_bounds(self, keys: Sequence[tuple[int, str, str]]) -> tuple[ActiveBound, ...]:
        """The :class:`ActiveBound` of each ``(joint, limit, side)``."""
        out = []
        for key in keys:
            bound = self._bounds.get(key)
            if bound is None:
                bound = self._bounds[key] = ActiveBound(self.joint_names[key[0]], *key)
            out.append(bound)
        return tuple(out)

    def unreachable(self, limit: str, joint: int) -> Flag:
        """The ``<limit>_unreachable:<joint>`` flag."""
        flag = self._unreachable.get((limit, joint))
        if flag is None:
            flag = Flag("unreachable", self.joint_names[joint], limit)
            self._unreachable[(limit, joint)] = flag
        return flag


def label_caches(robot: Robot, terms: Sequence[TaskTerm]) -> Labels:
    """The :class:`Labels` of a controller."""
    return Labels(robot, terms)


def build_collision(robot: Robot, cfg: ControllerConfig) -> CollisionWiring | None:
    """The collision limit (docs/obstacles.md) when the robot file has a ``collision:``
    section or there is an obstacle (robot file or ``cfg.obstacles``); else ``None``."""
    model = collision_model_for(robot, cfg.obstacles)
    if model is None:
        return None
    constraint = CollisionConstraint(
        model,
        safety_distance=cfg.safety_distance,
        influence_distance=cfg.influence_distance,
        damper_gain=cfg.damper_gain,
    )
    limit = CollisionLimit(constraint, robot.nv, len(constraint.rows.lower))
    return CollisionWiring(limit, constraint)


class CollisionWiring:
    """The controller's collision limit, its rows per tick and its flags.

    Per tick, :meth:`compute` fills the rows after the box (before the solve; a failure of
    the geometry makes the tick rest: :meth:`compute` returns ``False`` and flags
    ``limit_failed:collision``) and :meth:`flag` adds, after the command is chosen, a
    ``collision:<a>-<b>`` flag per pair whose row the command is on (the tick was constrained)
    and ``collision_relaxed:<a>-<b>`` per pair relaxed to the box.
    """

    def __init__(self, limit: CollisionLimit, constraint: CollisionConstraint) -> None:
        self.limit = limit
        self.constraint = constraint
        names = [f"{p.name_a}-{p.name_b}" for p in constraint.collision.pairs]
        self._binding = [Flag("collision", n) for n in names]
        self._relaxed = [Flag("collision_relaxed", n) for n in names]
        self._failed = Flag("limit_failed", limit.name)

    def compute(
        self,
        q: NDArray[np.float64],
        qdot_prev: NDArray[np.float64],
        dt: float,
        box: tuple[NDArray[np.float64], NDArray[np.float64]],
        flags: list[Flag],
    ) -> bool:
        """This tick's rows against the box ``(lower, upper)``; whether they could be built."""
        limit = self.limit
        if not np.all(np.isfinite(q)):  # no task runs either: the command is the box's rest
            limit.rows.count = 0
            return True
        try:
            with np.errstate(all="ignore"):
                limit.compute(q, qdot_prev, dt, *box)
            ok = bool(np.all(np.isfinite(limit.rows.active()[0])))
        except Exception:  # a geometry failure must not take the tick down: rest
            ok = False
        if not ok:
            limit.rows.count = 0
            flags.append(self._failed)
        return ok

    def flag(self, qdot: NDArray[np.float64], flags: list[Flag]) -> None:
        """The ``collision`` flags of the command ``qdot`` (class docstring)."""
        rows = self.limit.rows
        if rows.count == 0:
            return
        pairs = self.constraint.rows.pairs[rows.source[: rows.count]]
        for k in sorted(set(pairs[rows.binding(qdot)].tolist())):
            flags.append(self._binding[k])
        if rows.relaxed.any():
            for k in sorted(set(pairs[rows.relaxed[: rows.count]].tolist())):
                flags.append(self._relaxed[k])
