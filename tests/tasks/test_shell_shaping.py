"""Continuity at the deadband and the direction split, as properties on random configurations.

A task's demand ramps in over its deadband (``gain * (|r| - deadband)``) and its QP weight
rises smoothly from zero: a reading crossing the deadband moves no solver's command by more
than a continuous function would (a switching task would jump by ``gain * deadband * |J^+|``,
about 1e-2 rad/s here, for a 2e-9 m change of the reading).
"""

from __future__ import annotations

import numpy as np
import pytest

import shellguide as sg
from shellguide.control.controller_config import SOLVERS
from shellguide.tasks import ShellTask
from shellguide.tasks.shaping import along_across_rows, deadband_ramp, smoothstep

SEEDS = range(12)
EPS = 1e-9


def _random_case(robot: sg.Robot, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, robot.nq)
    push = np.concatenate([rng.normal(size=2) * rng.uniform(1e-3, 4e-3), [0.0]])
    direction = rng.normal(size=2)
    return q, push, direction / np.linalg.norm(direction)


#: The QP and every closed form that never fails. SNS is not continuous: see below.
CONTINUOUS = [s for s in SOLVERS if s not in ("inverse", "pseudo_inverse", "sns")]


@pytest.mark.parametrize("solver", CONTINUOUS)
@pytest.mark.parametrize("seed", SEEDS)
def test_command_is_continuous_across_the_deadband(
    paper_robot: sg.Robot, solver: str, seed: int
) -> None:
    q, push, u = _random_case(paper_robot, seed)
    deadband = paper_robot.shell("link5").deadband_translation
    out = []
    for r in (deadband - EPS, deadband + EPS):
        ctrl = sg.Controller(paper_robot, solver=solver)
        reading = np.array([u[0] * r, u[1] * r, 0.0])
        out.append(ctrl.step(q, {"link3": push, "link5": reading}, 1.0).qdot)
    assert np.linalg.norm(out[1] - out[0]) <= 1e-5  # a jump would be ~1e-2 rad/s


def test_sns_priority_switch_jumps_at_the_deadband(paper_robot: sg.Robot) -> None:
    # Strict priorities are not continuous: the moment the link-5 translation (priority 2)
    # makes a demand, however small, every lower level (the rotations) is confined to its
    # null space. Documented in docs/guidance.md; this is why SNS is a baseline only.
    q, push, u = _random_case(paper_robot, 0)
    deadband = paper_robot.shell("link5").deadband_translation
    out = []
    for r in (deadband - EPS, deadband + EPS):
        ctrl = sg.Controller(paper_robot, solver="sns")
        reading = np.array([u[0] * r, u[1] * r, 0.0])
        out.append(ctrl.step(q, {"link3": push, "link5": reading}, 1.0).qdot)
    assert np.linalg.norm(out[1] - out[0]) > 1e-3


@pytest.mark.parametrize("seed", SEEDS)
def test_single_shell_command_starts_from_zero_at_the_deadband(
    paper_robot: sg.Robot, seed: int
) -> None:
    q, _, u = _random_case(paper_robot, seed)
    deadband = paper_robot.shell("link3").deadband_translation
    for solver in ("qp", "dls", "sns"):
        ctrl = sg.Controller(paper_robot, solver=solver)
        r = deadband + 1e-9
        qdot = ctrl.step(q, {"link3": np.array([u[0] * r, u[1] * r, 0.0])}, 1.0).qdot
        assert np.linalg.norm(qdot) <= 1e-5, solver


def test_deadband_ramp_is_continuous_and_flat_at_the_deadband() -> None:
    assert deadband_ramp(1e-4, 1e-4, 1e-3) == (0.0, 0.0)
    assert deadband_ramp(float("nan"), 1e-4, 1e-3) == (0.0, 0.0)
    excess, w = deadband_ramp(1.1e-4, 1e-4, 1e-3)
    assert excess == pytest.approx(1e-5) and w == pytest.approx(smoothstep(0.01))
    assert deadband_ramp(5e-3, 1e-4, 1e-3) == (pytest.approx(4.9e-3), 1.0)
    assert deadband_ramp(2e-4, 1e-4, 0.0) == (pytest.approx(1e-4), 1.0)  # width 0: a step
    xs = np.linspace(0.0, 1.0, 1001)
    ys = np.array([smoothstep(x) for x in xs])
    assert np.all(np.diff(ys) >= 0) and np.max(np.abs(np.diff(ys))) < 2e-3


def test_along_across_rows_are_an_orthogonal_change_of_rows() -> None:
    rng = np.random.default_rng(3)
    J = rng.normal(size=(2, 5))
    d = rng.normal(size=2)
    d /= np.linalg.norm(d)
    out = np.zeros((2, 5))
    along_across_rows(J, (float(d[0]), float(d[1])), out)
    np.testing.assert_allclose(out[0], d @ J)
    np.testing.assert_allclose(out[1], np.array([-d[1], d[0]]) @ J)
    np.testing.assert_allclose(out.T @ out, J.T @ J, atol=1e-12)  # same least squares


@pytest.mark.parametrize("seed", SEEDS)
def test_closed_forms_do_not_see_the_direction_split(paper_robot: sg.Robot, seed: int) -> None:
    # The fallback (a closed form) solves the QP's rotated rows: it must give the same command.
    q, push, _ = _random_case(paper_robot, seed)
    push = push * (5e-3 / np.linalg.norm(push))  # beyond the ramp: full weights
    kin = sg.Controller(paper_robot).kinematics
    kin.update(q)
    J = kin.jacobians["link3"]
    shell = paper_robot.shell("link3")
    split = ShellTask(shell, paper_robot.nv, objective="direction")
    plain = ShellTask(shell, paper_robot.nv, objective="least_squares")
    split.update_from(J, push.tolist())
    plain.update_from(J, push.tolist())
    for task in (split, plain):
        assert task.translation.active
    Jd, td = split.translation.jacobian, split.translation.target
    Jp, tp = plain.translation.jacobian, plain.translation.target
    dls = [A.T @ np.linalg.solve(A @ A.T + 0.1 * np.eye(2), t) for A, t in ((Jd, td), (Jp, tp))]
    np.testing.assert_allclose(dls[0], dls[1], atol=1e-12)
    assert split.translation.row_scale is not None
    np.testing.assert_allclose(
        split.translation.row_scale, [shell.weight_along, shell.weight_across]
    )


def test_hold_shell_keeps_full_weight_within_its_deadband(paper_robot: sg.Robot) -> None:
    from dataclasses import replace

    shell = replace(paper_robot.shell("link3"), hold=True)
    task = ShellTask(shell, paper_robot.nv, objective="direction")
    task.update_from(np.ones((6, paper_robot.nv)), [0.0, 0.0, 0.0])
    assert task.translation.active and task.rotation.active
    np.testing.assert_allclose(task.translation.target, 0.0)
    assert task.translation.row_scale is not None
    np.testing.assert_allclose(task.translation.row_scale, 1.0)
