"""Collision model: shapes, pairs (adjacency, SRDF, include/exclude), distances, spec errors."""

from __future__ import annotations

from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest
from tests.helpers import DATA

import shellguide as sg
from shellguide.core.errors import ConfigError
from shellguide.geometry import CollisionConstraint, CollisionModel, parse_collision

IIWA = DATA / "robot_iiwa7.yaml"


def _model(robot: sg.Robot, **spec: object) -> CollisionModel:
    return CollisionModel(robot, parse_collision(spec))


def test_adjacent_links_are_not_paired(paper_robot: sg.Robot) -> None:
    names = _model(paper_robot).pair_names()
    # 5 links in a chain: the non-adjacent pairs only
    assert names == [
        ("link1", "link3"),
        ("link1", "link4"),
        ("link1", "link5"),
        ("link2", "link4"),
        ("link2", "link5"),
        ("link3", "link5"),
    ]


def test_include_and_exclude_lists(paper_robot: sg.Robot) -> None:
    sc = {"include": [["link1", "link2"]], "exclude": [["link1", "link3"], ["link5", "link2"]]}
    names = set(_model(paper_robot, self_collision=sc).pair_names())
    assert ("link1", "link2") in names
    assert ("link1", "link3") not in names and ("link2", "link5") not in names
    assert len(names) == 5


def test_srdf_disabled_pairs_are_removed(paper_robot: sg.Robot, tmp_path: Path) -> None:
    srdf = tmp_path / "robot.srdf"
    srdf.write_text(
        '<robot name="paper_5dof">'
        '<disable_collisions link1="link1" link2="link4" reason="Never"/>'
        '<disable_collisions link1="link5" link2="link3" reason="Never"/>'
        "</robot>"
    )
    names = _model(paper_robot, self_collision={"srdf": str(srdf)}).pair_names()
    assert ("link1", "link4") not in names and ("link3", "link5") not in names
    assert len(names) == 4


def test_missing_srdf_names_the_field(paper_robot: sg.Robot, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"self_collision\.srdf"):
        _model(paper_robot, self_collision={"srdf": str(tmp_path / "none.srdf")})


def test_dh_capsules_follow_the_dh_legs() -> None:
    rows = [{"a": 0.3, "b": 0.2, "alpha": 0.0}, {"a": 0.25, "b": 0.0, "alpha": 0.0}]
    joints = [{"name": f"j{i}", "velocity_limit": 1.0, "acceleration_limit": 5.0} for i in (1, 2)]
    robot = sg.robot_from_config({"name": "planar", "dh": rows, "joints": joints})
    model = CollisionModel(robot, parse_collision({"self_collision": {"enabled": False}}))
    objects = model.geometry.geometryObjects
    # link1: (0,0,0)-(0,0,0.2) and (0,0,0.2)-(0.3,0,0.2); link2: (0,0,0)-(0.25,0,0)
    assert [o.name for o in objects] == ["link1_0", "link1_1", "link2_0"]
    lengths = [2.0 * o.geometry.halfLength for o in objects]
    np.testing.assert_allclose(lengths, [0.2, 0.3, 0.25])
    np.testing.assert_allclose(objects[1].placement.translation, [0.15, 0.0, 0.2], atol=1e-12)


def _distances(robot: sg.Robot, spec: dict[str, object], q: np.ndarray) -> np.ndarray:
    cc = CollisionConstraint(CollisionModel(robot, parse_collision(spec)))
    cc.update_distances(q)
    return cc.rows.all_distances.copy()


def test_capsule_plane_and_sphere_sphere_distances(paper_robot: sg.Robot) -> None:
    # q = 0: link1 is the capsule from the base up z to 0.2905, radius 0.05
    q = np.zeros(5)
    spec = {
        "radius": 0.05,
        "self_collision": {"enabled": False},
        "links": {name: {"enabled": False} for name in ("link2", "link3", "link4", "link5")},
        "obstacles": [
            {"type": "plane", "normal": [0, 0, 2], "offset": -0.2},  # z <= -0.1 solid
            {"type": "plane", "normal": [1, 0, 0], "offset": -0.4},  # x <= -0.4 solid
            {"type": "sphere", "radius": 0.1, "position": [0.3, 0.4, 0.5]},
        ],
    }
    d = _distances(paper_robot, spec, q)
    top = np.array([0.0, 0.0, 0.2905])  # the capsule's upper end, closest to the sphere
    expected = [0.1 - 0.05, 0.4 - 0.05, np.linalg.norm(np.array([0.3, 0.4, 0.5]) - top) - 0.15]
    np.testing.assert_allclose(d, expected, atol=1e-9)


def test_sphere_sphere_between_links() -> None:
    # Two zero-length DH links are spheres at their joints: 0.4 m apart, radii 0.05 and 0.08
    rows = [{"a": 0.4}, {"a": 0.0}, {"a": 0.0}]
    joints = [{"name": f"j{i}", "velocity_limit": 1.0, "acceleration_limit": 5.0} for i in "123"]
    robot = sg.robot_from_config({"dh": rows, "joints": joints})
    spec = {
        "links": {"link1": {"enabled": False}, "link2": {"radius": 0.05}, "link3": {}},
        "self_collision": {"include": [["link2", "link3"]]},
        "radius": 0.08,
    }
    model = CollisionModel(robot, parse_collision(spec))
    assert model.pair_names() == [("link2", "link3")]
    cc = CollisionConstraint(model)
    cc.update_distances(np.zeros(3))
    # link2's sphere at x = 0.4, link3's at x = 0.4 too (a = 0): overlapping by 0.13
    np.testing.assert_allclose(cc.rows.all_distances, [-0.13], atol=1e-9)


