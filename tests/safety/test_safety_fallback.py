"""A failing, missing or slow QP back-end, or a failing strategy, yields the flagged fallback."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.safety.support import (
    QP_BACKENDS,
    SAFETY,
    assert_command_safe,
    configurations,
    dts,
    position_limits_of,
    previous_commands,
    readings_for,
    rest_command,
    robot_variant,
    robots,
)

import shellguide as sg
from shellguide.solvers import backends
from shellguide.solvers.backends import QPBackend, QPResult, available_backends
from shellguide.solvers.strategy import ClosedFormStrategy


class FakeBackend(QPBackend):
    """A QP back-end that misbehaves in one chosen way."""

    name = "fake"

    def __init__(self, mode: str, nv: int) -> None:
        self.mode = mode
        self.nv = nv
        self.calls = 0

    def solve(self, H: Any, g: Any, lb: Any, ub: Any, x0: Any) -> Any:
        self.calls += 1
        answer = self._answer(lb, ub)
        return answer if self.mode == "bad_tuple" else QPResult(*answer)

    def _answer(self, lb: Any, ub: Any) -> Any:
        mode, nv = self.mode, self.nv
        if mode == "raises":
            raise RuntimeError("solver crashed")
        if mode == "raises_linalg":
            raise np.linalg.LinAlgError("matrix not positive definite")
        if mode == "nan":
            return np.full(nv, np.nan), "solved"
        if mode == "inf":
            return np.full(nv, np.inf), "solved"
        if mode == "out_of_bounds":
            return np.asarray(ub) + 1.0, "solved"
        if mode == "far_out":
            return np.full(nv, 1e300), "solved"
        if mode == "wrong_shape":
            return np.zeros(nv + 2), "solved"
        if mode == "scalar":
            return np.float64(0.0), "solved"
        if mode == "matrix":
            return np.zeros((nv, nv)), "solved"
        if mode == "list":
            return [0.0] * nv, "solved"
        if mode == "strings":
            return np.array(["x"] * nv), "solved"
        if mode == "object":
            return object(), "solved"
        if mode == "none_status":
            return None, "fake gave up"
        if mode == "bad_tuple":
            return None  # not even a QPResult
        if mode == "slow":
            time.sleep(0.003)
            return np.clip(np.zeros(nv), lb, ub), "solved"
        if mode == "slightly_out":
            return np.asarray(ub) + 1e-8, "solved"
        raise AssertionError(mode)


FAILURES = [
    "raises",
    "raises_linalg",
    "nan",
    "inf",
    "out_of_bounds",
    "far_out",
    "wrong_shape",
    "scalar",
    "matrix",
    "strings",
    "object",
    "none_status",
    "bad_tuple",
]

Q_PUSH = np.array([0.0, np.pi / 2, 0.0, 0.3, 0.2])
R_PUSH = {"link3": np.array([0.02, 0.01, 0.1]), "link5": np.array([-0.01, 0.0, 0.05])}


def _fallback_reference(
    robot: sg.Robot, prev: np.ndarray, q: np.ndarray, readings: dict[str, Any], dt: float
) -> np.ndarray:
    """What the fallback chain's first stage (damped least squares + clip) commands."""
    ref = sg.Controller(robot, solver="dls")
    ref.reset(qdot=prev)
    return ref.step(q, readings, dt).qdot


@pytest.mark.parametrize("mode", FAILURES)
def test_failing_backend_gives_the_flagged_fallback(mode: str) -> None:
    robot = robot_variant("paper")
    fake = FakeBackend(mode, robot.nv)
    ctrl = sg.Controller(robot, solver="qp", backend=fake)
    prev = np.array([0.5, -0.2, 0.0, 1.0, -1.0])
    ctrl.reset(qdot=prev)
    out = ctrl.step(Q_PUSH, R_PUSH, 0.001)
    assert fake.calls == 1
    assert out.info.fallback
    assert out.info.fallback_reason
    assert out.info.solver == "dls"
    assert out.info.requested == "qp/fake"
    assert_command_safe(robot, out, prev, 0.001, Q_PUSH)
    np.testing.assert_allclose(
        out.qdot, _fallback_reference(robot, prev, Q_PUSH, R_PUSH, 0.001), atol=1e-12
    )


