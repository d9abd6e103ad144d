"""The limit box itself, on random limits: never inverted, always inside the acceleration box,
and a joint braking inside it never crosses a position limit."""

from __future__ import annotations

import warnings

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.safety.support import SAFETY, examples

from shellguide.limits import AccelerationLimit, LimitSet, PositionLimit, VelocityLimit

N = 4
positive = st.sampled_from([1e-3, 0.1, 1.0, 10.0, 100.0, 1e4])
widths = st.sampled_from([1e-9, 1e-6, 1e-3, 0.1, 1.0, 6.0])
offsets = st.sampled_from(
    [
        -1e300,
        -10.0,
        -1.0,
        -0.5,
        -1e-6,
        0.0,
        1e-6,
        0.3,
        0.5,
        0.999999,
        1.0,
        1.000001,
        1.5,
        10.0,
        1e300,
        np.nan,
        np.inf,
    ]
)
dts = st.sampled_from([1e-300, 1e-6, 1e-3, 0.01, 0.1, 1.0, 1e300])
gains = st.sampled_from([0.01, 0.5, 1.0])


def _limits(a: np.ndarray, v: np.ndarray, lo: np.ndarray, hi: np.ndarray, gain: float) -> LimitSet:
    return LimitSet([AccelerationLimit(a), VelocityLimit(v), PositionLimit(lo, hi, a, gain)])


@settings(SAFETY, max_examples=examples(150, 400))
@given(
    a=st.lists(positive, min_size=N, max_size=N),
    v=st.lists(positive, min_size=N, max_size=N),
    width=st.lists(widths, min_size=N, max_size=N),
    offset=st.lists(offsets, min_size=N, max_size=N),
    prev_factor=st.lists(
        st.sampled_from([-3.0, -1.0, -0.3, 0.0, 0.5, 1.0, 2.0]), min_size=N, max_size=N
    ),
    dt=dts,
    gain=gains,
)
def test_box_is_never_inverted_and_inside_the_acceleration_box(
    a: list[float],
    v: list[float],
    width: list[float],
    offset: list[float],
    prev_factor: list[float],
    dt: float,
    gain: float,
) -> None:
    """150 examples (400 in ``make test-long``): limits from 1e-3 to 1e4, position ranges from 1e-9
    to 6 rad, q inside, on, just beyond, far beyond (1e300) or unknown (NaN/inf), dt from 1e-300
    to 1e300: the box is not inverted (a QP back-end would be handed an infeasible problem:
    proxqp then ran to its iteration limit, seconds per tick), lies in the acceleration box, and
    in the velocity box wherever that is reachable."""
    a_arr, v_arr = np.array(a), np.array(v)
    lo = np.zeros(N) - 0.5 * np.array(width)
    hi = lo + np.array(width)
    q = lo + np.array(offset) * np.array(width)
    prev = np.array(prev_factor) * v_arr
    box = _limits(a_arr, v_arr, lo, hi, gain)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        box.compute(q, prev, dt)
    assert np.all(box.lower <= box.upper), (box.lower, box.upper)
    step = a_arr * dt
    assert np.all(box.lower >= prev - step - 1e-12 * np.abs(prev))
    assert np.all(box.upper <= prev + step + 1e-12 * np.abs(prev))
    reachable = (prev + step >= -v_arr) & (prev - step <= v_arr)
    assert np.all(np.abs(box.lower[reachable]) <= v_arr[reachable] + 1e-12)
    assert np.all(np.abs(box.upper[reachable]) <= v_arr[reachable] + 1e-12)


@settings(SAFETY, max_examples=examples(40, 150))
@given(
    a=positive,
    v=positive,
    width=st.sampled_from([1e-3, 0.1, 1.0, 6.0]),
    start=st.floats(0.0, 1.0),
    v0=st.floats(-1.0, 1.0),
    dt=st.sampled_from([1e-4, 1e-3, 4e-3, 0.02, 0.1]),
    gain=gains,
    push=st.sampled_from(["upper", "lower", "alternate"]),
)
def test_pushing_against_the_box_never_crosses_a_position_limit(
    a: float, v: float, width: float, start: float, v0: float, dt: float, gain: float, push: str
) -> None:
    """40 examples (150 in ``make test-long``): a joint starting inside with any velocity its
    braking bound allows, commanded at the box's edge for 500 ticks (the worst a solver can do),
    stays inside."""
    lo, hi = np.array([0.0]), np.array([width])
    box = _limits(np.array([a]), np.array([v]), lo, hi, gain)
    q = np.array([start * width])
    box.compute(q, np.zeros(1), dt)  # the braking bound at q, from rest: a safe start speed
    prev = np.array([v0 * (box.upper[0] if v0 > 0 else -box.lower[0])])
    for k in range(500):
        box.compute(q, prev, dt)
        side = push if push != "alternate" else ("upper" if (k // 50) % 2 == 0 else "lower")
        prev = (box.upper if side == "upper" else box.lower).copy()
        q = q + prev * dt
        assert lo[0] - 1e-12 <= q[0] <= hi[0] + 1e-12, (k, q, prev)
        assert not box.conflicts, (k, box.conflicts)
