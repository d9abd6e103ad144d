"""Shell Jacobians (eq. 20) against finite differences and the S J R product (eqs. 21-24)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from tests.helpers import DATA

import shellguide as sg
from shellguide.model.dh import dh_forward


def _shell_pose(robot: sg.Robot, q: np.ndarray, shell: sg.Shell) -> pin.SE3:
    data = robot.model.createData()  # an independent reference pass
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[shell.frame_id].copy()


def _fd_jacobian(robot: sg.Robot, q: np.ndarray, shell: sg.Shell, h: float = 1e-6) -> np.ndarray:
    """Link-frame twist by central differences of the forward kinematics."""
    J = np.zeros((6, robot.nv))
    for j in range(robot.nv):
        dq = np.zeros(robot.nv)
        dq[j] = h
        Mp = _shell_pose(robot, q + dq, shell)
        Mm = _shell_pose(robot, q - dq, shell)
        M0 = _shell_pose(robot, q, shell)
        # body-frame velocity: R^T (p+ - p-) / 2h and log(R^T R+) - log(R^T R-) over 2h
        J[:3, j] = M0.rotation.T @ (Mp.translation - Mm.translation) / (2 * h)
        wp = pin.log3(M0.rotation.T @ Mp.rotation)
        wm = pin.log3(M0.rotation.T @ Mm.rotation)
        J[3:, j] = (wp - wm) / (2 * h)
    return J


@pytest.mark.parametrize("config", ["paper", "urdf"])
def test_jacobian_matches_finite_differences(config, paper_robot, rng) -> None:
    robot = paper_robot if config == "paper" else sg.load_robot(DATA / "robot_iiwa7.yaml")
    for _ in range(10):
        q = rng.uniform(-2.0, 2.0, robot.nq)
        for shell in robot.shells.values():
            J = sg.shell_jacobian(robot, q, shell, frame="link")
            np.testing.assert_allclose(J, _fd_jacobian(robot, q, shell), atol=1e-7)
            Jw = sg.shell_jacobian(robot, q, shell, frame="world")
            R = _shell_pose(robot, q, shell).rotation
            np.testing.assert_allclose(Jw[:3], R @ J[:3], atol=1e-12)
            np.testing.assert_allclose(Jw[3:], R @ J[3:], atol=1e-12)


def test_point_velocity_matches_dh_product(paper_robot, rng) -> None:
    """The shell point's world velocity from an independent DH product, differentiated."""
    robot = paper_robot
    assert robot.dh is not None
    shell = robot.shell("link3")
    h = 1e-6

    def point(q: np.ndarray) -> np.ndarray:
        T = dh_forward(robot.dh, q)[2]  # link 3 body frame
        return T[:3, :3] @ shell.point + T[:3, 3]

    q = rng.uniform(-2, 2, 5)
    Jw = sg.shell_jacobian(robot, q, shell, frame="world")
    for j in range(5):
        dq = np.zeros(5)
        dq[j] = h
        np.testing.assert_allclose(Jw[:3, j], (point(q + dq) - point(q - dq)) / (2 * h), atol=1e-7)


def test_selected_reduced_jacobian_is_S_J_R(paper_robot, rng) -> None:
    robot = paper_robot
    q = rng.uniform(-2, 2, 5)
    for shell in robot.shells.values():
        J = sg.shell_jacobian(robot, q, shell)
        W = sg.selected_reduced_jacobian(J, shell)
        S = shell.selection_matrix()
        R = shell.reduction_matrix(robot.nv)
        np.testing.assert_allclose(W, S @ J @ R)  # eq. 23
        Wr, Wt = sg.split_rotation_translation(J, shell)  # eq. 24
        np.testing.assert_allclose(np.vstack([Wr, Wt]), W[[2, 0, 1]])


def test_paper_selection_matrix_uses_angular_first_order() -> None:
    S_internal = sg.selection_matrix(["tx", "ty", "rz"])
    S_paper = sg.selection_matrix(["tx", "ty", "rz"], convention="paper")
    t_internal = np.arange(6.0)  # [v; w]
    t_paper = np.concatenate([t_internal[3:], t_internal[:3]])  # [w; v], eq. 2
    np.testing.assert_array_equal(S_internal @ t_internal, S_paper @ t_paper)


def test_link3_shell_rotation_is_joint3(paper_robot, rng) -> None:
    """The rotational input of each shell is aligned with its joint axis (sec. 5.1)."""
    q = rng.uniform(-2, 2, 5)
    J = sg.shell_jacobian(paper_robot, q, "link3")
    assert J[5, 2] == pytest.approx(1.0)
    np.testing.assert_allclose(J[:2, 2], 0.0, atol=1e-12)  # joint 3 does not translate its axis


def test_one_configuration_updates_shell_and_frame_jacobians_and_integrates(
    paper_robot: sg.Robot,
) -> None:
    """The kinematic state (issue 19): one Pinocchio pass gives the shell Jacobians (into the
    same arrays every time), any frame's Jacobian and pose; integrate is pin.integrate."""
    rng = np.random.default_rng(5)
    state = sg.Configuration(paper_robot)
    arrays = {name: id(j) for name, j in state.jacobians.items()}
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, paper_robot.nq)
        state.update(q)
        for name, shell in paper_robot.shells.items():
            np.testing.assert_array_equal(
                state.jacobians[name], sg.shell_jacobian(paper_robot, q, shell)
            )
            np.testing.assert_array_equal(state.shell_jacobian(name), state.jacobians[name])
            assert np.allclose(
                state.pose(shell).homogeneous, _shell_pose(paper_robot, q, shell).homogeneous
            )
        link = state.frame_jacobian("link3", "world")
        assert link.shape == (6, paper_robot.nv)
        qdot = rng.normal(size=paper_robot.nv)
        expected = pin.integrate(paper_robot.model, q, qdot * 0.01)
        np.testing.assert_array_equal(state.integrate(qdot, 0.01), expected)
        state.integrate_inplace(qdot, 0.01)
        np.testing.assert_array_equal(state.q, expected)
    assert {name: id(j) for name, j in state.jacobians.items()} == arrays
    assert sg.RobotState is sg.Configuration and sg.ShellKinematics is sg.Configuration
    assert not hasattr(paper_robot, "data")  # no robot-wide data nobody updates


def test_update_frames_is_forward_kinematics_without_jacobians(paper_robot: sg.Robot) -> None:
    """The placements-only update (the simulated hand, the view's drawings) gives the joint
    and frame poses of Pinocchio's forward kinematics at the same ``q``, bit for bit."""
    rng = np.random.default_rng(11)
    state = sg.Configuration(paper_robot)
    data = paper_robot.model.createData()
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, paper_robot.nq)
        state.update_frames(q)
        pin.framesForwardKinematics(paper_robot.model, data, q)
        np.testing.assert_array_equal(state.q, q)
        for j in range(paper_robot.model.njoints):
            np.testing.assert_array_equal(state.joint_pose(j).homogeneous, data.oMi[j].homogeneous)
        for shell in paper_robot.shells.values():
            np.testing.assert_array_equal(
                state.frame_pose(shell.frame_id).homogeneous, data.oMf[shell.frame_id].homogeneous
            )
