"""Which configurations the compiled engine runs, and that the rest run the Python path.

A configuration with a feature the engine lacks (collision rows, frame tasks) must run the
Python path, whose tick has them: the engine would otherwise drop the feature silently (seen
after the merge of issues 23 and 24: a wrist pushed down went 35 cm through the table).
"""

from __future__ import annotations

import math

import numpy as np

import shellguide as sg
from shellguide.geometry.query import pair_distances
from shellguide.sim.clearance import config_collision

TABLE = [
    {
        "type": "plane",
        "name": "table",
        "normal": [0, 0, 1],
        "offset": 0.2,
        "ignore_links": ["link1", "link2"],
    }
]


def test_the_default_runs_compiled(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot)
    res = ctrl.step(np.array([0, math.pi, 0, math.pi / 2, 0]), {"link3": [0.01, 0, 0]}, 1e-3)
    assert res.info.engine == "compiled"


def test_obstacles_run_the_python_path_and_hold_the_table(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot, obstacles=TABLE)
    model = config_collision(paper_robot, ctrl.config)
    assert model is not None
    shell = paper_robot.shells["link3"]
    q = np.array([0, math.pi / 2 + 0.3, 0.3, math.pi / 2, 0.0])
    closest = math.inf
    for _ in range(400):  # link 3 pushed down, at its full range, towards the table
        rot = paper_robot.frame_pose(q, "link3").rotation
        down = rot.T @ np.array([0.0, 0.0, -1.0])
        push = shell.range_translation * down[:2] / np.linalg.norm(down[:2])
        res = ctrl.step(q, {"link3": [*push, 0.0]}, 1e-3)
        assert res.info.engine == "python"
        q = q + res.qdot * 1e-3
        closest = min(closest, min(p.distance for p in pair_distances(model, q)))
    assert ctrl.collision is not None
    assert closest >= ctrl.collision.constraint.safety_distance - 1e-3


def test_frame_tasks_run_the_python_path(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot, frames=[{"frame": "flange", "orientation": "axis"}])
    res = ctrl.step(np.array([0, math.pi, 0, math.pi / 2, 0]), {"link3": [0.01, 0, 0]}, 1e-3)
    assert res.info.engine == "python"
