"""The public seam: a robot's and a scenario's obstacles to a model; per-pair distances."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from tests.helpers import DATA

import shellguide as sg
from shellguide.core.errors import ConfigError
from shellguide.geometry import collision_model_for, pair_distances

PAPER = Path(__file__).resolve().parents[2] / "configs" / "robot_5dof.yaml"


def _robot_with(tmp_path: Path, **sections: object) -> sg.Robot:
    data = yaml.safe_load(PAPER.read_text())
    data.update(sections)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return sg.load_robot(path)


def test_nothing_configured_gives_no_model(paper_robot: sg.Robot) -> None:
    assert paper_robot.collision is None and paper_robot.obstacles == ()
    assert collision_model_for(paper_robot) is None


def test_robot_file_and_scenario_obstacles_are_merged(tmp_path: Path) -> None:
    table = {"type": "plane", "offset": -0.1, "name": "table", "ignore_links": ["link1"]}
    robot = _robot_with(tmp_path, obstacles=[table], collision={"radius": 0.04})
    ball = {"type": "sphere", "radius": 0.05, "position": [0.5, 0, 0.5], "name": "ball"}
    model = collision_model_for(robot, [ball])
    assert model is not None
    names = model.pair_names()
    assert ("link2", "table") in names and ("link1", "table") not in names
    assert ("link1", "ball") in names
    assert model.spec.radius == 0.04


def test_pair_distances_match_the_plane(tmp_path: Path) -> None:
    table = {"type": "plane", "offset": -0.1, "name": "table", "ignore_links": ["link1"]}
    robot = _robot_with(tmp_path, obstacles=[table])
    model = collision_model_for(robot)
    assert model is not None
    q = np.array([0.3, -0.4, 0.5, 0.2, -0.1])
    pairs = pair_distances(model, q)
    assert len(pairs) == len(model.pairs)
    for pair in pairs:
        if pair.name_b == "table":
            assert pair.kind == "world"
            # the witness on the table lies on its plane, the link's one 'distance' above it
            assert pair.point_b[2] == pytest.approx(-0.1, abs=1e-9)
            assert pair.point_a[2] - pair.point_b[2] == pytest.approx(pair.distance, abs=1e-9)
        else:
            assert pair.kind == "self"
            gap = np.linalg.norm(pair.point_a - pair.point_b)
            assert gap == pytest.approx(abs(pair.distance), abs=1e-6)


def test_errors_name_the_section_and_field(tmp_path: Path) -> None:
    robot = _robot_with(tmp_path, obstacles=[{"type": "box", "size": [1, 1]}])
    with pytest.raises(ConfigError, match=r"obstacles\[0\]\.box\.size"):
        collision_model_for(robot)
    robot = _robot_with(tmp_path, collision={"radius": -1})
    with pytest.raises(ConfigError, match=r"collision\.radius"):
        collision_model_for(robot)
    with pytest.raises(ConfigError, match=r"obstacles\[0\]\.sphere\.radius"):
        collision_model_for(
            robot.__class__(**{**robot.__dict__, "collision": None}),
            [{"type": "sphere", "radius": 0}],
        )


def test_iiwa_self_collision_model() -> None:
    robot = sg.load_robot(DATA / "robot_iiwa7.yaml")
    assert collision_model_for(robot) is None
    model = collision_model_for(robot, [{"type": "plane", "offset": -0.5}])
    assert model is not None and any(p.kind == "self" for p in model.pairs)
