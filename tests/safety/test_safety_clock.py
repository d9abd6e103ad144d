"""Clocks and dt: stamps from the future, a clock set back or restarted, low-precision dt
(issue 9, items 2 and 5)."""

from __future__ import annotations

import math

import numpy as np
from tests.safety.support import robot_variant

import shellguide as sg
from shellguide.control.gate import FUTURE_TOLERANCE

DT = 1e-3
Q0 = np.array([0.2, math.pi / 2, 0.1, 0.3, 0.2])
PUSH = {"link3": np.array([0.03, 0.02, 0.3]), "link5": np.array([-0.03, 0.01, 0.3])}


def test_future_stamps_never_keep_the_input_fresh() -> None:
    """Readings stamped 100 s ahead of the clock (a sensor clock ahead, ns for s) with a posture
    task: each is flagged ``reading_future`` and makes no demand; after the timeout the input
    times out and the robot brakes to rest and stays there (before issue 9 a future stamp
    counted as fresh forever and the posture task kept the robot moving)."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", posture_weight=0.05, input_timeout=0.02)
    for k in range(50):  # guided, fresh stamps
        out = ctrl.step(Q0, PUSH, DT, now=k * DT)
    assert np.max(np.abs(out.qdot)) > 0.1
    for k in range(50, 2050):
        now = k * DT
        out = ctrl.step(Q0, PUSH, DT, now=now, stamps=dict.fromkeys(PUSH, now + 100.0))
        assert "reading_future:link3" in out.info.flags
        assert "reading_future:link5" in out.info.flags
        if now - 49 * DT > 0.02 + 1e-12:
            assert "input_timeout" in out.info.flags, k
    assert not out.info.active_tasks
    np.testing.assert_array_equal(out.qdot, np.zeros(robot.nv))


def test_stamps_slightly_ahead_count_as_now() -> None:
    """A stamp up to ``FUTURE_TOLERANCE`` ahead counts as taken now, never later: it expires
    exactly one timeout after the tick it arrived on."""
    robot = robot_variant("paper")
    timeout = 0.01
    ctrl = sg.Controller(robot, solver="qp", input_timeout=timeout)
    out = ctrl.step(Q0, PUSH, DT, now=1.0, stamps=dict.fromkeys(PUSH, 1.0 + FUTURE_TOLERANCE))
    assert out.info.active_tasks and not out.info.flags
    out = ctrl.step(Q0, None, DT, now=1.0 + 0.5 * timeout)
    assert "input_timeout" not in out.info.flags
    out = ctrl.step(Q0, None, DT, now=1.0 + 1.01 * timeout)
    assert "input_timeout" in out.info.flags


def test_clock_restarted_at_reset_does_not_accept_old_clock_stamps() -> None:
    """After ``reset()`` the clock starts at 0: stamps of the old clock (about 100 s) are from
    the future, flagged, and the input times out."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", input_timeout=0.01)
    for k in range(20):
        ctrl.step(Q0, PUSH, DT, now=100.0 + k * DT, stamps=dict.fromkeys(PUSH, 100.0 + k * DT))
    ctrl.reset()
    flags: tuple[str, ...] = ()
    for _ in range(20):
        flags = ctrl.step(Q0, PUSH, DT, stamps=dict.fromkeys(PUSH, 100.0)).info.flags
        assert "reading_future:link3" in flags
    assert "input_timeout" in flags


def test_clock_set_back_does_not_keep_the_input_fresh() -> None:
    """``now`` jumping back from 100 s to 0 s: the last fresh reading (at 100 s) lies ahead of
    the clock and does not count; with no fresh reading since, the input has timed out."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver="qp", input_timeout=0.01)
    ctrl.step(Q0, PUSH, DT, now=100.0)
    out = ctrl.step(Q0, None, DT, now=0.0)
    assert "input_timeout" in out.info.flags


def test_low_precision_dt_keeps_the_acceleration_limit() -> None:
    """A float16 dt (0.0010004 s) and then dt = 0.001: the acceleration box of the second tick
    is ``a_max * 0.001`` (before issue 9 NumPy 2 compared the float16 equal to 0.001 and kept
    the stale ``a_max * 0.0010004``, 4e-4 over the limit)."""
    robot = robot_variant("paper")
    for low in (np.float16(DT), np.float32(DT)):
        ctrl = sg.Controller(robot, solver="qp")
        prev = ctrl.step(Q0, PUSH, low).qdot
        np.testing.assert_array_less(
            np.abs(prev), robot.acceleration_limit * float(low) * (1 + 1e-12)
        )
        for _ in range(5):
            out = ctrl.step(Q0, PUSH, DT)
            step = np.abs(out.qdot - prev)
            assert np.all(step <= robot.acceleration_limit * DT * (1 + 1e-12)), step / (
                robot.acceleration_limit * DT
            )
            prev = out.qdot
