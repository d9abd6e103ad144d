"""psi (the angle between the link's velocity and the shell's motion) and its definitions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shellguide.sim.metrics import psi

U = np.array([1.0, 0.0, 0.0])


def test_line_and_direction_definitions() -> None:
    v = np.array([-1.0, 1.0, 0.0])  # 135 deg from +u, 45 deg from the line of u
    assert math.degrees(psi(v, U, 0.001, "line")) == pytest.approx(45.0)
    assert math.degrees(psi(v, U, 0.001, "direction")) == pytest.approx(135.0)
    assert math.degrees(psi(v, U, -0.001, "direction")) == pytest.approx(45.0)  # hand reversed


def test_undefined_cases_are_nan() -> None:
    assert math.isnan(psi(np.zeros(3), U, 0.001))  # the link does not move
    assert math.isnan(psi(np.array([1.0, 0, 0]), U, 0.0))  # the hand does not move the shell


def test_unknown_definition_is_an_error() -> None:
    with pytest.raises(ValueError, match="definition must be 'line' or 'direction'"):
        psi(np.array([1.0, 0.0, 0.0]), U, 0.001, "angle")  # type: ignore[arg-type]
