"""Braking within the acceleration limits along the motion, and the first-order filter."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from shellguide.live.conditioning import LowPass, brake_step, braking_time, clip_to_box

A = np.array([22.0, 22.0, 54.0, 54.0, 60.0])
DT = 0.001
# Denormal speeds are flushed to zero (their products lose the relative precision checked here).
_speed = st.floats(-5, 5, allow_nan=False).map(lambda x: 0.0 if abs(x) < 1e-200 else x)
speeds = st.lists(_speed, min_size=5, max_size=5)


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(speeds)
def test_brake_is_within_limits_keeps_direction_and_rests_in_braking_time(v: list[float]) -> None:
    qdot = np.array(v)
    ticks = round(braking_time(qdot, A, DT) / DT)
    out = qdot.copy()
    for k in range(ticks + 1):
        prev = out.copy()
        done = brake_step(prev, A, DT, out)
        assert np.all(np.abs(out - prev) <= A * DT * (1 + 1e-12))
        assert np.all(np.abs(out) <= np.abs(prev))  # never speeds up
        assert np.all(out * qdot >= 0)  # never reverses
        if np.any(qdot):
            # Same direction: proportional to the starting command.
            j = int(np.argmax(np.abs(qdot)))
            assert np.allclose(out, qdot * (out[j] / qdot[j]), rtol=1e-12, atol=0)
        if done:
            assert k + 1 <= max(ticks, 1) and not np.any(out)
            break
    else:
        raise AssertionError("not at rest after the braking time")


def test_brake_at_rest_and_the_limiting_joint_uses_its_full_deceleration() -> None:
    out = np.ones(5)
    assert brake_step(np.zeros(5), A, DT, out) and not out.any()
    qdot = np.array([1.0, 0.0, 0.0, 0.0, 0.5])
    brake_step(qdot, A, DT, out)
    assert out[0] == 1.0 - 22.0 * DT and out[4] < 0.5


def test_lowpass_discretisation_and_convexity() -> None:
    f = LowPass(10.0, DT, 1)
    assert math.isclose(f.alpha, 1 - math.exp(-2 * math.pi * 10 * DT))
    ys = [float(f.update(np.array([1.0]))[0]) for _ in range(1000)]
    # Step response of a first-order filter: 1 - exp(-t / tau), tau = 1 / (2 pi fc).
    tau = 1 / (2 * math.pi * 10)
    assert math.isclose(ys[round(tau / DT) - 1], 1 - math.exp(-round(tau / DT) * DT / tau))
    assert all(0 <= y <= 1 for y in ys) and ys == sorted(ys)
    f.reset()
    assert f.state[0] == 0.0


def test_clip_to_box() -> None:
    x = np.array([-2.0, 0.5, 3.0])
    clip_to_box(x, np.array([-1.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0]))
    assert x.tolist() == [-1.0, 0.5, 1.0]
