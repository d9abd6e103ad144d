"""Argument checks that used to raise something else than a ValueError naming the argument,
or to accept booleans inside a list (issue 9 item 7, issue 11 item 5)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from tests.safety.support import robot_variant

import shellguide as sg

DT = 1e-3
Q0 = [0.2, math.pi / 2, 0.1, 0.3, 0.2]
PUSH = {"link3": [0.03, 0.02, 0.3], "link5": [-0.03, 0.01, 0.3]}
HUGE = 10**400  # an int no float can hold


def _check_rejected(ctrl: sg.Controller, match: str, **call: Any) -> None:
    """``step`` with ``call``'s arguments raises a ValueError matching ``match`` (short), and
    the controller's clock and previous command are unchanged."""
    before = (ctrl.gate.clock, ctrl.qdot_prev.copy())
    args = {"q": Q0, "readings": PUSH, "dt": DT, **call}
    with pytest.raises(ValueError, match=match) as err:
        ctrl.step(args.pop("q"), args.pop("readings"), args.pop("dt"), **args)
    assert len(str(err.value)) < 400
    assert ctrl.gate.clock == before[0]
    np.testing.assert_array_equal(ctrl.qdot_prev, before[1])


@pytest.mark.parametrize(
    ("call", "match"),
    [
        ({"dt": HUGE}, r"^dt must be"),
        ({"dt": -HUGE}, r"^dt must be"),
        ({"dt": np.timedelta64(1, "ms")}, r"^dt must be"),
        ({"now": HUGE}, r"^now must be"),
        ({"now": np.timedelta64(1, "s")}, r"^now must be"),
        ({"stamps": {"link3": HUGE}}, r"^stamps\['link3'\] must be"),
        ({"stamps": {"link3": np.datetime64(1, "s")}}, r"^stamps\['link3'\] must be"),
        ({"q": [0.0, True, 0.0, 0.0, 0.0]}, r"^q must be"),
        ({"q": (0.0, np.True_, 0.0, 0.0, 0.0)}, r"^q must be"),
        ({"q": [0.0, 0.0, 0.0, 0.0, HUGE]}, r"^q must be"),
        ({"readings": {"link3": [True, 0, 0]}}, r"^readings\['link3'\] must be"),
        ({"readings": {"link3": [0.01, 0.0, np.False_]}}, r"^readings\['link3'\] must be"),
    ],
    ids=[
        "dt_huge",
        "dt_minus_huge",
        "dt_timedelta",
        "now_huge",
        "now_timedelta",
        "stamp_huge",
        "stamp_datetime",
        "q_one_bool",
        "q_numpy_bool",
        "q_huge_int",
        "reading_one_bool",
        "reading_numpy_bool",
    ],
)
def test_bad_arguments_are_a_value_error_naming_them(call: dict[str, Any], match: str) -> None:
    """``10**400`` (OverflowError before issue 9), ``np.timedelta64`` (TypeError before) and a
    boolean element in a list (read as 1 before: 1 m, 1 rad) are ValueErrors naming the
    argument, leave the controller alone, and the message stays short."""
    ctrl = sg.Controller(robot_variant("paper"), solver="qp", input_timeout=0.1)
    ctrl.step(Q0, PUSH, DT)
    _check_rejected(ctrl, match, **call)


@pytest.mark.parametrize(
    "qdot",
    [[True] * 5, [0.0, True, 0.0, 0.0, 0.0], [1j] * 5, ["a"] * 5, [HUGE] * 5, [np.nan] * 5],
    ids=["all_bool", "one_bool", "complex", "strings", "huge_int", "nan"],
)
def test_bad_reset_qdot_is_a_value_error_naming_it(qdot: Any) -> None:
    """``reset(qdot=...)``: booleans and complex numbers were accepted before issue 9, strings
    did not name the argument, ``10**400`` raised OverflowError."""
    ctrl = sg.Controller(robot_variant("paper"), solver="qp")
    ctrl.step(Q0, PUSH, DT)
    prev = ctrl.qdot_prev.copy()
    with pytest.raises(ValueError, match=r"^qdot must be 5 finite real numbers") as err:
        ctrl.reset(qdot=qdot)
    assert len(str(err.value)) < 400
    np.testing.assert_array_equal(ctrl.qdot_prev, prev)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("damping", HUGE),
        ("input_timeout", HUGE),
        ("position_limit_gain", HUGE),
        ("time_budget", np.timedelta64(1, "ms")),
        ("posture_reference", [0.0, 0.0, HUGE, 0.0, 0.0]),
    ],
    ids=["damping", "input_timeout", "position_limit_gain", "time_budget", "posture_reference"],
)
def test_bad_config_numbers_are_a_field_error(field: str, value: Any) -> None:
    """Config numbers beyond float range or time deltas: a FieldError (a ValueError) naming the
    field (OverflowError / TypeError before issue 9)."""
    with pytest.raises(sg.FieldError, match=rf"^{field} must be") as err:
        sg.ControllerConfig(**{field: value})
    assert err.value.path == (field,)
    assert len(str(err.value)) < 400
