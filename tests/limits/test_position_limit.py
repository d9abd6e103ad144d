"""The position limit's box: the one implementation (both sides in one array) against the
two-sided reference it replaced, bit for bit, and the skip of the box where it cannot bind.

The reference below is the general code that :class:`shellguide.limits.PositionLimit` ran
before issue 19 (each side on its own); it lives here only to check the implementation.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray
from tests.helpers import DATA

import shellguide as sg
from shellguide.limits import PositionLimit

IIWA = DATA / "robot_iiwa7.yaml"
Array = NDArray[np.float64]


def reference_bounds(lim: PositionLimit, q: Array, qdot_prev: Array, dt: float) -> Array:
    """``[lower; upper]`` of the position box, each side computed apart."""
    with np.errstate(invalid="ignore", over="ignore"):
        up = lim.q_max - q
        lo = lim.q_min - q
        a_dt = lim.a_max * dt
        brake_up = lim._braking_speed(np.maximum(up, 0.0), dt)
        brake_lo = -lim._braking_speed(np.maximum(-lo, 0.0), dt)
        step_up = lim.gain * up / dt
        step_lo = lim.gain * lo / dt
        step_up = np.where(up >= 0.0, np.maximum(step_up, qdot_prev - a_dt), step_up)
        step_lo = np.where(lo <= 0.0, np.minimum(step_lo, qdot_prev + a_dt), step_lo)
        upper = np.minimum(step_up, brake_up)
        lower = np.maximum(step_lo, brake_lo)
    np.minimum(lower, upper, out=lower, where=q > lim.q_max)
    np.maximum(upper, lower, out=upper, where=q < lim.q_min)
    if not lim.return_inside:
        np.maximum(upper, 0.0, out=upper, where=q > lim.q_max)
        np.minimum(lower, 0.0, out=lower, where=q < lim.q_min)
    unknown = ~np.isfinite(q)
    upper[~np.isfinite(lim.q_max) | unknown] = np.inf
    lower[~np.isfinite(lim.q_min) | unknown] = -np.inf
    return np.array([lower, upper])


def _limits(robot: sg.Robot) -> tuple[Array, Array]:
    assert robot.position_lower is not None and robot.position_upper is not None
    lo, hi = robot.position_lower.copy(), robot.position_upper.copy()
    lo[1], hi[3] = -np.inf, np.inf  # a joint without one of its limits
    return lo, hi


@pytest.mark.parametrize("return_inside", [False, True])
@pytest.mark.parametrize("gain", [0.5, 1.0, 0.05])
def test_the_box_is_the_two_sided_reference_bit_for_bit(gain: float, return_inside: bool) -> None:
    robot = sg.load_robot(IIWA)
    lo, hi = _limits(robot)
    a = robot.acceleration_limit
    lim = PositionLimit(lo, hi, a, gain, return_inside, speed_bound=robot.velocity_limit)
    rng = np.random.default_rng(4)
    centre = np.where(np.isfinite(lo + hi), (lo + hi) / 2, 0.0)
    half = np.where(np.isfinite(hi - lo), (hi - lo) / 2, 3.0)
    inverted = 0
    for k in range(4000):
        # across and 10 % beyond each limit, at rest and fast, some positions unknown
        q = centre + 1.1 * half * np.sin(2 * np.pi * k / 4000 + np.arange(robot.nq))
        q += rng.normal(0.0, 1e-3, robot.nq) * (k % 3 == 0)
        if k % 97 == 13:
            q[k % robot.nq] = np.nan if k % 2 else np.inf
        qdot_prev = rng.normal(0.0, 1.0, robot.nv) * robot.velocity_limit
        dt = float(rng.choice([0.0005, 0.001, 0.004, 0.05, 1e-7]))
        lim.compute_bounds(q, qdot_prev, dt)
        expected = reference_bounds(lim, q, qdot_prev, dt)
        assert np.array_equal(lim.bounds_array(), expected, equal_nan=True), k
        inverted += bool(np.any(lim.lower > lim.upper))
        if not lim.may_invert:  # the promise LimitSet relies on
            assert np.all(lim.upper >= 0.0) and np.all(lim.lower <= 0.0)
    assert inverted == 0


def test_the_position_box_is_skipped_only_where_it_cannot_bind() -> None:
    """Wherever the skip is taken, evaluating the box would have left the intersection and
    the flags unchanged: every bound is beyond the current box by more than 1e-6."""
    robot = sg.load_robot(IIWA)
    assert robot.position_lower is not None and robot.position_upper is not None
    a = robot.acceleration_limit
    v = robot.velocity_limit
    lim = PositionLimit(robot.position_lower, robot.position_upper, a, 0.5, speed_bound=v)
    rng = np.random.default_rng(3)
    taken = 0
    for _ in range(3000):
        q = rng.uniform(robot.position_lower - 0.2, robot.position_upper + 0.2)
        dt = float(rng.choice([0.0005, 0.001, 0.01, 0.05]))
        centre = rng.uniform(-1.0, 1.0, robot.nv) * v
        step = a * dt
        lower, upper = np.maximum(centre - step, -v), np.minimum(centre + step, v)
        if lim.contains(q, dt, lower, upper):
            taken += 1
            lim.compute_bounds(q, centre, dt)
            assert np.all(lim.upper > upper + 1e-6) and np.all(lim.lower < lower - 1e-6)
    assert taken > 100


def test_a_skipped_box_commands_what_the_evaluated_box_commands() -> None:
    """Closed loop on the iiwa7 near and far from its limits: a controller whose position
    limit never skips commands the same, bit for bit (the skip is exact)."""
    robot = sg.load_robot(IIWA)
    assert robot.position_upper is not None
    # (the Python engine: the skip is LimitSet's; the compiled box always evaluates)
    skipping = sg.Controller(robot, engine="python")
    evaluating = sg.Controller(robot, engine="python")
    position = evaluating.limits.limits[2]
    assert isinstance(position, PositionLimit)
    position.has_fast_path = False
    skipped = 0
    for q0 in (robot.neutral() + 0.3, robot.position_upper - 0.3):
        q: Any = q0.copy()
        for k in range(600):
            readings = {
                name: np.array([0.03 * np.sin(0.01 * k + i), 0.02, 0.05])
                for i, name in enumerate(robot.shells)
            }
            a = skipping.step(q, readings, 0.001)
            b = evaluating.step(q, readings, 0.001)
            skipped += len(skipping.limits.evaluated) < len(skipping.limits.limits)
            assert np.array_equal(a.qdot, b.qdot), k
            assert a.info.active_limits == b.info.active_limits
            q = q + a.qdot * 0.001
    assert 0 < skipped < 1200
