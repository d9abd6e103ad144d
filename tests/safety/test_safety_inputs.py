"""Bad readings never propagate; bad arguments are clear errors; extreme numbers stay safe."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.safety.support import (
    SAFETY,
    SOLVER_CASES,
    SOLVER_IDS,
    assert_command_safe,
    configurations,
    dts,
    make_controller,
    non_finite,
    position_limits_of,
    previous_commands,
    rest_command,
    robot_variant,
    robots,
)

import shellguide as sg


def _twin_step(
    robot: sg.Robot,
    solver: str,
    backend: str,
    prev: np.ndarray,
    q: np.ndarray,
    dt: float,
    readings_a: dict[str, Any],
    readings_b: dict[str, Any],
) -> tuple[sg.StepResult, sg.StepResult]:
    """One tick of two identical controllers from the same state on two sets of readings."""
    outs = []
    for readings in (readings_a, readings_b):
        ctrl = make_controller(robot, solver, backend)
        ctrl.reset(qdot=prev)
        outs.append(ctrl.step(q, readings, dt))
    return outs[0], outs[1]


def _in_range_reading(draw: st.DrawFn, shell: sg.Shell) -> np.ndarray:
    r = np.zeros(shell.n_dofs)
    r[shell.translation_index] = (
        np.array(
            draw(
                st.lists(
                    st.floats(-0.7, 0.7),
                    min_size=shell.translation_index.size,
                    max_size=shell.translation_index.size,
                )
            )
        )
        * shell.range_translation
    )
    r[shell.rotation_index] = (
        np.array(
            draw(
                st.lists(
                    st.floats(-1.0, 1.0),
                    min_size=shell.rotation_index.size,
                    max_size=shell.rotation_index.size,
                )
            )
        )
        * shell.range_rotation
    )
    return r


@st.composite
def _scene(draw: st.DrawFn) -> tuple[sg.Robot, np.ndarray, float, np.ndarray]:
    robot = draw(robots())
    q = draw(configurations(robot))
    lo, hi = position_limits_of(robot)
    return robot, np.clip(q, lo, hi), draw(dts), draw(previous_commands(robot))


@pytest.mark.parametrize(("solver", "backend"), SOLVER_CASES, ids=SOLVER_IDS)
@settings(SAFETY, max_examples=30)
@given(scene=_scene(), data=st.data())
def test_non_finite_reading_is_no_input(
    solver: str, backend: str, scene: Any, data: st.DataObject
) -> None:
    """30 examples per solver (360): a reading with NaN/inf in any entry is flagged and acts
    exactly as if that shell were left out; with no other input the robot brakes to rest."""
    robot, q, dt, prev = scene
    names = list(robot.shells)
    bad = data.draw(st.sampled_from(names), label="bad shell")
    reading = _in_range_reading(data.draw, robot.shells[bad])
    reading[data.draw(st.integers(0, reading.size - 1))] = data.draw(non_finite)
    others = {n: _in_range_reading(data.draw, robot.shells[n]) for n in names if n != bad}
    with_bad, without = _twin_step(
        robot, solver, backend, prev, q, dt, {**others, bad: reading}, others
    )
    assert f"reading_nonfinite:{bad}" in with_bad.info.flags
    np.testing.assert_array_equal(with_bad.qdot, without.qdot)
    assert_command_safe(robot, with_bad, prev, dt, q)
    alone, _ = _twin_step(robot, solver, backend, prev, q, dt, {bad: reading}, {})
    np.testing.assert_allclose(alone.qdot, rest_command(robot, prev, dt), atol=1e-12)
    assert alone.info.solver == "rest"


def _clamped(shell: sg.Shell, r: np.ndarray) -> np.ndarray:
    """The documented clamp: translation norm to ``p_max`` (direction kept), rotation clipped."""
    out = r.copy()
    t = r[shell.translation_index]
    norm = math.hypot(*t.tolist())
    if norm > shell.range_translation:
        out[shell.translation_index] = t * (shell.range_translation / norm)
    out[shell.rotation_index] = np.clip(
        r[shell.rotation_index], -shell.range_rotation, shell.range_rotation
    )
    return out


@pytest.mark.parametrize(("solver", "backend"), SOLVER_CASES, ids=SOLVER_IDS)
@settings(SAFETY, max_examples=30)
@given(scene=_scene(), data=st.data())
def test_out_of_range_reading_is_clamped(
    solver: str, backend: str, scene: Any, data: st.DataObject
) -> None:
    """30 examples per solver (360): a reading beyond the shell's physical range (x1.01 to
    x1e300) is flagged and commands exactly what the clamped reading commands."""
    robot, q, dt, prev = scene
    name = data.draw(st.sampled_from(list(robot.shells)), label="shell")
    shell = robot.shells[name]
    r = _in_range_reading(data.draw, shell)
    r[shell.translation_index[0]] = shell.range_translation * data.draw(st.sampled_from([0.2, 1.0]))
    factor = data.draw(st.sampled_from([1.01, 3.0, 1e3, 1e150, 1e300]), label="factor")
    big = r * factor
    if math.hypot(*big[shell.translation_index].tolist()) <= shell.range_translation:
        big[shell.translation_index[0]] = 1.01 * shell.range_translation
    inside = _clamped(shell, big)
    inside[shell.translation_index] *= 1.0 - 1e-12  # rounding must not put it back outside
    a, b = _twin_step(robot, solver, backend, prev, q, dt, {name: big}, {name: inside})
    assert f"reading_clamped:{name}" in a.info.flags
    assert f"reading_clamped:{name}" not in b.info.flags
    if solver in ("inverse", "pseudo_inverse") and _singular(robot, q, name):
        # Undamped inverses at an exactly singular Jacobian return rounding noise: a 2e-12
        # relative change of the demand moved pseudo_inverse's raw command from (2.44, -0.75)
        # to (6.43, 3.03) at q = (0, 0, 2^-9, 0, 0). "The same command" is then not a
        # property they have; both commands must still be safe.
        assert_command_safe(robot, b, prev, dt, q)
    else:
        np.testing.assert_allclose(a.qdot, b.qdot, rtol=0, atol=1e-9)
    assert_command_safe(robot, a, prev, dt, q)


def _singular(robot: sg.Robot, q: np.ndarray, name: str) -> bool:
    """Whether the shell's translation Jacobian (reacting joints) is rank-deficient at ``q``
    (smallest singular value below 1e-9 of the largest)."""
    shell = robot.shell(name)
    J = sg.shell_jacobian(robot, q, shell)[np.ix_(shell.translation_rows, shell.reacting)]
    sv = np.linalg.svd(J, compute_uv=False)
    return bool(sv[-1] < 1e-9 * max(sv[0], 1e-300))


@pytest.mark.parametrize(("solver", "backend"), SOLVER_CASES, ids=SOLVER_IDS)
@settings(SAFETY, max_examples=20)
@given(scene=_scene(), data=st.data())
def test_missing_reading_makes_no_demand(
    solver: str, backend: str, scene: Any, data: st.DataObject
) -> None:
    """20 examples per solver (240): ``None`` and leaving the shell out are the same, flagged
    ``no_reading``, and make no demand."""
    robot, q, dt, prev = scene
    names = list(robot.shells)
    gone = data.draw(st.sampled_from(names), label="missing shell")
    others = {n: _in_range_reading(data.draw, robot.shells[n]) for n in names if n != gone}
    a, b = _twin_step(robot, solver, backend, prev, q, dt, {**others, gone: None}, others)
    assert f"no_reading:{gone}" in a.info.flags
    assert f"no_reading:{gone}" in b.info.flags
    assert not any(t.startswith(f"{gone}.") for t in a.info.active_tasks)
    if backend == "proxqp":  # proxsuite's SIMD sums vary in the last bits with the buffers'
        # alignment (3e-19 rad/s seen between two identical problems): equal to 1e-15
        np.testing.assert_allclose(a.qdot, b.qdot, rtol=0.0, atol=1e-15)
    else:
        np.testing.assert_array_equal(a.qdot, b.qdot)
    assert_command_safe(robot, a, prev, dt, q)


EXTREMES = [1e300, -1e300, 1e-300, -1e-300, 1e150, 0.0]


@pytest.mark.parametrize(("solver", "backend"), SOLVER_CASES, ids=SOLVER_IDS)
@settings(SAFETY, max_examples=25)
@given(data=st.data())
def test_huge_and_tiny_numbers_stay_safe(solver: str, backend: str, data: st.DataObject) -> None:
    """25 examples per solver (300): q, readings and dt built from 1e300, 1e-300, 1e150 (and
    ordinary values) give a finite command inside the limits, without numpy warnings."""
    robot = data.draw(robots(), label="robot")
    nq = robot.nq
    q = np.array(
        data.draw(
            st.lists(st.sampled_from([*EXTREMES, 0.3, math.pi / 2]), min_size=nq, max_size=nq)
        )
    )
    dt = data.draw(st.sampled_from([1e-300, 1e-150, 1e-6, 1e-3, 1.0, 1e150, 1e300]), label="dt")
    readings = {
        name: np.array(
            data.draw(
                st.lists(st.sampled_from([*EXTREMES, 0.01]), min_size=s.n_dofs, max_size=s.n_dofs)
            )
        )
        for name, s in robot.shells.items()
    }
    prev = data.draw(previous_commands(robot), label="qdot_prev")
    ctrl = make_controller(robot, solver, backend)
    ctrl.reset(qdot=prev)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        out = ctrl.step(q, readings, dt)
    assert_command_safe(robot, out, prev, dt, q)
    assert np.all(ctrl.limits.lower <= ctrl.limits.upper)  # the QP was given a feasible box


# ------------------------------------------------------------------ argument errors
@pytest.fixture(scope="module")
def ctrl() -> sg.Controller:
    return sg.Controller(robot_variant("paper"), solver="qp")


GOOD_Q = np.zeros(5)
GOOD_R = {"link3": [0.01, 0.0, 0.0]}


@pytest.mark.parametrize(
    ("q", "match"),
    [
        (np.zeros(4), r"q must have shape \(5,\)"),
        (np.zeros(6), r"q must have shape \(5,\)"),
        (np.zeros((5, 1)), r"q must have shape \(5,\)"),
        (5.0, r"q must have shape \(5,\)"),
        (["a", "b", "c", "d", "e"], r"q must be"),
        (["0", "0", "0", "0", "0"], r"q must be"),
        (np.zeros(5, dtype=complex), r"q must be"),
        (np.zeros(5, dtype=bool), r"q must be"),
        (None, r"q must be"),
        ({"joint1": 0.0}, r"q must be"),
    ],
)
def test_bad_q_is_a_value_error_naming_q(ctrl: sg.Controller, q: Any, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        ctrl.step(q, GOOD_R, 0.001)


@pytest.mark.parametrize(
    "dt", [0.0, -0.001, math.nan, math.inf, -math.inf, "0.001", None, True, [0.001], 1j]
)
def test_bad_dt_is_a_value_error_naming_dt(ctrl: sg.Controller, dt: Any) -> None:
    with pytest.raises(ValueError, match=r"^dt must be"):
        ctrl.step(GOOD_Q, GOOD_R, dt)


@pytest.mark.parametrize(
    ("readings", "match"),
    [
        ({"link3": [0.01, 0.0]}, r"readings\['link3'\] must have shape \(3,\)"),
        ({"link3": [[0.01, 0.0, 0.0]]}, r"readings\['link3'\] must have shape \(3,\)"),
        ({"link3": 0.01}, r"readings\['link3'\] must have shape \(3,\)"),
        ({"link3": ["a", "b", "c"]}, r"readings\['link3'\] must be 3 numbers"),
        ({"link3": ["0.01", "0", "0"]}, r"readings\['link3'\] must be 3 numbers"),
        ({"link3": "0.01"}, r"readings\['link3'\] must be 3 numbers"),
        (
            {"link3": np.array([0.01, 0, 0], dtype=complex)},
            r"readings\['link3'\] must be 3 numbers",
        ),
        ({"link3": [True, False, False]}, r"readings\['link3'\] must be 3 numbers"),
        ({"link3": {"tx": 0.01}}, r"readings\['link3'\] must be 3 numbers"),
        ({"link4": [0.01, 0.0, 0.0]}, r"readings: unknown shell 'link4'.*\['link3', 'link5'\]"),
        ({3: [0.01, 0.0, 0.0]}, r"readings: unknown shell 3"),
        ([[0.01, 0.0, 0.0]], r"readings must be a mapping"),
        ("link3", r"readings must be a mapping"),
    ],
)
def test_bad_readings_are_a_value_error_naming_them(
    ctrl: sg.Controller, readings: Any, match: str
) -> None:
    with pytest.raises(ValueError, match=match):
        ctrl.step(GOOD_Q, readings, 0.001)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"now": math.nan}, r"^now must be"),
        ({"now": math.inf}, r"^now must be"),
        ({"now": "1.0"}, r"^now must be"),
        ({"now": 1.0, "stamps": {"link3": "old"}}, r"^stamps\['link3'\] must be"),
        ({"now": 1.0, "stamps": {"link3": None}}, r"^stamps\['link3'\] must be"),
        ({"now": 1.0, "stamps": {"link9": 0.5}}, r"^stamps: unknown shell 'link9'"),
        ({"now": 1.0, "stamps": [0.5]}, r"^stamps must be a mapping"),
    ],
)
def test_bad_clock_arguments_are_value_errors(kwargs: dict[str, Any], match: str) -> None:
    ctrl = sg.Controller(robot_variant("paper"), solver="qp", input_timeout=0.1)
    with pytest.raises(ValueError, match=match):
        ctrl.step(GOOD_Q, GOOD_R, 0.001, **kwargs)


def test_errors_leave_the_controller_state_alone(ctrl: sg.Controller) -> None:
    """A rejected call does not count as a tick: the acceleration reference is unchanged."""
    ctrl.reset(qdot=np.full(5, 0.5))
    with pytest.raises(ValueError):
        ctrl.step(GOOD_Q, {"link3": [0.01]}, 0.001)
    np.testing.assert_array_equal(ctrl.qdot_prev, np.full(5, 0.5))
    ctrl.reset()
