"""The tick's fast paths command exactly what the general code commands (issue 12).

Every fast path (docs/performance.md, "Fast paths") is an exact shortcut in front of the
general code, which stays the reference implementation. These tests replay the same recorded
inputs through two controllers of one configuration, one with the fast paths and one inside
:func:`shellguide.fastpath.reference_path`, and require the same command bit for bit and the
same diagnostics (every ``StepInfo`` field but the measured ``solve_time``), over the
benchmark's closed-loop trajectory and over adversarial inputs: joints swept across and beyond
their position limits, readings beyond range or non-finite, lists and other dtypes, stale and
missing readings, a non-finite ``q``, varying ``dt``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from tests.helpers import DATA, ROBOT

import shellguide as sg
from shellguide import fastpath
from shellguide.limits import PositionLimit

IIWA = DATA / "robot_iiwa7.yaml"
FIELDS = (
    "solver",
    "requested",
    "status",
    "fallback",
    "fallback_reason",
    "limiter",
    "active_limits",
    "flags",
    "active_tasks",
    "iterations",
)

Tick = tuple[Any, Any, float, dict[str, Any]]


def closed_loop(robot: sg.Robot, n: int, q0: Any = None, push: float = 0.0) -> Iterator[Tick]:
    """The benchmark's kind of input: both shells pushed harmonically (plus a steady
    ``push``), q integrated from ``q0`` (default neutral + 0.3)."""
    ctrl = sg.Controller(robot)
    q = robot.neutral() + 0.3 if q0 is None else np.array(q0, dtype=np.float64)
    names = list(robot.shells)
    for k in range(n):
        t = k * 0.001
        readings = {
            name: np.array(
                [
                    push + 0.02 * math.sin(2 * math.pi * t + i),
                    push + 0.02 * math.cos(2 * math.pi * t + i),
                    0.05 * math.sin(math.pi * t),
                ]
            )
            for i, name in enumerate(names)
        }
        yield q.copy(), readings, 0.001, {}
        q = q + ctrl.step(q, readings, 0.001).qdot * 0.001


def adversarial(robot: sg.Robot, n: int, seed: int) -> Iterator[Tick]:
    """Joints swept across and beyond their limits, odd readings and arguments."""
    rng = np.random.default_rng(seed)
    lo = robot.position_lower if robot.position_lower is not None else np.full(robot.nq, -3.0)
    hi = robot.position_upper if robot.position_upper is not None else np.full(robot.nq, 3.0)
    centre, half = (hi + lo) / 2, (hi - lo) / 2
    names = list(robot.shells)
    for k in range(n):
        phase = 2 * math.pi * k / n
        # from the middle to 10 % beyond each limit and back, joints out of phase
        q = centre + 1.1 * half * np.sin(phase + np.arange(robot.nq))
        if k % 97 == 13:
            q[k % robot.nq] = np.nan
        readings: dict[str, Any] = {}
        for i, name in enumerate(names):
            kind = (k + i) % 11
            r = rng.normal(0.0, 0.02, 3)
            if kind == 0:
                r[0] = 0.5  # beyond the translation range: clamped
            elif kind == 1:
                r[2] = -3.0  # beyond the rotation range: clamped
            elif kind == 2:
                r[1] = np.inf
            if kind == 3:
                readings[name] = None
            elif kind == 4:
                readings[name] = [float(v) for v in r]
            elif kind == 5:
                readings[name] = r.astype(np.float32)
            elif kind == 6:
                readings[name] = (r * 1000).astype(np.int64)  # integers: clamped
            elif kind != 7:  # kind 7: left out
                readings[name] = r
        dt = 0.001 if k % 50 else float(rng.choice([0.0005, 0.004, 0.02]))
        q_arg: Any = q if k % 13 else q.tolist()
        yield q_arg, readings, dt, {}


def replay(robot: sg.Robot, ticks: list[Tick], **config: Any) -> tuple[int, int]:
    """Both paths on ``ticks``; asserts equality; returns (ticks, ticks skipping a limit)."""
    fast, reference = sg.Controller(robot, **config), sg.Controller(robot, **config)
    skipped = 0
    for k, (q, readings, dt, kw) in enumerate(ticks):
        a = fast.step(q, readings, dt, **kw)
        skipped += len(fast.limits.evaluated) < len(fast.limits.limits)
        with fastpath.reference_path():
            b = reference.step(q, readings, dt, **kw)
        assert len(reference.limits.evaluated) == len(reference.limits.limits)
        assert np.array_equal(a.qdot, b.qdot), (k, a.qdot - b.qdot)
        for name in FIELDS:
            assert getattr(a.info, name) == getattr(b.info, name), (k, name)
    return len(ticks), skipped


@pytest.mark.parametrize("path", [ROBOT, IIWA], ids=["paper", "iiwa7"])
@pytest.mark.parametrize(
    "config",
    [{}, {"solver": "dls"}, {"posture_weight": 0.1}, {"position_limit_return": True}],
    ids=["qp", "dls", "posture", "return"],
)
def test_fast_paths_command_what_the_reference_path_commands(
    path: Any, config: dict[str, Any]
) -> None:
    robot = sg.load_robot(path)
    ticks = list(closed_loop(robot, 300)) + list(adversarial(robot, 400, seed=1))
    if robot.position_upper is not None:  # driven at speed into the limits
        ticks += closed_loop(robot, 600, robot.position_upper - 0.4, push=0.03)
        ticks += closed_loop(robot, 600, robot.position_lower + 0.4, push=-0.03)
    n, skipped = replay(robot, ticks, **config)
    if robot.has_position_limits:  # both paths were exercised
        assert 0 < skipped < n


def test_fast_paths_with_an_input_timeout_and_stamps() -> None:
    robot = sg.load_robot(IIWA)
    ticks = []
    for k, (q, readings, dt, _) in enumerate(adversarial(robot, 300, seed=2)):
        now = 0.001 * k
        stamps = {name: now - (0.2 if (k // 40) % 2 else 0.0) for name in robot.shells}
        ticks.append((q, readings, dt, {"now": now, "stamps": stamps}))
    replay(robot, ticks, input_timeout=0.05)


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
