"""What is drawn of a robot: DH skeletons that connect the joints, URDF visuals placed right."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import shellguide as sg
from shellguide.view.geometry import robot_drawing, rotation_to_wxyz

DATA = Path(__file__).resolve().parents[1] / "data"


def _world(M: pin.SE3, p: np.ndarray) -> np.ndarray:
    return np.asarray(M.rotation @ p + M.translation)


def test_dh_skeleton_connects_each_joint_to_the_next(paper_robot: sg.Robot) -> None:
    drawing = robot_drawing(paper_robot)
    assert not drawing.from_visuals
    model, data = paper_robot.model, paper_robot.model.createData()
    q = np.array([0.3, 2.0, -0.7, 1.2, 0.4])
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    ends = [data.oMi[j + 1].translation for j in range(1, model.njoints - 1)]
    ends.append(data.oMf[model.getFrameId("flange")].translation)
    for jd, end in zip(drawing.joints, ends, strict=True):
        M = data.oMi[jd.joint_id]
        assert np.allclose(jd.axis, [0, 0, 1])
        # Table 1 rows have a = 0: one segment along the joint axis, of length b.
        start, stop = jd.segments[0][0], jd.segments[-1][1]
        assert np.allclose(_world(M, start), M.translation)
        assert np.allclose(_world(M, stop), end, atol=1e-12)
    assert drawing.reach == pytest.approx(0.2905 + 0.1885 + 0.3835 + 0.1745 + 0.19)


def test_dh_offset_row_draws_along_z_then_x() -> None:
    robot = sg.robot_from_config(
        {
            "name": "two",
            "dh": [{"a": 0.3, "b": 0.2, "alpha": 0.0}, {"a": 0.25, "b": 0.0, "alpha": 0.0}],
            "default_velocity_limit": 1.0,
            "default_acceleration_limit": 1.0,
            "shells": [{"name": "s", "link": "link1"}],
        }
    )
    segs = robot_drawing(robot).joints[0].segments
    assert len(segs) == 2
    assert np.allclose(segs[0][1], [0, 0, 0.2]) and np.allclose(segs[1][1], [0.3, 0, 0.2])


def test_urdf_visuals_are_placed_in_their_joint_frame(tmp_path: Path) -> None:
    trimesh = pytest.importorskip("trimesh", reason="trimesh comes with the view extra")
    trimesh.creation.icosphere(subdivisions=1, radius=1.0).export(tmp_path / "ball.stl")
    (tmp_path / "arm.urdf").write_text(
        """<robot name="arm">
  <link name="base"/>
  <link name="l1">
    <visual><origin xyz="0 0 0.1"/><geometry><box size="0.1 0.2 0.3"/></geometry>
      <material name="red"><color rgba="1 0 0 1"/></material></visual>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="l2">
    <visual><origin xyz="0.5 0 0"/><geometry><mesh filename="ball.stl" scale="0.05 0.05 0.05"/>
      </geometry></visual>
  </link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>"""
    )
    (tmp_path / "arm.yaml").write_text(
        "name: arm\nurdf: arm.urdf\ndefault_acceleration_limit: 5\n"
        "shells:\n  - {name: s, link: l1}\n"
    )
    robot = sg.load_robot(tmp_path / "arm.yaml")
    drawing = robot_drawing(robot)
    assert drawing.from_visuals
    box, ball = drawing.joints[0].visuals[0], drawing.joints[1].visuals[0]
    assert np.allclose(drawing.joints[0].axis, [0, 1, 0])
    assert np.allclose(box.vertices.min(axis=0), [-0.05, -0.1, -0.05])
    assert np.allclose(box.vertices.max(axis=0), [0.05, 0.1, 0.25])
    assert box.color == (255, 0, 0)
    assert np.allclose(ball.vertices.mean(axis=0), [0.5, 0, 0], atol=1e-3)
    assert np.max(np.linalg.norm(ball.vertices - [0.5, 0, 0], axis=1)) == pytest.approx(0.05)
    assert not robot_drawing(robot, skeleton=True).from_visuals


def test_urdf_without_visuals_gets_a_skeleton() -> None:
    robot = sg.load_robot(DATA / "robot_iiwa7.yaml")
    drawing = robot_drawing(robot)
    assert not drawing.from_visuals
    assert len(drawing.joints) == 7
    assert sum(len(j.segments) for j in drawing.joints) >= 6


def test_quaternion_convention_is_wxyz() -> None:
    R = pin.utils.rpyToMatrix(0.0, 0.0, np.pi / 2)
    w, x, y, z = rotation_to_wxyz(R)
    assert np.allclose([w, x, y, z], [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])


_PKG_URDF = """<robot name="arm">
  <link name="base"><visual><geometry><mesh filename="{base}"/></geometry></visual></link>
  <link name="l1"><visual><geometry><mesh filename="{link}"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="l2"/>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>"""


def _package_robot(root: Path, base: str, link: str) -> sg.Robot:
    """A URDF at ``root/arm_description/urdf/arm.urdf``, meshes under ``.../meshes``."""
    trimesh = pytest.importorskip("trimesh", reason="trimesh comes with the view extra")
    meshes = root / "arm_description" / "meshes"
    meshes.mkdir(parents=True)
    trimesh.creation.box(extents=(0.1, 0.1, 0.1)).export(meshes / "box.stl")
    urdf_dir = root / "arm_description" / "urdf"
    urdf_dir.mkdir()
    (urdf_dir / "arm.urdf").write_text(_PKG_URDF.format(base=base, link=link))
    (urdf_dir / "arm.yaml").write_text("name: arm\nurdf: arm.urdf\ndefault_acceleration_limit: 5\n")
    return sg.load_robot(urdf_dir / "arm.yaml")


def test_package_and_relative_mesh_paths_are_found(tmp_path: Path) -> None:
    robot = _package_robot(
        tmp_path, "package://arm_description/meshes/box.stl", "../meshes/box.stl"
    )
    drawing = robot_drawing(robot)
    assert drawing.from_visuals
    assert len(drawing.base_visuals) == 1  # the base link is drawn too
    assert len(drawing.joints[0].visuals) == 1


def test_a_package_elsewhere_needs_package_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    robot = _package_robot(tmp_path / "a", "package://other_pkg/box.stl", "../meshes/box.stl")
    with pytest.warns(UserWarning, match="--package-path"):
        assert not robot_drawing(robot).from_visuals
    other = tmp_path / "b" / "other_pkg"
    other.mkdir(parents=True)
    (other / "box.stl").write_bytes((tmp_path / "a/arm_description/meshes/box.stl").read_bytes())
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "b"))
    assert robot_drawing(robot).from_visuals


def test_the_base_to_joint_one_segment_is_drawn() -> None:
    robot = sg.load_robot(DATA / "robot_iiwa7.yaml")
    drawing = robot_drawing(robot)
    first = np.asarray(robot.model.jointPlacements[1].translation)
    assert np.linalg.norm(first) > 0.1  # the iiwa's joint 1 is above its base
    assert len(drawing.base) == 1 and np.allclose(drawing.base[0][1], first)


def test_the_camera_frames_the_robot_and_gizmos_scale_with_it(paper_robot: sg.Robot) -> None:
    from tests.view.probe import project

    from shellguide.view.geometry import CAMERA_FOV, look_direction, pose_points

    q = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])
    points = pose_points(paper_robot, q)
    position, look_at = look_direction(robot_drawing(paper_robot).reach, points=points)
    px = project(points, position, look_at, CAMERA_FOV, 1000, 660)
    width, height = np.ptp(px[:, 0]), np.ptp(px[:, 1])
    assert max(width / 570, height / 660) > 0.45  # fills the free part of the page...
    assert np.all((px[:, 0] > 0) & (px[:, 0] < 570) & (px[:, 1] > 0) & (px[:, 1] < 660))
    drawing = robot_drawing(paper_robot)
    assert drawing.gizmo_scale >= max(0.3 * drawing.size, 0.12 * drawing.reach)
