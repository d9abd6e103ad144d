"""Live guidance on a real viser server (no browser): a reading moves the robot along it."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pinocchio as pin
import pytest
from tests.helpers import wait_until

import shellguide as sg

viser = pytest.importorskip("viser", reason="the view extra (viser) is not installed")

from shellguide.view.live import LiveApp  # noqa: E402
from shellguide.view.server import start_server  # noqa: E402

Q0 = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])


@pytest.fixture
def app(paper_robot: sg.Robot) -> Iterator[LiveApp]:
    server = start_server("127.0.0.1", 0)
    live = LiveApp(server, paper_robot, q0=Q0, solver="qp")
    live.start()
    yield live
    live.close()
    server.stop()


def _point(robot: sg.Robot, q: np.ndarray, shell: str) -> np.ndarray:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return np.asarray(data.oMf[robot.shells[shell].frame_id].translation).copy()


def test_push_moves_the_shell_point_along_the_push(app: LiveApp) -> None:
    robot = app.robot
    start = _point(robot, app.q, "link3")
    R = robot.frame_pose(app.q, "link3_shell").rotation
    app.set_reading("link3", np.array([0.01, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))
    assert wait_until(lambda: np.linalg.norm(_point(robot, app.q, "link3") - start) > 0.005)
    moved = _point(robot, app.q, "link3") - start
    push = R[:, 0]  # the reading's tx, in the world
    cos = float(moved @ push) / float(np.linalg.norm(moved))
    assert cos > 0.9, cos
    assert app.loop.error is None and app.loop.ticks > 10
    assert app.page_frames > 0


def test_gizmo_pose_is_clamped_to_the_shell_range(app: LiveApp) -> None:
    shell = app.robot.shells["link3"]
    angle = 3.0 * shell.range_rotation
    wxyz = np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])
    app.set_reading("link3", np.array([1.0, 1.0, 0.5]), wxyz)
    tx, ty, rz = app.readings["link3"]
    assert np.hypot(tx, ty) == pytest.approx(shell.range_translation)
    assert tx == pytest.approx(ty)
    assert rz == pytest.approx(shell.range_rotation)
    app.set_reading("link3", np.array([np.nan, 0.0, 0.0]), wxyz)
    assert np.all(app.readings["link3"] == 0.0)  # never a NaN reading


def test_release_stops_and_reset_returns(app: LiveApp) -> None:
    app.set_reading("link3", np.array([0.01, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))
    assert wait_until(lambda: np.linalg.norm(app.qdot) > 1e-3)
    app.release("link3")
    assert np.all(app.readings["link3"] == 0.0)
    assert tuple(app.gizmos["link3"].position) == (0.0, 0.0, 0.0)
    assert wait_until(lambda: np.linalg.norm(app.qdot) < 1e-9)
    app.reset()
    assert wait_until(lambda: np.allclose(app.q, Q0))


def test_solver_switch_keeps_the_acceleration_limit(paper_robot: sg.Robot) -> None:
    server = start_server("127.0.0.1", 0)
    try:
        live = LiveApp(server, paper_robot, q0=Q0, solver="jacobian_transpose")  # not started
        live.set_reading("link3", np.array([0.04, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))
        for _ in range(300):
            live._tick()
        before = live.qdot.copy()
        assert np.linalg.norm(before) > 0.05
        live.solver.value = "dls"  # the GUI callback
        live._tick()
        assert live.ctrl.config.solver == "dls" and live.last_solver.startswith("dls")
        # The new controller started from the robot's joint velocity, so its first command
        # is within one tick's acceleration of it: no jump to the new strategy's answer.
        step = np.abs(live.qdot - before)
        assert np.all(step <= paper_robot.acceleration_limit * live.dt + 1e-9), step
        for _ in range(300):
            live._tick()
        assert np.linalg.norm(live.qdot - before) > 1e-3  # and it does converge elsewhere
    finally:
        server.stop()


def test_a_urdf_robot_follows_too() -> None:
    from tests.helpers import ROOT

    robot = sg.load_robot(ROOT / "tests" / "data" / "robot_iiwa7.yaml")
    server = start_server("127.0.0.1", 0)
    try:
        q0 = np.array([0.0, 0.5, 0.0, -1.0, 0.0, 0.8, 0.0])
        live = LiveApp(server, robot, q0=q0)  # not started: ticks by hand
        live.set_reading("upper_arm", np.array([0.02, 0.0, 0.0]), np.array([1.0, 0, 0, 0]))
        for _ in range(100):
            live._tick()
        assert np.linalg.norm(live.q - q0) > 1e-3 and np.all(np.isfinite(live.q))
        live.draw()
        assert live.page_frames == 1
    finally:
        server.stop()