def test_solution_within_tolerance_is_accepted_and_clipped() -> None:
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", backend=FakeBackend("slightly_out", robot.nv))
    out = ctrl.step(Q_PUSH, R_PUSH, 0.001)
    assert not out.info.fallback
    assert_command_safe(robot, out, np.zeros(robot.nv), 0.001, Q_PUSH)
    np.testing.assert_allclose(out.qdot, ctrl.limits.upper, atol=0)


def test_time_budget_overrun_gives_the_flagged_fallback() -> None:
    robot = robot_variant("paper")
    ctrl = sg.Controller(
        robot,
        solver="qp",
        time_budget=1e-3,
        backend=FakeBackend("slow", robot.nv),
        reading_time_constant=0.0,  # the reference answers the raw readings
    )
    out = ctrl.step(Q_PUSH, R_PUSH, 0.001)
    assert out.info.fallback
    assert "time budget" in (out.info.fallback_reason or "")
    assert out.info.solver == "dls"
    np.testing.assert_allclose(
        out.qdot, _fallback_reference(robot, np.zeros(5), Q_PUSH, R_PUSH, 0.001), atol=1e-12
    )


@pytest.mark.parametrize("backend", QP_BACKENDS)
def test_real_backend_within_a_generous_budget_is_not_replaced(backend: str) -> None:
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", backend=backend, time_budget=10.0)
    out = ctrl.step(Q_PUSH, R_PUSH, 0.001)
    assert not out.info.fallback, out.info
    assert out.info.solver == f"qp/{backend}"


@pytest.mark.parametrize("backend", ["clarabel_not_here", "piqp_missing", "", "DAQP"])
def test_missing_backend_is_a_value_error_at_construction(backend: str) -> None:
    assert backend not in available_backends()
    with pytest.raises(ValueError, match=r"QP back-end .* is not installed; available: \["):
        sg.Controller(robot_variant("paper"), solver="qp", backend=backend)


def test_uninstalled_qpsolvers_backend_is_a_value_error(monkeypatch: pytest.MonkeyPatch) -> None:
    """A back-end that is not installed here (simulated by hiding osqp from the probes and
    from qpsolvers): the specific error, still a ValueError."""
    import qpsolvers

    monkeypatch.setattr(
        qpsolvers, "available_solvers", [s for s in qpsolvers.available_solvers if s != "osqp"]
    )
    monkeypatch.setattr(backends, "_qpsolvers_names", None)
    real = backends._installed
    monkeypatch.setattr(backends, "_installed", lambda module: module != "osqp" and real(module))
    with pytest.raises(sg.BackendNotInstalledError, match=r"'osqp' is not installed"):
        sg.Controller(robot_variant("paper"), solver="qp", backend="osqp")
    assert "osqp" not in available_backends()


