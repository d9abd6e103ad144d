"""The replay page's state on a real viser server (no browser): poses, layout, playback."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from tests.helpers import wait_until

from shellguide.view.data import load_replay
from shellguide.view.view_plots import downsample

viser = pytest.importorskip("viser", reason="the view extra (viser) is not installed")

from shellguide.view.replay import ReplayApp  # noqa: E402
from shellguide.view.scene import psi_color  # noqa: E402
from shellguide.view.server import start_server  # noqa: E402


@pytest.fixture
def app(result_dir: Path) -> Iterator[ReplayApp]:
    server = start_server("127.0.0.1", 0)
    replay_app = ReplayApp(server, load_replay(result_dir))
    yield replay_app
    replay_app.close()
    server.stop()


def _joint_positions(app: ReplayApp, method: str) -> np.ndarray:
    return np.array([node.position for _, node in app.methods[method].view.joint_nodes])


def test_slider_moves_every_robot_to_its_recorded_pose(app: ReplayApp) -> None:
    robot = app.robot
    data = robot.model.createData()
    before = _joint_positions(app, "qp")
    app.slider.value = 0.3
    for m, ms in app.methods.items():
        k = ms.run.index(0.3)
        pin.forwardKinematics(robot.model, data, ms.run.q[k])
        expected = np.array([data.oMi[j].translation for j, _ in ms.view.joint_nodes])
        assert np.allclose(_joint_positions(app, m), expected), m
    assert np.max(np.abs(_joint_positions(app, "qp") - before)) > 0.01
    assert "t = 0.300 s" in app.readout.content


def test_arrows_show_push_and_velocity(app: ReplayApp) -> None:
    app.slider.value = 0.2
    ms = app.methods["qp"]
    k = ms.run.index(0.2)
    push, vel = ms.push["link3"], ms.velocity["link3"]
    assert push.root.visible and vel.root.visible
    # Velocity arrow: its length is the shell point's speed times the display scale (a short
    # arrow's head is cut to half its length, scene.Arrow.set).
    length = app.velocity_scale * _speed(app, ms.run.q[k], ms.run.qdot[k])
    head = min(vel.head_length, 0.5 * length)
    assert vel.shaft.height + head == pytest.approx(length, rel=1e-6)
    psi = float(ms.run.psi_deg[k])
    assert vel._color == psi_color(psi)


def _speed(app: ReplayApp, q: Any, qdot: Any) -> float:
    model = app.robot.model
    J = pin.computeFrameJacobian(
        model, model.createData(), q, app.robot.shells["link3"].frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    return float(np.linalg.norm(J[:3] @ qdot))


def test_methods_hide_and_spread_side_by_side(app: ReplayApp) -> None:
    app.shown["dls"].value = False
    assert not app.methods["dls"].view.root.visible
    app.layout.value = "side by side"
    spots = np.array([ms.view.root.position for m, ms in app.methods.items() if m != "dls"])
    gaps = np.linalg.norm(np.diff(spots, axis=0), axis=1)
    assert np.allclose(gaps, 1.2 * app.drawing.reach) and np.allclose(spots.mean(axis=0), 0.0)
    assert app.camera[0][2] > 0  # the camera was moved back to frame them all
    app.layout.value = "overlay"
    assert all(np.allclose(ms.view.root.position, 0.0) for ms in app.methods.values())


def test_play_advances_and_stops_at_the_end(app: ReplayApp) -> None:
    app.speed.value = "4x"
    app.toggle_play()
    assert app.playing
    assert wait_until(lambda: float(app.slider.value) > 0.1)
    assert wait_until(lambda: not app.playing)  # 0.4 s of run at 4x: the end
    assert float(app.slider.value) == pytest.approx(app.replay.duration, abs=1e-9)
    app.toggle_play()  # from the end: starts over
    assert float(app.slider.value) < 0.1


def test_plots_are_bold_up_to_the_slider(app: ReplayApp) -> None:
    app.slider.value = 0.2
    app.plots.show_until(app.methods["qp"].run.index(0.2))
    x, *series = app.plots.psi.data
    bold = series[1::2]
    assert all(np.all(np.isnan(b[x > 0.2 + 1e-9])) for b in bold)
    assert any(np.any(np.isfinite(b[x <= 0.2])) for b in bold)


def test_downsample_keeps_the_spike() -> None:
    values = np.zeros(10_000)
    values[4321] = 90.0
    idx = downsample(values.size, values, 100)
    assert idx.size == 100 and 4321 in idx
    assert np.array_equal(downsample(50, values), np.arange(50))


def test_shell_frames_are_drawn_with_their_axes(app: ReplayApp) -> None:
    node = app.methods["qp"].view.shell_nodes["link3"]
    assert node.show_axes and node.axes_length > 0.02
    assert "z (shell axis) blue" in app.legend.content


def test_the_readout_names_each_shell(app: ReplayApp) -> None:
    app.slider.value = 0.2
    assert "qp, shell link3: psi" in app.readout.content
