"""The command is finite and inside the hard limits, for every solver, robot, pose and input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.safety.support import (
    SAFETY,
    SOLVER_CASES,
    SOLVER_IDS,
    assert_command_safe,
    configurations,
    dts,
    examples,
    make_controller,
    position_limits_of,
    previous_commands,
    readings_for,
    rest_command,
    robot_variant,
    robots,
)

import shellguide as sg


@pytest.mark.parametrize(("solver", "backend"), SOLVER_CASES, ids=SOLVER_IDS)
@settings(SAFETY, max_examples=examples(60, 150))
@given(data=st.data())
def test_one_tick_is_finite_and_inside_the_limits(
    solver: str, backend: str, data: st.DataObject
) -> None:
    """60 examples per solver (12 solvers: 720; 150 each in ``make test-long``): random
    robot/limits, pose (a third exactly singular), readings (absent, beyond range, NaN/inf,
    1e300), dt and previous command."""
    robot = data.draw(robots(), label="robot")
    q = data.draw(configurations(robot), label="q")
    readings = data.draw(readings_for(robot), label="readings")
    dt = data.draw(dts, label="dt")
    prev = data.draw(previous_commands(robot), label="qdot_prev")
    ctrl = make_controller(robot, solver, backend)
    ctrl.reset(qdot=prev)
    out = ctrl.step(q, readings, dt)
    assert_command_safe(robot, out, prev, dt, q)
    if not out.info.active_tasks:
        # No demand: brake towards rest as fast as the acceleration limit allows.
        lo, hi = position_limits_of(robot)
        if np.all((q >= lo) & (q <= hi)):
            np.testing.assert_allclose(out.qdot, rest_command(robot, prev, dt), atol=1e-12)


@pytest.mark.parametrize(("solver", "backend"), SOLVER_CASES, ids=SOLVER_IDS)
@settings(SAFETY, max_examples=examples(10, 25))
@given(data=st.data())
def test_closed_loop_stays_inside_limits(solver: str, backend: str, data: st.DataObject) -> None:
    """10 examples per solver (120 runs of 40 ticks; 25 each in ``make test-long``): integrate ``q
    += qdot dt`` under random readings changing every tick; every tick is checked, and with
    position limits the joints never leave them."""
    robot = data.draw(robots(), label="robot")
    lo, hi = position_limits_of(robot)
    q = data.draw(configurations(robot), label="q0")
    q = np.clip(q, lo, hi)
    dt = data.draw(st.sampled_from([1e-3, 4e-3, 0.02]), label="dt")
    ctrl = make_controller(robot, solver, backend)
    prev = np.zeros(robot.nv)
    for _ in range(40):
        readings = data.draw(readings_for(robot))
        out = ctrl.step(q, readings, dt)
        assert_command_safe(robot, out, prev, dt, q)
        q = q + out.qdot * dt
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9), (q, lo, hi, out.info)
        prev = out.qdot


@pytest.mark.parametrize("kind", ["paper", "iiwa"])
@settings(SAFETY, max_examples=examples(12, 40))
@given(data=st.data())
def test_driven_into_position_limits_never_crosses_them(kind: str, data: st.DataObject) -> None:
    """12 examples per robot (40 in ``make test-long``): a constant full-range push drives the
    robot for 600 ticks into position limits it reaches within a few ticks; no joint may cross a
    limit, the acceleration limit always holds."""
    width = data.draw(st.sampled_from([0.05, 0.3, 1.0]), label="half_width")
    base = robot_variant(kind)
    centre = np.zeros(base.nq)
    if kind == "paper":
        centre[1] = np.pi / 2  # around the paper's singular pose
    limits = tuple((float(c - width), float(c + width)) for c in centre)
    acc_scale = data.draw(st.sampled_from([0.1, 1.0, 5.0]), label="acc_scale")
    robot = robot_variant(kind, 1.0, acc_scale, limits)
    solver = data.draw(st.sampled_from(["qp", "dls", "jacobian_transpose", "sdls"]), label="solver")
    dt = data.draw(st.sampled_from([1e-3, 4e-3, 0.02]), label="dt")
    ctrl = sg.Controller(robot, solver=solver)
    shell_readings = {}
    for name, shell in robot.shells.items():
        r = np.zeros(shell.n_dofs)
        r[shell.translation_index] = shell.range_translation / np.sqrt(2)
        r[shell.rotation_index] = shell.range_rotation * data.draw(st.sampled_from([1.0, -1.0]))
        shell_readings[name] = r
    q = centre.copy()
    lo, hi = position_limits_of(robot)
    prev = np.zeros(robot.nv)
    for _ in range(600):
        out = ctrl.step(q, shell_readings, dt)
        assert_command_safe(robot, out, prev, dt, q)
        q = q + out.qdot * dt
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9), (q, lo, hi, out.info)
        prev = out.qdot


def test_beyond_a_position_limit_the_robot_does_not_move_by_itself() -> None:
    """Default: a joint past its limit stays at rest with no demand, may not go further out,
    and moves back in on demand; ``position_limit_return=True`` drives it back inside."""
    from shellguide.limits import PositionLimit

    q_min, q_max, a_max = np.array([-1.0]), np.array([1.0]), np.array([10.0])
    q, dt, rest = np.array([1.2]), 0.001, np.zeros(1)
    hold = PositionLimit(q_min, q_max, a_max, gain=0.5)
    hold.compute_bounds(q, rest, dt)
    assert hold.lower[0] < 0.0 and hold.upper[0] == 0.0  # rest allowed, further out not
    back = PositionLimit(q_min, q_max, a_max, gain=0.5, return_inside=True)
    back.compute_bounds(q, rest, dt)
    assert back.upper[0] < 0.0  # must move back in
    q = np.array([-1.3])
    hold.compute_bounds(q, rest, dt)
    assert hold.lower[0] == 0.0 and hold.upper[0] > 0.0
