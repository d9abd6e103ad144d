"""The Pinocchio model built from Table 1 against an independent product of DH matrices."""

from __future__ import annotations

import numpy as np

from shellguide.model.dh import DHParameters, dh_forward, dh_transform


def test_dh_transform_is_rz_tz_tx_rx() -> None:
    row = DHParameters(a=0.3, b=0.2, alpha=0.7)
    theta = 0.4
    c, s = np.cos(theta), np.sin(theta)
    Rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    Tz = np.eye(4)
    Tz[2, 3] = 0.2
    Tx = np.eye(4)
    Tx[0, 3] = 0.3
    ca, sa = np.cos(0.7), np.sin(0.7)
    Rx = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(dh_transform(row, theta), Rz @ Tz @ Tx @ Rx, atol=1e-15)


def test_pinocchio_model_matches_dh_product(paper_robot, rng) -> None:
    import pinocchio as pin

    robot = paper_robot
    assert robot.dh is not None
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, robot.nq)
        data = robot.model.createData()  # an independent reference pass
        pin.framesForwardKinematics(robot.model, data, q)
        poses = dh_forward(robot.dh, q)
        for i, link in enumerate(robot.link_names):
            got = data.oMf[robot.model.getFrameId(link)].homogeneous
            np.testing.assert_allclose(got, poses[i], atol=1e-12)
        flange = data.oMf[robot.model.getFrameId("flange")].homogeneous
        np.testing.assert_allclose(flange, poses[-1], atol=1e-12)


def test_theta_offset_shifts_the_joint(rng) -> None:
    rows = [DHParameters(0.1, 0.2, np.pi / 2, 0.5), DHParameters(0.0, 0.3, 0.0, -0.2)]
    q = rng.uniform(-1, 1, 2)
    shifted = [DHParameters(r.a, r.b, r.alpha) for r in rows]
    a = dh_forward(rows, q)
    b = dh_forward(shifted, q + np.array([0.5, -0.2]))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_allclose(x, y, atol=1e-12)


def test_paper_table_1_values(paper_robot) -> None:
    assert paper_robot.dh is not None
    b = [r.b for r in paper_robot.dh]
    np.testing.assert_allclose(b, [0.2905, 0.1885, 0.3835, 0.1745, 0.1900])
    np.testing.assert_allclose([r.alpha for r in paper_robot.dh], np.pi / 2)
    np.testing.assert_allclose([r.a for r in paper_robot.dh], 0.0)


def test_paper_table_2_limits(paper_robot) -> None:
    np.testing.assert_allclose(paper_robot.velocity_limit, [4 * np.pi / 3] * 4 + [2 * np.pi])
    np.testing.assert_allclose(paper_robot.acceleration_limit, [22, 22, 54, 54, 60])
    assert paper_robot.position_lower is None