def test_distances_match_coal_directly(paper_robot: sg.Robot, rng: np.random.Generator) -> None:
    spec = {
        "obstacles": [
            {
                "type": "box",
                "size": [0.4, 0.3, 0.2],
                "position": [0.4, 0.1, 0.2],
                "rpy": [0.1, 0.2, 0.3],
            }
        ]
    }
    model = CollisionModel(paper_robot, parse_collision(spec))
    cc = CollisionConstraint(model)
    data = paper_robot.model.createData()
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 5)
        cc.update_distances(q)
        pin.forwardKinematics(paper_robot.model, data, q)
        for k, pair in enumerate(model.pairs):
            poses = []
            for g in (pair.geom_a, pair.geom_b):
                obj = model.geometry.geometryObjects[g]
                poses.append(data.oMi[int(obj.parentJoint)] * obj.placement)
            objects = [
                model.geometry.geometryObjects[g].geometry for g in (pair.geom_a, pair.geom_b)
            ]
            result = coal.DistanceResult()
            coal.distance(
                objects[0],
                coal.Transform3s(poses[0].rotation, poses[0].translation),
                objects[1],
                coal.Transform3s(poses[1].rotation, poses[1].translation),
                coal.DistanceRequest(),
                result,
            )
            assert cc.rows.all_distances[k] == pytest.approx(result.min_distance, abs=1e-9)


def test_iiwa_capsules_and_self_pairs() -> None:
    robot = sg.load_robot(IIWA)
    model = CollisionModel(robot)
    assert len(model.geometry.geometryObjects) == len(robot.link_names)
    for a, b in model.pair_names():
        ia, ib = robot.link_names.index(a), robot.link_names.index(b)
        assert abs(ia - ib) >= 2, (a, b)


def test_urdf_collision_elements_are_used(tmp_path: Path) -> None:
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="arm"><link name="base"/>'
        '<link name="l1"><collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" '
        'length="0.4"/></geometry></collision></link>'
        '<link name="l2"><collision><geometry><sphere radius="0.07"/></geometry></collision>'
        "</link>"
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
        '<origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>'
    )
    robot_file = tmp_path / "robot.yaml"
    robot_file.write_text("urdf: arm.urdf\ndefault_acceleration_limit: 5.0\n")
    robot = sg.load_robot(robot_file)
    spec = {"obstacles": [{"type": "plane", "offset": -0.5, "ignore_links": ["base", "l1"]}]}
    model = CollisionModel(robot, parse_collision(spec))
    kinds = [type(o.geometry).__name__ for o in model.geometry.geometryObjects]
    assert kinds[:2] == ["Cylinder", "Sphere"]
    cc = CollisionConstraint(model)
    cc.update_distances(np.zeros(2))
    # base (no <collision>) gets a sphere at its origin: a self pair with l2 (not adjacent)
    assert model.pair_names() == [("l2", "base"), ("l2", "plane0")]
    np.testing.assert_allclose(cc.rows.all_distances, [0.4 - 0.05 - 0.07, 0.9 - 0.07], atol=1e-9)


@pytest.mark.parametrize(
    ("obstacle", "field"),
    [
        ({"type": "box", "size": [0.1, 0.2]}, r"obstacles\[0\]\.box\.size"),
        ({"type": "sphere", "radius": -1}, r"obstacles\[0\]\.sphere\.radius"),
        ({"type": "cylinder"}, r"obstacles\[0\]"),
        ({"type": "plane", "normal": [0, 0, 0]}, r"obstacles\[0\]\.plane\.normal"),
        ({"type": "capsule", "points": [[0, 0, 0]], "radius": 0.1}, r"capsule\.points"),
        ({"type": "mesh"}, r"obstacles\[0\]\.mesh"),
        ({"type": "sphere", "radius": 0.1, "colour": 1}, r"colour"),
    ],
)
def test_bad_obstacle_names_the_field(obstacle: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        parse_collision({"obstacles": [obstacle]}, "robot.yaml")


def test_unknown_links_name_the_field(paper_robot: sg.Robot, tmp_path: Path) -> None:
    with pytest.raises(
        ConfigError, match=r"collision\.obstacles\[0\]\.ignore_links\.base: unknown link; links are"
    ):
        _model(paper_robot, obstacles=[{"type": "plane", "ignore_links": ["base"]}])
    with pytest.raises(ConfigError, match=r"self_collision\.exclude\[0\]\.link9"):
        _model(paper_robot, self_collision={"exclude": [["link1", "link9"]]})
    with pytest.raises(ConfigError, match=r"obstacles\[0\]\.file: mesh file .* not found"):
        _model(paper_robot, obstacles=[{"type": "mesh", "file": str(tmp_path / "no.stl")}])
    with pytest.raises(ConfigError, match="influence_distance"):
        parse_collision({"safety_distance": 0.2, "influence_distance": 0.1})


def test_inline_mesh_obstacle(paper_robot: sg.Robot) -> None:
    # a square of two triangles at z = 0.6 above the base, the capsule top is at 0.2905 + r
    square = {
        "type": "mesh",
        "vertices": [[-1, -1, 0.6], [1, -1, 0.6], [1, 1, 0.6], [-1, 1, 0.6]],
        "triangles": [[0, 1, 2], [0, 2, 3]],
    }
    spec = {
        "self_collision": {"enabled": False},
        "obstacles": [square],
        "links": {n: {"enabled": False} for n in ("link2", "link3", "link4", "link5")},
    }
    d = _distances(paper_robot, spec, np.zeros(5))
    np.testing.assert_allclose(d, [0.6 - 0.2905 - 0.05], atol=1e-6)
