"""Obstacles and closest distances in the 3-D page (issue 23 item 4), on a real viser server
(no browser): the obstacle nodes exist, the witness segments follow the recorded q in replay
and the dragged robot live, the nearest pair highlighted."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from tests.helpers import wait_until

import shellguide as sg
from shellguide.geometry import CollisionModel, parse_collision
from shellguide.sim.clearance import Clearance
from shellguide.view.data import load_replay

viser = pytest.importorskip("viser", reason="the view extra (viser) is not installed")

from shellguide.view.live import LiveApp  # noqa: E402
from shellguide.view.obstacle_view import NEAREST_COLOR, ObstacleView  # noqa: E402
from shellguide.view.replay import ReplayApp  # noqa: E402
from shellguide.view.server import start_server  # noqa: E402

Q0 = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])
#: Every obstacle type, near the paper robot's arm at its trajectory-1 poses.
OBSTACLES: list[dict[str, Any]] = [
    {"type": "plane", "offset": 0.2, "name": "table", "ignore_links": ["link1"]},
    {"type": "box", "size": [0.2, 0.2, 0.2], "position": [0.3, -0.2, 0.6], "name": "crate"},
    {"type": "sphere", "radius": 0.05, "position": [-0.25, -0.2, 0.7], "name": "ball"},
    {"type": "capsule", "points": [[0.2, 0.2, 0.4], [0.2, 0.2, 0.8]], "radius": 0.03},
    {
        "type": "mesh",
        "position": [-0.3, 0.2, 0.4],
        "vertices": [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]],
        "triangles": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    },
]


def _collision(robot: sg.Robot) -> CollisionModel:
    spec = {"obstacles": OBSTACLES, "influence_distance": 0.4, "safety_distance": 0.02}
    return CollisionModel(robot, parse_collision(spec))


def _check_segments(view: ObstacleView, q: np.ndarray, *, drawing: bool = False) -> np.ndarray:
    """The drawn segments join witness points of the pairs within d_i at ``q`` (as long as
    the pairs' distances), closest first, the first highlighted; returns the segments.
    ``drawing``: the page draws concurrently (live), so the view's own arrays are not
    compared with the drawn ones."""
    expected = Clearance(view.clearance.collision)
    expected.update(q)
    near = expected.within(view.influence)
    assert near.size > 0 and view.segments.visible and view.nearest.visible
    # the view measured at q (witness points of parallel segments are not unique: coal
    # warm-starts, so the points are compared with the view's own measurement)
    points = np.array(view.segments.points, dtype=np.float64)  # a copy: the page redraws
    assert points.shape == (near.size, 2, 3)
    drawn = view.clearance
    want = np.stack([drawn.point_a[near], drawn.point_b[near]], axis=1)
    if not drawing:
        np.testing.assert_allclose(view.clearance.distance, expected.distance, atol=1e-9)
        np.testing.assert_allclose(points, want, atol=1e-6)
    lengths = np.linalg.norm(points[:, 0] - points[:, 1], axis=1)
    apart = expected.distance[near] > 0
    np.testing.assert_allclose(lengths[apart], expected.distance[near][apart], atol=1e-6)
    np.testing.assert_allclose(np.asarray(view.nearest.points)[0], points[0], atol=1e-6)
    assert tuple(np.asarray(view.nearest.colors)[0, 0]) == NEAREST_COLOR
    name_a, name_b = expected.names[int(near[0])]
    assert view.label.text.startswith(f"{name_a}-{name_b}:")
    return points


@pytest.fixture
def replay_app(result_dir: Path) -> Iterator[ReplayApp]:
    server = start_server("127.0.0.1", 0)
    replay = load_replay(result_dir)
    models = {m: _collision(replay.robot) for m in replay.runs}
    app = ReplayApp(server, dataclasses.replace(replay, collision=models))
    yield app
    app.close()
    server.stop()


def test_replay_draws_obstacles_and_moves_the_segments(replay_app: ReplayApp) -> None:
    ms = replay_app.methods["qp"]
    assert ms.obstacles is not None
    assert len(ms.obstacles.obstacles) == len(OBSTACLES)
    names = [node.name for node in ms.obstacles.obstacles]
    assert all(n.startswith("/qp/obstacles/") for n in names)
    replay_app.slider.value = 0.0
    wait_until(lambda: replay_app.frames > 0)
    first = _check_segments(ms.obstacles, ms.run.q[ms.run.index(0.0)])
    replay_app.slider.value = 0.3
    later = _check_segments(ms.obstacles, ms.run.q[ms.run.index(0.3)])
    assert first.shape != later.shape or np.max(np.abs(first - later)) > 1e-3
    assert "qp: nearest pair" in replay_app.readout.content


@pytest.fixture
def live_app(paper_robot: sg.Robot) -> Iterator[LiveApp]:
    server = start_server("127.0.0.1", 0)
    live = LiveApp(server, paper_robot, q0=Q0, solver="qp", collision=_collision(paper_robot))
    live.start()
    yield live
    live.close()
    server.stop()


def test_live_drag_moves_the_segments(live_app: LiveApp) -> None:
    view = live_app.obstacles
    assert view is not None and len(view.obstacles) == len(OBSTACLES)
    live_app.draw()
    start_q = live_app.q.copy()
    first = _check_segments(view, start_q, drawing=True)
    live_app.set_reading("link3", np.array([0.01, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))
    assert wait_until(lambda: float(np.linalg.norm(live_app.q - start_q)) > 0.05)
    live_app.release("link3")
    assert wait_until(lambda: float(np.linalg.norm(live_app.qdot)) == 0.0)
    live_app.draw()
    later = _check_segments(view, live_app.q, drawing=True)
    assert first.shape != later.shape or np.max(np.abs(first - later)) > 1e-3
    assert "nearest pair" in live_app.status_text()
