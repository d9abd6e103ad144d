"""An un-pushed shell's yield (shellguide.tasks.dominance): continuous, mass-free."""

from __future__ import annotations

import numpy as np
import pytest

import shellguide as sg
from shellguide.control.guidance_defaults import SHELL_YIELD
from shellguide.tasks.dominance import ShellYield

Q = np.array([0.3, 2.6, 0.4, 1.2, 0.3])


def _yield_task(ctrl: sg.Controller) -> ShellYield:
    return next(t for t in ctrl.tasks if isinstance(t, ShellYield))


def test_factor_shape() -> None:
    task = ShellYield([], SHELL_YIELD)
    assert task.factor(0.003, 0.0) == 1.0  # no other push: full weight
    assert task.factor(0.0001, 0.02) == 0.0  # below a fifth of the ratio
    assert task.factor(0.02 * SHELL_YIELD, 0.02) == 1.0
    xs = np.linspace(0.0, 0.01, 2001)
    fs = np.array([task.factor(x, 0.02) for x in xs])
    assert np.all(np.diff(fs) >= 0.0)
    # Lipschitz: the smoothstep's slope 1.5 over the ramp (high - low) * other.
    slope = 1.5 / ((task.high - task.low) * 0.02)
    assert np.max(np.abs(np.diff(fs)) / np.diff(xs)) <= slope * (1 + 1e-9)
    # The other shell's push fading to nothing gives the full weight back continuously.
    assert task.factor(0.001, 1e-12) == 1.0
    assert task.factor(0.001, 0.001 / SHELL_YIELD) == pytest.approx(1.0)


@pytest.mark.parametrize("ratio", [SHELL_YIELD / 5, SHELL_YIELD / 2, SHELL_YIELD])
def test_command_is_continuous_across_the_yield(paper_robot: sg.Robot, ratio: float) -> None:
    # link 3 pushed 10 mm beyond its deadband, link 5 at the yield's thresholds: a change of
    # eps of the link-5 reading moves the command by O(eps), on a free first tick.
    d = paper_robot.shell("link3").deadband_translation
    other = 0.01
    base = d + ratio * other
    eps = 1e-9
    outs = []
    for r in (base - eps, base + eps):
        ctrl = sg.Controller(paper_robot, reading_time_constant=0.0, engine="python")
        readings = {"link3": [d + other, 0.0, 0.0], "link5": [0.0, r, 0.0]}
        outs.append(ctrl.step(Q, readings, 1.0).qdot)
    slope = float(np.linalg.norm(outs[1] - outs[0]) / (2 * eps))
    assert slope < 1e5, slope  # a switch would be ~1/eps = 1e9


def test_yield_scales_the_unpushed_shell_only(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot, reading_time_constant=0.0, engine="python")
    d = paper_robot.shell("link3").deadband_translation
    ctrl.step(Q, {"link3": [d + 0.02, 0.0, 0.0], "link5": [0.0, d + 0.001, 0.0]}, 1.0)
    factors = _yield_task(ctrl).factors
    assert factors["link3"] == 1.0 and factors["link5"] < 1.0
    assert ctrl.shell_tasks["link5"].translation_ramp < 1.0
    # Two comparable pushes (two hands): both keep their full weight.
    ctrl.step(Q, {"link3": [d + 0.02, 0.0, 0.0], "link5": [0.0, d + 0.015, 0.0]}, 1.0)
    assert _yield_task(ctrl).factors == {"link3": 1.0, "link5": 1.0}
    # Off: no task; the least-squares QP and the closed forms have none.
    assert not any(
        isinstance(t, ShellYield) for t in sg.Controller(paper_robot, shell_yield=0).tasks
    )
    plain = sg.Controller(paper_robot, objective="least_squares")
    assert not any(isinstance(t, ShellYield) for t in plain.tasks)
