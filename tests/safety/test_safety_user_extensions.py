"""User tasks and limits (``Controller(tasks=..., limits=...)``) that fail cannot take the
tick down: the command stays finite and inside the built-in box, and ``info`` says which
extension failed (docs/safety.md, guarantee "user extensions")."""

from __future__ import annotations

import numpy as np
import pytest
from tests.safety.support import assert_command_safe

import shellguide as sg
from shellguide.limits import Limit

Q0 = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])
PUSH = {"link3": [0.02, 0.0, 0.0]}
DT = 0.001
SOLVERS = ("qp", "dls", "sns")


class _BadLimit(Limit):
    """A user limit whose bounds are NaN (``mode="nan"``) or whose compute raises."""

    name = "bad"

    def __init__(self, nv: int, mode: str) -> None:
        super().__init__(nv)
        self.mode = mode

    def compute_bounds(self, q: np.ndarray, qdot_prev: np.ndarray, dt: float) -> None:
        if self.mode == "raise":
            raise RuntimeError("limit broke")
        self.lower[:] = np.nan
        self.upper[:] = np.nan


class _BadTask(sg.Task):
    """A user task whose update raises, or (QP) whose objective block raises."""

    closed_form = False

    def __init__(self, where: str) -> None:
        self.name = "bad_task"
        self.terms = ()
        self.where = where
        self.has_objective = where == "objective"

    def update(self, ctx: sg.TickContext) -> None:
        if self.where == "update":
            raise RuntimeError("task broke")

    def add_objective(self, H: np.ndarray, g: np.ndarray) -> None:
        raise MemoryError("objective broke")


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("mode", ["nan", "raise"])
def test_failing_user_limit_is_no_constraint_and_flagged(
    paper_robot: sg.Robot, solver: str, mode: str
) -> None:
    bad = sg.Controller(paper_robot, solver=solver, limits=[_BadLimit(paper_robot.nv, mode)])
    ref = sg.Controller(paper_robot, solver=solver, engine="python")  # as bad's (user limit)
    prev = np.zeros(paper_robot.nv)
    for _ in range(5):
        out, expected = bad.step(Q0, PUSH, DT), ref.step(Q0, PUSH, DT)
        assert_command_safe(paper_robot, out, prev, DT)
        assert "limit_failed:bad" in out.info.flags
        np.testing.assert_array_equal(out.qdot, expected.qdot)  # the other limits still hold
        assert np.linalg.norm(out.qdot) > 0.0  # the push is still followed
        prev = out.qdot


@pytest.mark.parametrize("solver", SOLVERS)
def test_user_task_whose_update_raises_is_deactivated_and_flagged(
    paper_robot: sg.Robot, solver: str
) -> None:
    ctrl = sg.Controller(paper_robot, solver=solver, tasks=[_BadTask("update")])
    out = ctrl.step(Q0, PUSH, DT)
    assert_command_safe(paper_robot, out, np.zeros(paper_robot.nv), DT)
    assert "task_failed:bad_task" in out.info.flags
    assert np.linalg.norm(out.qdot) > 0.0  # the shell tasks still drive the robot


def test_user_objective_that_raises_ends_in_the_fallback(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot, solver="qp", tasks=[_BadTask("objective")])
    out = ctrl.step(Q0, PUSH, DT)
    assert_command_safe(paper_robot, out, np.zeros(paper_robot.nv), DT)
    assert out.info.fallback
    assert "MemoryError" in (out.info.fallback_reason or "")
    assert np.linalg.norm(out.qdot) > 0.0
