"""The frame task: hold or follow a frame's position and/or orientation (QP, issue 23 item 3).

For a frame ``F`` of the robot (a link, the flange, a tool frame of the URDF) with world pose
``(p, R)`` and world-aligned Jacobian ``[J_v; J_w]`` at its origin ([linear; angular],
Pinocchio's ``LOCAL_WORLD_ALIGNED``), up to three least-squares terms, each
``w ||J qdot - t||^2`` like the shell tasks' (the same weights, the same QP):

* ``position``: ``J_v qdot = k (p_ref - p)``, the frame's origin held (or led) at ``p_ref``;
* ``orientation: full``: ``J_w qdot = k log(R_ref R^T)``, the whole orientation held;
* ``orientation: axis``: one axis ``a = R a_local`` kept along a world direction ``d`` (a
  tool kept level: its z axis along the vertical it had), yaw about ``a`` left free:
  ``(I - a a^T) J_w qdot = k (a x d)`` (``a x d`` turns ``a`` towards ``d`` at rate
  ``k |a x d|``; the component of ``omega`` along ``a`` does not move ``a``).

References are the pose at the first tick the task runs (``hold``, the default) or set by
:meth:`FrameTask.set_target` (``follow``: a moving target, set every tick from Python). The
targets are continuous functions of ``q`` and the reference (no switch): the proportional
pull has gain ``k`` (1/s). The task moves the robot by itself only towards its reference,
and not at all when the input timed out (the robot then brakes to rest), as the posture task.
QP only (``closed_form = False``): the closed forms sum per-term solutions (eq. 27), which
would fight the shells.

From YAML, a controller's ``frames:`` list (:class:`FrameSpec`); from Python,
``Controller(robot, tasks=[FrameTask(robot, "flange", orientation="axis")])``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from pydantic import Field

from shellguide.core.errors import FieldError
from shellguide.model.robot import Robot
from shellguide.model.robot_file import NonNegativeNumber, PositiveNumber, Vector3
from shellguide.model.robot_file import _Strict as _StrictModel
from shellguide.tasks.task import Task, TaskTerm, TickContext

__all__ = ["FrameSpec", "FrameTask", "frame_tasks_from_specs", "parse_frame_spec"]

Array = NDArray[np.float64]


class FrameSpec(_StrictModel):
    """One entry of a controller's ``frames:`` list (the :class:`FrameTask` parameters)."""

    frame: str
    position: bool = False
    orientation: Literal["none", "full", "axis"] = "axis"
    axis: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 1.0])
    direction: Vector3 | None = None
    weight_position: NonNegativeNumber = 1.0
    weight_orientation: NonNegativeNumber = 1.0
    gain: PositiveNumber = 5.0
    name: str | None = None


