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
    np.testing.assert_array_equal(x, [0.5, 0.2])


def test_inside_is_untouched() -> None:
    x, how = limit_to_box(np.array([0.1, 0.2]), -np.ones(2), np.ones(2), "scale")
    assert how == "none"
    np.testing.assert_array_equal(x, [0.1, 0.2])
