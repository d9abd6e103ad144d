"""The whole-body QP: equals damped least squares when unconstrained, exact under saturation."""

from __future__ import annotations

import numpy as np
import pytest
import qpsolvers
import yaml
from tests.helpers import CONFIGS

import shellguide as sg
from shellguide.solvers.strategy import QPStrategy


def _unlimited_paper_robot() -> sg.Robot:
    data = yaml.safe_load((CONFIGS / "robot_5dof.yaml").read_text())
    for j in data["joints"]:
        j["velocity_limit"] = 1e6
        j["acceleration_limit"] = 1e9
    return sg.robot_from_config(data)


def _stacked(robot: sg.Robot, q: np.ndarray, readings: dict[str, np.ndarray]):
    """Independent stacking of every shell's selected rows, gains applied (eqs. 21-24) to
    each part's reading beyond its deadband (``gain (|r| - deadband) r / |r|``)."""
    rows, targets = [], []
    for name, r in readings.items():
        shell = robot.shell(name)
        J = sg.shell_jacobian(robot, q, shell)
        W = shell.selection_matrix() @ J
        mask = np.zeros(robot.nv)
        mask[shell.reacting] = 1.0
        W = W * mask
        gains = np.array(
            [
                shell.gain_translation if d.startswith("t") else shell.gain_rotation
                for d in shell.dofs
            ]
        )
        rows.append(W)
        demand = np.array(r, dtype=float)
        for index, deadband in (
            (shell.translation_index, shell.deadband_translation),
            (shell.rotation_index, shell.deadband_rotation),
        ):
            norm = np.linalg.norm(demand[index])
            demand[index] *= (norm - deadband) / norm
        targets.append(gains * demand)
    return np.vstack(rows), np.concatenate(targets)


def test_qp_equals_damped_least_squares_on_stacked_tasks(rng) -> None:
    robot = _unlimited_paper_robot()
    for backend in ("daqp", "proxqp", "quadprog", "osqp"):
        ctrl = sg.Controller(
            robot, solver="qp", backend=backend, damping=0.1, objective="least_squares"
        )
        for _ in range(5):
            q = rng.uniform(-2, 2, 5)
            # beyond the deadbands and their ramps (0.1 + 1 mm, 1 + 10 mrad): full weights
            readings = {
                n: rng.choice([-1.0, 1.0], 3) * rng.uniform(0.002, 0.01, 3) * [1, 1, 6]
                for n in ("link3", "link5")
            }
            ctrl.reset()
            out = ctrl.step(q, readings, dt=0.001)
            assert not out.info.fallback and out.info.active_limits == ()
            W, t = _stacked(robot, q, readings)
            expected = np.linalg.solve(W.T @ W + 0.1 * np.eye(5), W.T @ t)  # eq. 9, stacked
            np.testing.assert_allclose(out.qdot, expected, atol=1e-7, err_msg=backend)


def test_qp_weights_scale_their_terms(rng) -> None:
    robot = _unlimited_paper_robot()
    q = rng.uniform(-2, 2, 5)
    readings = {"link3": np.array([0.01, 0.0, 0.02])}
    ctrl = sg.Controller(
        robot, solver="qp", weights={"link3": (4.0, 0.25)}, objective="least_squares"
    )
    out = ctrl.step(q, readings, dt=0.001)
    W, t = _stacked(robot, q, readings)
    w = np.array([4.0, 4.0, 0.25])
    expected = np.linalg.solve(W.T @ (w[:, None] * W) + 0.1 * np.eye(5), W.T @ (w * t))
    np.testing.assert_allclose(out.qdot, expected, atol=1e-8)


@pytest.mark.parametrize("backend", sorted(set(qpsolvers.available_solvers)))
def test_qp_under_saturation_holds_every_limit_exactly(paper_robot, rng, backend) -> None:
    # (the Python engine: this tests the back-ends, daqp included)
    ctrl = sg.Controller(paper_robot, solver="qp", backend=backend, engine="python")
    dt = 0.004
    saturated = 0
    for _ in range(20):
        q = rng.uniform(-2, 2, 5)
        prev = rng.uniform(-1, 1, 5) * paper_robot.velocity_limit
        ctrl.reset(prev)
        readings = {"link3": np.array([0.04, -0.03, 0.3]), "link5": np.array([-0.03, 0.04, -0.3])}
        out = ctrl.step(q, readings, dt=dt)
        qd = out.qdot
        v, a = paper_robot.velocity_limit, paper_robot.acceleration_limit
        # exactly: against the bounds themselves, no tolerance
        assert np.all(qd <= v) and np.all(qd >= -v)
        assert np.all(qd <= prev + a * dt) and np.all(qd >= prev - a * dt)
        saturated += bool(out.info.active_limits)
        # same optimum as an exact active-set solution of the same QP
        assert isinstance(ctrl.strategy, QPStrategy)
        lo, hi = ctrl.limits.lower, ctrl.limits.upper
        exact = qpsolvers.solve_qp(
            ctrl.strategy.qp.H, ctrl.strategy.qp.g, lb=lo, ub=hi, solver="quadprog"
        )
        np.testing.assert_allclose(qd, exact, atol=1e-6, err_msg=backend)
    assert saturated == 20  # every case saturates: the test exercises the constraints


def test_qp_with_no_demand_decelerates(paper_robot) -> None:
    ctrl = sg.Controller(paper_robot, solver="qp")
    ctrl.reset(np.full(5, 2.0))
    out = ctrl.step(np.zeros(5), {}, dt=0.01)
    np.testing.assert_allclose(out.qdot, 2.0 - paper_robot.acceleration_limit * 0.01)
    assert out.info.solver == "rest"