class FrameTask(Task):
    """Hold or follow a frame's position and/or orientation (module docstring).

    Parameters
    ----------
    robot
        The robot; ``frame`` is any of its Pinocchio frames (``robot.model.frames``).
    frame
        The frame's name.
    position
        Whether the frame's origin is held (term ``<name>.position``, 3 rows).
    orientation
        ``"full"`` (3 rows), ``"axis"`` (one axis along a world direction, 3 rows of rank 2)
        or ``"none"`` (term ``<name>.orientation``).
    axis, direction
        For ``"axis"``: the axis in the frame (default its z) and the world direction it is
        kept along (default: where it points at the first tick).
    weight_position, weight_orientation
        QP weights (as a shell's ``weight_translation`` / ``weight_rotation``).
    gain
        ``k`` (1/s) of the pull back to the reference.
    name
        The task's name (default ``frame:<frame>``).
    """

    closed_form = False

    def __init__(
        self,
        robot: Robot,
        frame: str,
        *,
        position: bool = False,
        orientation: Literal["none", "full", "axis"] = "axis",
        axis: Sequence[float] = (0.0, 0.0, 1.0),
        direction: Sequence[float] | None = None,
        weight_position: float = 1.0,
        weight_orientation: float = 1.0,
        gain: float = 5.0,
        name: str | None = None,
    ) -> None:
        model = robot.model
        if not model.existFrame(frame):
            names = [f.name for f in model.frames if f.name != "universe"]
            raise FieldError(("frame",), f"unknown frame {frame!r}; frames are {names}")
        if orientation not in ("none", "full", "axis"):
            raise FieldError(("orientation",), f"must be none, full or axis, got {orientation!r}")
        self.name = name or f"frame:{frame}"
        self.model, self.data = model, model.createData()
        self.frame_id = int(model.getFrameId(frame))
        self.gain = float(gain)
        self.orientation = orientation
        self.axis = _unit(axis, "axis")
        self.direction = None if direction is None else _unit(direction, "direction")
        nv = robot.nv
        every = np.arange(nv)
        self.position_term = TaskTerm(f"{self.name}.position", 3, nv, every, weight_position)
        self.orientation_term = TaskTerm(
            f"{self.name}.orientation", 3, nv, every, weight_orientation
        )
        terms = []
        if position:
            terms.append(self.position_term)
        if orientation != "none":
            terms.append(self.orientation_term)
        if not terms:
            raise FieldError(("position",), "a frame task needs position and/or orientation")
        self.terms = tuple(terms)
        self.target_position: Array | None = None
        self.target_rotation: Array | None = None
        self._J = np.zeros((6, nv))

    def set_target(
        self, position: Sequence[float] | None = None, rotation: Array | None = None
    ) -> None:
        """Follow: the reference position (m, world) and/or rotation matrix (world) from now
        on (for ``orientation: axis``, the reference's image of ``axis`` is the direction)."""
        if position is not None:
            self.target_position = np.asarray(position, dtype=np.float64).copy()
        if rotation is not None:
            self.target_rotation = np.asarray(rotation, dtype=np.float64).copy()
            if self.orientation == "axis":
                self.direction = self.target_rotation @ self.axis

    def capture(self, q: Array) -> None:
        """Hold: the frame's pose at ``q`` becomes the reference (done at the first tick)."""
        placement = self._placement(q)
        self.target_position = placement.translation.copy()
        self.target_rotation = placement.rotation.copy()
        if self.direction is None:
            self.direction = placement.rotation @ self.axis

    def _placement(self, q: Array) -> pin.SE3:
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.frame_id]

    def update(self, ctx: TickContext) -> None:
        """This tick's rows and targets; no demand on an input timeout."""
        if ctx.input_timeout:
            self.deactivate()
            return
        if self.target_rotation is None or self.target_position is None:
            self.capture(ctx.q)
        assert self.target_position is not None and self.target_rotation is not None
        J = self._J
        J[:] = pin.computeFrameJacobian(
            self.model, self.data, ctx.q, self.frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        placement = self.data.oMf[self.frame_id]  # (computeFrameJacobian updates it)
        k = self.gain
        term = self.position_term
        term.jacobian[:] = J[:3]
        np.subtract(self.target_position, placement.translation, out=term.target)
        term.target *= k
        term.active = term.weight > 0.0
        term = self.orientation_term
        term.active = term.weight > 0.0 and self.orientation != "none"
        R = placement.rotation
        if self.orientation == "full":
            term.jacobian[:] = J[3:]
            term.target[:] = k * pin.log3(self.target_rotation @ R.T)
        elif self.orientation == "axis":
            assert self.direction is not None
            a = R @ self.axis
            term.jacobian[:] = (np.eye(3) - np.outer(a, a)) @ J[3:]
            term.target[:] = k * np.cross(a, self.direction)


def _unit(v: Sequence[float], what: str) -> Array:
    arr = np.asarray(v, dtype=np.float64)
    norm = float(np.linalg.norm(arr)) if arr.shape == (3,) else 0.0
    if not np.isfinite(norm) or norm < 1e-12:
        raise FieldError((what,), f"{what} must be a non-zero vector [x, y, z], got {list(v)}")
    return arr / norm


def parse_frame_spec(raw: Mapping[str, Any], k: int) -> FrameSpec:
    """Entry ``k`` of a ``frames:`` list; a :class:`FieldError` naming ``frames[k].<field>``."""
    from pydantic import ValidationError

    try:
        return FrameSpec.model_validate(dict(raw))
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = [str(p) for p in err["loc"]]
        message = str(err["msg"]).removeprefix("Value error, ")
        raise FieldError(
            ("frames", k, *loc), f"frame task {k}: {'.'.join(loc)}: {message}"
        ) from None


def frame_tasks_from_specs(robot: Robot, specs: Sequence[Mapping[str, Any]]) -> list[FrameTask]:
    """The frame tasks of a controller's ``frames:`` list; a :class:`FieldError` naming
    ``frames[k].<field>`` otherwise (an unknown frame lists the robot's)."""
    tasks = []
    for k, raw in enumerate(specs):
        spec = parse_frame_spec(raw, k)
        try:
            tasks.append(FrameTask(robot, spec.frame, **spec.model_dump(exclude={"frame"})))
        except FieldError as exc:
            raise FieldError(("frames", k, *exc.path), f"frame task {k}: {exc}") from None
    return tasks
