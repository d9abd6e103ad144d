"""Back-ends and strategies that misbehave in ways that used to escape ``step`` or widen the
box (issue 9, items 4 and 6)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from tests.safety.support import assert_command_safe, rest_command, robot_variant

import shellguide as sg
from shellguide.solvers.backends import QPBackend, QPResult
from shellguide.solvers.strategy import ClosedFormStrategy

DT = 1e-3
Q0 = np.array([0.2, math.pi / 2, 0.1, 0.3, 0.2])
PUSH = {"link3": np.array([0.03, 0.02, 0.3]), "link5": np.array([-0.03, 0.01, 0.3])}


class WideningBackend(QPBackend):
    """Writes into the bounds (and x0) it receives and answers at the widened upper bound."""

    name = "widening"

    def solve(self, H: Any, g: Any, lb: Any, ub: Any, x0: Any) -> QPResult:
        lb -= 100.0
        ub += 100.0
        if x0 is not None:
            x0 += 50.0
        return QPResult(np.array(ub, dtype=np.float64), "solved")


def test_backend_writing_into_its_bounds_cannot_widen_the_box() -> None:
    """Before issue 9 the back-end got the limit set's own arrays, used for the final clip: a
    command 100 rad/s over the limits was accepted. Now it gets copies: its answer is outside
    the real box, rejected, and the DLS fallback is commanded."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", backend=WideningBackend())
    prev = np.zeros(robot.nv)
    for _ in range(3):
        out = ctrl.step(Q0, PUSH, DT)
        assert_command_safe(robot, out, prev, DT, Q0)
        assert out.info.fallback and out.info.solver == "dls"
        assert "violates the bounds" in (out.info.fallback_reason or "")
        prev = out.qdot


class _Unprintable:
    def __str__(self) -> str:
        raise RuntimeError("no str")

    __repr__ = __str__


class _BadArray:
    def __array__(self, *args: Any, **kwargs: Any) -> np.ndarray:
        raise RuntimeError("no array")


class OddBackend(QPBackend):
    """A back-end returning a status whose ``str()`` raises or an ``x`` whose ``__array__``
    raises."""

    name = "odd"

    def __init__(self, mode: str) -> None:
        self.mode = mode

    def solve(self, H: Any, g: Any, lb: Any, ub: Any, x0: Any) -> QPResult:
        if self.mode == "status":
            return QPResult(np.zeros(len(g)) + 1e-3, _Unprintable())  # type: ignore[arg-type]
        if self.mode == "array":
            return QPResult(_BadArray(), "solved")
        if self.mode == "memory":
            raise MemoryError
        raise AssertionError(self.mode)


def test_backend_status_whose_str_raises_does_not_escape() -> None:
    """A valid answer with a status whose ``str()`` raises: accepted, the status says it was
    unprintable (before issue 9 the exception escaped ``step``)."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", backend=OddBackend("status"))
    out = ctrl.step(Q0, PUSH, DT)
    assert_command_safe(robot, out, np.zeros(robot.nv), DT, Q0)
    assert not out.info.fallback and out.info.status.startswith("unprintable status")
    np.testing.assert_allclose(out.qdot, 1e-3)


@pytest.mark.parametrize("mode", ["array", "memory"])
def test_odd_backend_answers_fall_back(mode: str) -> None:
    """A solution whose ``__array__`` raises RuntimeError, a back-end raising MemoryError: the
    flagged DLS fallback (before issue 9 the first escaped ``step``)."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", backend=OddBackend(mode))
    out = ctrl.step(Q0, PUSH, DT)
    assert_command_safe(robot, out, np.zeros(robot.nv), DT, Q0)
    assert out.info.fallback and out.info.solver == "dls", out.info
    np.testing.assert_allclose(out.qdot, sg.Controller(robot, solver="dls").step(Q0, PUSH, DT).qdot)


@pytest.mark.parametrize("error", [RuntimeError("boom"), TypeError("bad"), MemoryError()])
@pytest.mark.parametrize("where", ["fallback", "primary"])
def test_strategy_raising_anything_ends_in_rest(
    error: BaseException, where: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A closed-form strategy raising RuntimeError, TypeError or MemoryError: the requested
    one gives the fallback, a failing fallback gives rest (before issue 9 they escaped)."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="sdls")
    assert isinstance(ctrl.strategy, ClosedFormStrategy)

    def broken(*args: Any, **kwargs: Any) -> None:
        raise error

    monkeypatch.setattr(ctrl.strategy.solver, "solve", broken)
    if where == "fallback":
        monkeypatch.setattr(ctrl.fallback_solver, "solve", broken)
    prev = np.array([1.0, -1.0, 0.01, 0.0, 3.0])
    ctrl.reset(qdot=prev)
    out = ctrl.step(Q0, PUSH, DT)
    assert_command_safe(robot, out, prev, DT, Q0)
    assert out.info.fallback
    assert type(error).__name__ in (out.info.fallback_reason or "")
    if where == "fallback":
        assert out.info.solver == "rest"
        np.testing.assert_allclose(out.qdot, rest_command(robot, prev, DT), atol=1e-15)
    else:
        assert out.info.solver == "dls"
