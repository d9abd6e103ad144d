"""The readings' first-order low-pass (shellguide.control.reading_filter), alone and in the
controller."""

from __future__ import annotations

import math

import numpy as np
import pytest

import shellguide as sg
from shellguide.control.guidance_defaults import READING_TIME_CONSTANT
from shellguide.control.reading_filter import ReadingFilter
from shellguide.core.errors import FieldError


def test_step_response_is_one_minus_exp() -> None:
    tau, dt = 0.005, 1e-3
    f = ReadingFilter([("s", 3)], tau)
    for k in range(1, 40):
        readings: dict[str, list[float] | None] = {"s": [1.0, -2.0, 0.5]}
        f.apply(readings, dt)
        expected = 1.0 - math.exp(-k * dt / tau)
        value = readings["s"]
        assert value is not None
        np.testing.assert_allclose(value, np.array([1.0, -2.0, 0.5]) * expected, rtol=1e-12)


def test_output_is_continuous_in_the_reading() -> None:
    # y_k = y_{k-1} + alpha (x_k - y_{k-1}): a change eps of the reading moves it by alpha eps.
    dt, eps = 1e-3, 1e-9
    outs = []
    for x in (0.01 - eps, 0.01 + eps):
        f = ReadingFilter([("s", 1)], 0.005)
        readings: dict[str, list[float] | None] = {"s": [0.003]}
        f.apply(readings, dt)
        readings = {"s": [x]}
        f.apply(readings, dt)
        value = readings["s"]
        assert value is not None
        outs.append(value[0])
    assert (outs[1] - outs[0]) / (2 * eps) == pytest.approx(f.alpha(dt), rel=1e-5)


def test_off_passes_readings_unchanged_and_reset_returns_to_neutral() -> None:
    off = ReadingFilter([("s", 2)], 0.0)
    readings: dict[str, list[float] | None] = {"s": [0.3, 0.4]}
    off.apply(readings, 1e-3)
    assert readings["s"] == [0.3, 0.4]
    f = ReadingFilter([("s", 2)], 0.01)
    for _ in range(5):
        f.apply({"s": [0.3, 0.4]}, 1e-3)
    f.reset()
    again: dict[str, list[float] | None] = {"s": [0.3, 0.4]}
    f.apply(again, 1e-3)
    first: dict[str, list[float] | None] = {"s": [0.3, 0.4]}
    ReadingFilter([("s", 2)], 0.01).apply(first, 1e-3)
    assert again == first
    # An absent reading forgets the state: it fades in again from neutral.
    f.apply({"s": None}, 1e-3)
    back: dict[str, list[float] | None] = {"s": [0.3, 0.4]}
    f.apply(back, 1e-3)
    assert back == first


def test_controller_filters_for_every_front_end_and_resets(paper_robot: sg.Robot) -> None:
    q = np.array([0.3, 2.6, 0.4, 1.2, 0.3])
    reading = np.array([0.01, 0.0, 0.0])
    # (the Python path: it reads the context; the compiled engine's filter is held to it by
    # tests/engine/test_parity.py)
    ctrl = sg.Controller(paper_robot, reading_time_constant=0.01, engine="python")
    ctrl.step(q, {"link3": reading}, 1e-3)
    seen = ctrl.context.readings["link3"]
    assert seen is not None
    alpha = -math.expm1(-0.1)
    np.testing.assert_allclose(seen, reading * alpha, rtol=1e-12)
    first = ctrl.step(q, {"link3": reading}, 1e-3).qdot
    ctrl.reset()  # the filter back to neutral too: the same two ticks again
    ctrl.step(q, {"link3": reading}, 1e-3)
    np.testing.assert_array_equal(ctrl.step(q, {"link3": reading}, 1e-3).qdot, first)
    # The defaults: on for the default QP, off for the closed forms and least squares.
    assert sg.Controller(paper_robot).reading_filter.time_constant == READING_TIME_CONSTANT
    assert not sg.Controller(paper_robot, solver="dls").reading_filter.enabled
    plain = sg.Controller(paper_robot, objective="least_squares")
    assert not plain.reading_filter.enabled


def test_bad_time_constant_names_the_field() -> None:
    with pytest.raises(FieldError, match="reading_time_constant"):
        sg.ControllerConfig(reading_time_constant=-1.0)
    with pytest.raises(FieldError, match="relative_damping"):
        sg.ControllerConfig(relative_damping=math.nan)
    with pytest.raises(FieldError, match="shell_yield"):
        sg.ControllerConfig(shell_yield="a")  # type: ignore[arg-type]