def test_failing_fallback_gives_rest(monkeypatch: pytest.MonkeyPatch) -> None:
    """Both the requested solver and the fallback fail: the command closest to rest."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", backend=FakeBackend("raises", robot.nv))

    def broken(*args: Any, **kwargs: Any) -> None:
        raise np.linalg.LinAlgError("SVD did not converge")

    monkeypatch.setattr(ctrl.fallback_solver, "solve", broken)
    prev = np.array([1.0, -1.0, 0.01, 0.0, 3.0])
    ctrl.reset(qdot=prev)
    out = ctrl.step(Q_PUSH, R_PUSH, 0.001)
    assert out.info.solver == "rest"
    assert out.info.fallback
    assert "fallback failed" in (out.info.fallback_reason or "")
    np.testing.assert_allclose(out.qdot, rest_command(robot, prev, 0.001), atol=1e-15)


def test_fallback_that_returns_nan_gives_rest(monkeypatch: pytest.MonkeyPatch) -> None:
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="sdls")
    assert isinstance(ctrl.strategy, ClosedFormStrategy)

    def nan_solve(groups: Any, out: np.ndarray) -> None:
        out[:] = np.nan

    monkeypatch.setattr(ctrl.strategy.solver, "solve", nan_solve)
    monkeypatch.setattr(ctrl.fallback_solver, "solve", nan_solve)
    out = ctrl.step(Q_PUSH, R_PUSH, 0.001)
    assert out.info.solver == "rest"
    np.testing.assert_array_equal(out.qdot, np.zeros(5))


@pytest.mark.parametrize("solver", ["inverse", "pseudo_inverse"])
def test_singular_closed_form_falls_back(solver: str) -> None:
    """The inverse needs a square W; the pseudo-inverse needs full rank (q = 0 is singular
    for the link-3 translation): both fall back to DLS, flagged."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver=solver)
    q = np.zeros(5)
    out = ctrl.step(q, {"link3": [0.02, 0.0, 0.0]}, 0.001)
    assert out.info.fallback
    assert out.info.solver == "dls"
    assert solver in (out.info.fallback_reason or "")
    np.testing.assert_allclose(
        out.qdot,
        _fallback_reference(robot, np.zeros(5), q, {"link3": [0.02, 0.0, 0.0]}, 0.001),
        atol=1e-12,
    )


@settings(SAFETY, max_examples=150)
@given(data=st.data())
def test_random_backend_failures_are_safe(data: st.DataObject) -> None:
    """150 examples: any failure mode, on random robots, poses, readings, dt and previous
    commands, gives a safe, flagged command (or no demand at all) and never raises."""
    robot = data.draw(robots(), label="robot")
    q = data.draw(configurations(robot), label="q")
    readings = data.draw(readings_for(robot), label="readings")
    dt = data.draw(dts, label="dt")
    prev = data.draw(previous_commands(robot), label="qdot_prev")
    mode = data.draw(st.sampled_from(FAILURES), label="mode")
    ctrl = sg.Controller(robot, solver="qp", backend=FakeBackend(mode, robot.nv))
    ctrl.reset(qdot=prev)
    out = ctrl.step(q, readings, dt)
    assert_command_safe(robot, out, prev, dt, q)
    if out.info.active_tasks:
        assert out.info.fallback and out.info.solver == "dls", out.info
    else:
        lo, hi = position_limits_of(robot)
        if np.all((q >= lo) & (q <= hi)):
            np.testing.assert_allclose(out.qdot, rest_command(robot, prev, dt), atol=1e-12)


@pytest.mark.parametrize(
    "exc",
    [
        np.linalg.LinAlgError("SVD did not converge"),
        ValueError("bad"),
        FloatingPointError("overflow"),
        ZeroDivisionError("float division"),
        OverflowError("math range error"),
    ],
    ids=lambda e: type(e).__name__,
)
def test_closed_form_numerical_exception_falls_back(
    exc: Exception, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A closed-form strategy that fails numerically (whatever the exception) is replaced by
    the fallback, flagged."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="variable_damping_svd")
    assert isinstance(ctrl.strategy, ClosedFormStrategy)

    def failing(*args: Any, **kwargs: Any) -> None:
        raise exc

    monkeypatch.setattr(ctrl.strategy.solver, "solve", failing)
    out = ctrl.step(Q_PUSH, R_PUSH, 0.001)
    assert out.info.fallback and out.info.solver == "dls"
    assert type(exc).__name__ in (out.info.fallback_reason or "") or str(exc) in (
        out.info.fallback_reason or ""
    )
    np.testing.assert_allclose(
        out.qdot, _fallback_reference(robot, np.zeros(5), Q_PUSH, R_PUSH, 0.001), atol=1e-12
    )
