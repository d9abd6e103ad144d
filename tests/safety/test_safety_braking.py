"""Braking: input timeout, unknown q, and limits tightened at run time, over many ticks."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.safety.support import (
    SAFETY,
    SOLVER_CASES,
    SOLVER_IDS,
    assert_command_safe,
    make_controller,
    rest_command,
    robot_variant,
)

import shellguide as sg
from shellguide.control.gate import FUTURE_TOLERANCE

DT = 1e-3
Q0 = np.array([0.2, math.pi / 2, 0.1, 0.3, 0.2])
PUSH = {"link3": np.array([0.03, 0.02, 0.3]), "link5": np.array([-0.03, 0.01, 0.3])}


def _brake_and_check(
    robot: sg.Robot, ctrl: sg.Controller, q: np.ndarray, prev: np.ndarray, tick: Any, max_ticks: int
) -> tuple[int, np.ndarray]:
    """Run ``tick(k) -> StepResult`` until rest; every tick must be the rest command (braking
    at exactly ``a_max`` per joint, speeds never growing). Returns ticks taken and final q."""
    # The ticks braking at a_max takes from prev (ceil(|prev| / (a_max dt)), give or take the
    # last bits of prev: counted on the rest commands themselves).
    expected_ticks, braked = 0, prev.copy()
    while braked.any() and expected_ticks <= max_ticks:
        braked = rest_command(robot, braked, DT)
        expected_ticks += 1
    for k in range(max_ticks):
        out = tick(k, q)
        assert_command_safe(robot, out, prev, DT, q)
        np.testing.assert_allclose(out.qdot, rest_command(robot, prev, DT), atol=1e-12)
        assert np.all(np.abs(out.qdot) <= np.abs(prev) + 1e-15)
        q = q + out.qdot * DT
        prev = out.qdot
        if not prev.any():
            assert k + 1 == expected_ticks, (k + 1, expected_ticks)
            return k + 1, q
    raise AssertionError(f"not at rest after {max_ticks} ticks: {prev}")


def _drive(
    ctrl: sg.Controller, robot: sg.Robot, ticks: int, **kw: Any
) -> tuple[np.ndarray, np.ndarray]:
    q, prev = Q0.copy(), np.zeros(robot.nv)
    for k in range(ticks):
        out = ctrl.step(
            q,
            PUSH,
            DT,
            **({"now": k * DT, "stamps": {n: k * DT for n in PUSH}} if kw.get("stamped") else {}),
        )
        assert_command_safe(robot, out, prev, DT, q)
        q, prev = q + out.qdot * DT, out.qdot
    assert np.max(np.abs(prev)) > 0.5, prev  # really moving before the input stops
    return q, prev


@pytest.mark.parametrize("posture_weight", [0.0, 0.05])
@pytest.mark.parametrize(("solver", "backend"), SOLVER_CASES, ids=SOLVER_IDS)
def test_input_timeout_brakes_to_rest(solver: str, backend: str, posture_weight: float) -> None:
    """Stamped readings stop being fresh: once older than the timeout the shells are stale,
    ``input_timeout`` is flagged and the robot brakes to rest at its acceleration limits, and
    stays there (even with a posture task, which would otherwise keep it moving)."""
    robot = robot_variant("paper")
    timeout = 0.0505  # between two ticks: no rounding question
    if posture_weight > 0 and solver != "qp":
        # the posture task is the QP's: a closed form asked for one is a configuration error
        with pytest.raises(ValueError, match="posture_weight > 0 needs solver='qp'"):
            make_controller(robot, solver, backend, posture_weight=posture_weight)
        return
    ctrl = make_controller(
        robot, solver, backend, input_timeout=timeout, posture_weight=posture_weight
    )
    q, prev = _drive(ctrl, robot, 300, stamped=True)
    last = 299 * DT
    k0 = 300
    # Readings keep arriving with the old stamp: fresh until the timeout passes.
    n_fresh = 0
    while True:
        now = k0 * DT
        out = ctrl.step(q, PUSH, DT, now=now, stamps={n: last for n in PUSH})
        assert_command_safe(robot, out, prev, DT, q)
        q, prev, k0 = q + out.qdot * DT, out.qdot, k0 + 1
        if now - last > timeout:
            assert "input_timeout" in out.info.flags, out.info
            assert {f"reading_stale:{n}" for n in PUSH} <= set(out.info.flags)
            break
        assert "input_timeout" not in out.info.flags
        n_fresh += 1
    assert n_fresh == 50

    # That tick already braked; keep going until rest, then stay at rest.
    def tick(k: int, q: np.ndarray) -> sg.StepResult:
        out = ctrl.step(q, PUSH, DT, now=(k0 + k) * DT, stamps={n: last for n in PUSH})
        assert "input_timeout" in out.info.flags
        return out

    n, q = _brake_and_check(robot, ctrl, q, prev, tick, 2000)
    for k in range(50):
        out = tick(n + k, q)
        np.testing.assert_array_equal(out.qdot, np.zeros(robot.nv))
    # A fresh reading resumes guidance.
    out = ctrl.step(q, PUSH, DT, now=(k0 + n + 50) * DT)
    assert "input_timeout" not in out.info.flags and out.info.active_tasks
    assert np.any(out.qdot != 0.0)


@pytest.mark.parametrize("how", ["left_out", "none", "nan"])
def test_readings_stopping_brakes_to_rest(how: str) -> None:
    """Without a timeout: readings that stop (left out, None, NaN) make no demand at once,
    flagged each tick; the robot brakes to rest at its acceleration limits."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp")
    q, prev = _drive(ctrl, robot, 300)
    value = {
        "left_out": {},
        "none": dict.fromkeys(PUSH),
        "nan": {n: np.full(3, np.nan) for n in PUSH},
    }[how]
    flag = {"left_out": "no_reading", "none": "no_reading", "nan": "reading_nonfinite"}[how]

    def tick(k: int, q: np.ndarray) -> sg.StepResult:
        out = ctrl.step(q, value, DT)
        assert {f"{flag}:{n}" for n in PUSH} <= set(out.info.flags)
        return out

    _brake_and_check(robot, ctrl, q, prev, tick, 2000)


