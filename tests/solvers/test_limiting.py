"""Limiters that bring closed-form commands inside the box."""

from __future__ import annotations

import numpy as np

from shellguide.solvers.limiting import limit_to_box, scale_factor


def test_clip_is_per_joint() -> None:
    x, how = limit_to_box(np.array([2.0, -3.0, 0.5]), -np.ones(3), np.ones(3), "clip")
    np.testing.assert_array_equal(x, [1.0, -1.0, 0.5])
    assert how == "clip"


def test_scale_keeps_direction() -> None:
    x0 = np.array([2.0, -4.0, 0.5])
    x, how = limit_to_box(x0, -np.ones(3), np.ones(3), "scale")
    assert how == "scale"
    np.testing.assert_allclose(x, x0 / 4.0)
    assert np.all(np.abs(x) <= 1.0)


def test_scale_falls_back_to_clip_when_no_factor_fits() -> None:
    # the box excludes the origin along x (right after a fast motion)
    lo, hi = np.array([0.5, -1.0]), np.array([1.0, 1.0])
    assert scale_factor(np.array([-1.0, 0.2]), lo, hi) is None
    x, how = limit_to_box(np.array([-1.0, 0.2]), lo, hi, "scale")
    assert how == "scale->clip"
    # the factor the upper-side bounds allow is 0 here (joint 0 points away from its box):
    # the fallback is clip(0 * x), the box's point nearest rest, continuous with the scaling
    np.testing.assert_array_equal(x, [0.5, 0.0])


def test_inside_is_untouched() -> None:
    x, how = limit_to_box(np.array([0.1, 0.2]), -np.ones(2), np.ones(2), "scale")
    assert how == "none"
    np.testing.assert_array_equal(x, [0.1, 0.2])


def test_scale_limiter_is_continuous_where_it_cannot_scale() -> None:
    """At the switch from scaling to the fallback the command does not jump (review: clipping
    ``x`` itself there moved the command by 0.5 rad/s for a 1e-4 change of ``x``)."""
    lower, upper = np.array([0.5, -1.0]), np.array([1.0, 1.0])
    before, how_before = limit_to_box(np.array([1.0, 2.0]), lower, upper, "scale")
    after, how_after = limit_to_box(np.array([1.0, 2.0001]), lower, upper, "scale")
    assert (how_before, how_after) == ("scale", "scale->clip")
    assert np.max(np.abs(after - before)) < 1e-3
    rng = np.random.default_rng(3)
    for _ in range(200):  # in the box, always, and a small change moves it a little
        x = rng.normal(size=2) * 3
        y, _ = limit_to_box(x, lower, upper, "scale")
        y2, _ = limit_to_box(x + 1e-7, lower, upper, "scale")
        assert np.all(y >= lower) and np.all(y <= upper)
        assert np.max(np.abs(y2 - y)) < 1e-4
