"""Axis values: lists, linear and log ranges, errors."""

from __future__ import annotations

import math

import pytest

from shellguide.sweep.values import expand_values


def test_lists_ranges_and_expressions() -> None:
    assert expand_values([1, 0.5]) == [1.0, 0.5]  # one column type: floats
    assert expand_values(["pi/2", "dls"]) == [math.pi / 2, "dls"]
    assert expand_values({"linear": [0, 180], "n": 4, "endpoint": False}) == [0, 45, 90, 135]
    assert expand_values({"log": [1e-4, 1e-1], "n": 4}) == pytest.approx([1e-4, 1e-3, 1e-2, 1e-1])
    assert expand_values({"linear": ["0", "pi"], "n": 3})[2] == math.pi


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ([], "at least one value"),
        ({"linear": [0, 1]}, "'n' must be a whole number"),
        ({"linear": [0, 1], "n": 0}, "'n' must be a whole number"),
        ({"log": [0, 1], "n": 2}, "'log' bounds must be > 0"),
        ({"linear": [0], "n": 2}, r"needs \[start, stop\]"),
        ({"linear": [0, 1], "log": [1, 2], "n": 2}, "a range is"),
        ({"steps": 3}, "a range is"),
        ({"linear": [0, 1], "n": 2, "endpoint": "no"}, "'endpoint' must be true or false"),
        ([float("nan")], "finite"),
    ],
)
def test_bad_values(spec: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        expand_values(spec)