@settings(SAFETY, max_examples=80)
@given(
    timeout=st.sampled_from([1e-3, 0.01, 0.1, 1.0]),
    lag_factor=st.sampled_from([0.0, 0.5, 0.999, 1.001, 2.0, 1e6, -1.0]),
    now=st.sampled_from([0.0, 1.0, 1e6]),
    stale_shell=st.sampled_from(["link3", "link5"]),
)
def test_stale_reading_makes_no_demand(
    timeout: float, lag_factor: float, now: float, stale_shell: str
) -> None:
    """80 examples: a reading whose stamp lags ``now`` by more than the timeout acts exactly
    as if it were left out (flagged ``reading_stale``), and so does one stamped more than
    ``FUTURE_TOLERANCE`` ahead of ``now`` (flagged ``reading_future``); within the timeout (or
    up to the tolerance ahead) it counts like a fresh one."""
    robot = robot_variant("paper")
    lag = lag_factor * timeout
    cases = [
        (PUSH, {stale_shell: now - lag}),
        ({n: r for n, r in PUSH.items() if n != stale_shell}, None),
        (PUSH, None),
    ]
    outs = []
    for readings, stamps in cases:
        ctrl = sg.Controller(robot, solver="qp", input_timeout=timeout)
        outs.append(ctrl.step(Q0, readings, DT, now=now, stamps=stamps))
    stale_out, without, fresh = outs
    if lag > timeout:
        assert f"reading_stale:{stale_shell}" in stale_out.info.flags
        np.testing.assert_array_equal(stale_out.qdot, without.qdot)
    elif -lag > FUTURE_TOLERANCE:
        assert f"reading_future:{stale_shell}" in stale_out.info.flags
        np.testing.assert_array_equal(stale_out.qdot, without.qdot)
    else:
        assert f"reading_stale:{stale_shell}" not in stale_out.info.flags
        np.testing.assert_array_equal(stale_out.qdot, fresh.qdot)
    assert "input_timeout" not in stale_out.info.flags  # the other shell is fresh


