"""Position limits hold whatever the later dt: late ticks, random dt sequences (issue 9.1)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.safety.support import SAFETY, assert_command_safe, position_limits_of, robot_variant

import shellguide as sg


def _pushed_robot(kind: str, width: float, acc_scale: float) -> tuple[sg.Robot, np.ndarray]:
    base = robot_variant(kind)
    centre = np.zeros(base.nq)
    if kind == "paper":
        centre[1] = np.pi / 2  # around the paper's singular pose
    limits = tuple((float(c - width), float(c + width)) for c in centre)
    return robot_variant(kind, 1.0, acc_scale, limits), centre


def _full_push(robot: sg.Robot, sign: float = 1.0) -> dict[str, np.ndarray]:
    out = {}
    for name, shell in robot.shells.items():
        r = np.zeros(shell.n_dofs)
        r[shell.translation_index] = sign * shell.range_translation / np.sqrt(2)
        r[shell.rotation_index] = sign * shell.range_rotation
        out[name] = r
    return out


def _closed_loop(
    robot: sg.Robot, q: np.ndarray, solver: str, dts: list[float], readings: dict[str, np.ndarray]
) -> float:
    """Run ``q += qdot dt`` over ``dts``; check every tick; the worst excursion beyond a limit."""
    ctrl = sg.Controller(robot, solver=solver)
    lo, hi = position_limits_of(robot)
    prev = np.zeros(robot.nv)
    worst = 0.0
    for dt in dts:
        out = ctrl.step(q, readings, dt)
        assert_command_safe(robot, out, prev, dt, q)
        q = q + out.qdot * dt
        worst = max(worst, float(np.max(q - hi)), float(np.max(lo - q)))
        prev = out.qdot
    return worst


@pytest.mark.parametrize(
    ("solver", "late"), [("qp", 3e-3), ("qp", 10e-3), ("qp", 50e-3), ("dls", 10e-3)]
)
def test_single_late_tick_never_crosses_a_position_limit(solver: str, late: float) -> None:
    """A 1 ms loop pushing at full range into position limits (half-width 0.3 rad) with one
    late tick of 3 / 10 / 50 ms at tick 0, 45, ..., 270: no joint crosses a limit (before
    issue 9 the joint crossed by 4 / 18.5 / 92 mrad about 90 ticks later)."""
    robot, centre = _pushed_robot("paper", 0.3, 1.0)
    readings = _full_push(robot)
    worst = 0.0
    for at in range(0, 300, 45):
        dts = [1e-3] * 300
        dts[at] = late
        worst = max(worst, _closed_loop(robot, centre.copy(), solver, dts, readings))
    assert worst <= 1e-9, worst


@settings(SAFETY, max_examples=12)
@given(data=st.data())
def test_random_dt_sequences_never_cross_a_position_limit(data: st.DataObject) -> None:
    """12 closed-loop runs of 300 ticks whose dt is drawn per tick (mostly 1 ms, with ticks of
    0.1 ms to 50 ms mixed in at random), pushing into position limits of half-width 0.05 to
    1 rad on both robots, three solvers: no joint crosses a limit, every tick within the
    acceleration and velocity limits."""
    kind = data.draw(st.sampled_from(["paper", "iiwa"]), label="robot")
    width = data.draw(st.sampled_from([0.05, 0.3, 1.0]), label="half_width")
    acc = data.draw(st.sampled_from([0.1, 1.0, 5.0]), label="acc_scale")
    solver = data.draw(st.sampled_from(["qp", "dls", "sdls"]), label="solver")
    seed = data.draw(st.integers(0, 2**32 - 1), label="seed")
    late_share = data.draw(st.sampled_from([0.01, 0.1, 0.5]), label="late_share")
    rng = np.random.default_rng(seed)
    choices = np.array([1e-4, 5e-4, 2e-3, 3e-3, 10e-3, 50e-3])
    dts = np.where(rng.random(300) < late_share, rng.choice(choices, 300), 1e-3).tolist()
    robot, centre = _pushed_robot(kind, width, acc)
    sign = data.draw(st.sampled_from([1.0, -1.0]), label="sign")
    assert _closed_loop(robot, centre.copy(), solver, dts, _full_push(robot, sign)) <= 1e-9