def test_internal_clock_starts_at_reset() -> None:
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", input_timeout=0.01)
    for _ in range(100):
        out = ctrl.step(Q0, PUSH, DT, stamps=dict.fromkeys(PUSH, 0.0))
    assert "input_timeout" in out.info.flags
    ctrl.reset()
    out = ctrl.step(Q0, PUSH, DT, stamps=dict.fromkeys(PUSH, 0.0))
    assert "input_timeout" not in out.info.flags


@pytest.mark.parametrize("posture_weight", [0.0, 0.05])
@pytest.mark.parametrize("limits", [None, ((0.5, 2.0),) * 5], ids=["free", "limits_exclude_0"])
def test_non_finite_q_brakes_to_rest(posture_weight: float, limits: Any) -> None:
    """With q unknown (NaN/inf) nothing can be evaluated: no task, no position limit (q = 0
    may lie outside them); flagged ``q_nonfinite``, the robot brakes at its acceleration
    limits."""
    robot = robot_variant("paper", position_limits=limits)
    ctrl = sg.Controller(robot, solver="qp", posture_weight=posture_weight)
    prev = np.array([1.0, -2.0, 0.5, 0.0, 3.0])
    ctrl.reset(qdot=prev)
    q = np.array([np.nan, 1.0, 1.0, np.inf, 1.0])

    def tick(k: int, q_now: np.ndarray) -> sg.StepResult:
        out = ctrl.step(q, PUSH, DT)
        assert "q_nonfinite" in out.info.flags
        assert out.info.solver == "rest" and not out.info.active_tasks
        return out

    _brake_and_check(robot, ctrl, q, prev, tick, 2000)


@pytest.mark.parametrize(("solver", "backend"), SOLVER_CASES, ids=SOLVER_IDS)
def test_tightened_limits_decelerate_at_the_acceleration_limit(solver: str, backend: str) -> None:
    """The robot moves at 3x (and 1.2x) today's velocity limits (limits tightened at run
    time): every joint is flagged ``velocity_unreachable`` and slows down by exactly
    ``a_max dt`` per tick until inside the limits, whatever the shells ask."""
    robot = robot_variant("paper", velocity_scale=0.25)
    v, a_step = robot.velocity_limit, robot.acceleration_limit * DT
    ctrl = make_controller(robot, solver, backend)
    prev = np.array([3.0, -3.0, 1.2, -1.2, 3.0]) * v
    ctrl.reset(qdot=prev)
    q = Q0.copy()
    for _ in range(5000):
        out = ctrl.step(q, PUSH, DT)
        assert_command_safe(robot, out, prev, DT, q)
        outside = np.abs(prev) - a_step > v + 1e-12
        for j in np.flatnonzero(outside):
            assert f"velocity_unreachable:{robot.joint_names[j]}" in out.info.flags
            assert abs(out.qdot[j]) == pytest.approx(abs(prev[j]) - a_step[j], abs=1e-12)
        q, prev = q + out.qdot * DT, out.qdot
        if not outside.any():
            break
    else:
        raise AssertionError("never got back inside the velocity limits")
    assert np.all(np.abs(prev) <= v + 1e-9)
    out = ctrl.step(q, PUSH, DT)
    assert not [f for f in out.info.flags if "unreachable" in f]


def test_handover_to_a_controller_with_tighter_limits() -> None:
    """A new controller for a robot with tighter limits takes over a moving robot
    (``reset(qdot=current)``): it brakes into its own limits at its acceleration limit."""
    fast = robot_variant("paper")
    slow = robot_variant("paper", velocity_scale=0.1, acceleration_scale=0.5)
    ctrl_fast = sg.Controller(fast, solver="qp")
    q, prev = _drive(ctrl_fast, fast, 400)
    ctrl = sg.Controller(slow, solver="qp")
    ctrl.reset(qdot=prev)
    for _ in range(3000):
        out = ctrl.step(q, PUSH, DT)
        assert_command_safe(slow, out, prev, DT, q)
        q, prev = q + out.qdot * DT, out.qdot
    assert np.all(np.abs(prev) <= slow.velocity_limit + 1e-9)
