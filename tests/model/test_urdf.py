"""URDF robots on real arm descriptions (tests/data/urdf, from example-robot-data 6.0.0):
trees made serial chains (tip_link, locked_joints), continuous joints, default shell axes."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import yaml
from tests.helpers import DATA

import shellguide as sg
from shellguide.core.errors import ConfigError
from shellguide.model.loading import DirectRotationWarning
from shellguide.model.urdf import ShellAxisWarning

URDF = DATA / "urdf"


def _robot(tmp_path: Path, urdf: str, **fields: Any) -> Path:
    data: dict[str, Any] = {
        "name": "arm",
        "urdf": str(URDF / urdf),
        "default_acceleration_limit": 10.0,
        **fields,
    }
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]


def test_panda_tree_is_rejected_naming_the_branches_and_the_options(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as err:
        sg.load_robot(_robot(tmp_path, "panda.urdf"))
    msg = str(err.value)
    assert all(f in msg for f in FINGERS) and "panda_joint7" in msg
    assert "tip_link" in msg and "locked_joints" in msg


def test_panda_tip_link_keeps_the_arm_and_locks_the_fingers(tmp_path: Path) -> None:
    shells = [{"name": "forearm", "link": "panda_link5"}]
    robot = sg.load_robot(_robot(tmp_path, "panda.urdf", tip_link="panda_hand", shells=shells))
    assert robot.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert robot.nq == robot.nv == 7
    assert "panda_leftfinger" not in robot.link_names and "panda_hand" in robot.link_names
    q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7])
    out = sg.Controller(robot).step(q, {"forearm": [0.01, 0.0, 0.0]}, 0.001)
    assert np.all(np.isfinite(out.qdot)) and np.abs(out.qdot).max() > 0


def test_panda_shell_on_a_finger_is_rejected_with_tip_link(tmp_path: Path) -> None:
    shells = [{"name": "finger", "link": "panda_leftfinger"}]
    with pytest.raises(ConfigError, match=r"shells\[0\]\.link.*panda_hand"):
        sg.load_robot(_robot(tmp_path, "panda.urdf", tip_link="panda_hand", shells=shells))


def test_panda_locked_joints_hold_the_fingers_at_their_value(tmp_path: Path) -> None:
    locked = {f: 0.03 for f in FINGERS}
    robot = sg.load_robot(_robot(tmp_path, "panda.urdf", locked_joints=locked))
    assert robot.nv == 7 and not set(FINGERS) & set(robot.joint_names)
    hand = robot.frame_pose(np.zeros(7), "panda_hand")
    finger = robot.frame_pose(np.zeros(7), "panda_leftfinger")
    assert np.linalg.norm(hand.actInv(finger).translation - [0, 0.03, 0.0584]) < 1e-9


@pytest.mark.parametrize(
    ("locked", "match"),
    [
        ({"panda_finger_joint1": 0.5, "panda_finger_joint2": 0.0}, r"panda_finger_joint1.*0\.04"),
        ({"no_such_joint": 0.0}, r"locked_joints\.no_such_joint.*panda_joint1"),
    ],
)
def test_bad_locked_joints_are_named(tmp_path: Path, locked: dict[str, float], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        sg.load_robot(_robot(tmp_path, "panda.urdf", locked_joints=locked))


def test_unknown_tip_link_lists_links(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"tip_link.*panda_link7"):
        sg.load_robot(_robot(tmp_path, "panda.urdf", tip_link="panda_link9"))


def test_continuous_joints_are_angles_without_position_limits(tmp_path: Path) -> None:
    shells = [{"name": "forearm", "link": "j2s6s200_link_4"}]
    robot = sg.load_robot(_robot(tmp_path, "kinova.urdf", shells=shells))
    assert robot.nq == robot.nv == 6
    assert robot.position_lower is not None and robot.position_upper is not None
    continuous = [0, 3, 5]  # j2s6s200_joint_1, _4, _6 are continuous in the URDF
    assert np.all(np.isinf(robot.position_lower[continuous]))
    assert np.all(np.isfinite(robot.position_lower[[1, 2, 4]]))
    # The same pose as Pinocchio's own (cos, sin) model at the same angles.
    raw = pin.buildModelFromUrdf(str(URDF / "kinova.urdf"))
    q = np.array([2.5, 2.9, 1.0, -3.0, 2.0, 0.7])
    c, s = np.cos(q), np.sin(q)
    q_raw = np.array([c[0], s[0], q[1], q[2], c[3], s[3], q[4], c[5], s[5]])
    data = raw.createData()
    pin.framesForwardKinematics(raw, data, q_raw)
    ee = data.oMf[raw.getFrameId("j2s6s200_end_effector")]
    mine = robot.frame_pose(q, "j2s6s200_end_effector")
    assert np.abs(mine.homogeneous - ee.homogeneous).max() < 1e-12
    out = sg.Controller(robot).step(q, {"forearm": [0.01, 0.0, 0.0]}, 0.001)
    assert np.all(np.isfinite(out.qdot)) and np.abs(out.qdot).max() > 0


def test_multi_dof_joint_is_named(tmp_path: Path) -> None:
    urdf = tmp_path / "planar.urdf"
    urdf.write_text(
        '<robot name="p"><link name="a"/><link name="b"/>'
        '<joint name="slider_xy" type="planar"><parent link="a"/><child link="b"/>'
        '<axis xyz="0 0 1"/></joint></robot>'
    )
    robot = tmp_path / "r.yaml"
    robot.write_text(yaml.safe_dump({"urdf": str(urdf), "default_acceleration_limit": 1.0}))
    with pytest.raises(ConfigError, match=r"slider_xy.*locked_joints"):
        sg.load_robot(robot)


def _axis_of(robot: sg.Robot, shell: str) -> np.ndarray:
    return np.asarray(robot.shell(shell).axis)


def test_default_axis_follows_the_panda_links(tmp_path: Path) -> None:
    shells = [
        {"name": "upper", "link": "panda_link2"},
        {"name": "upper_roll", "link": "panda_link3"},
        {"name": "fore", "link": "panda_link4"},
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShellAxisWarning)
        robot = sg.load_robot(_robot(tmp_path, "panda.urdf", tip_link="panda_hand", shells=shells))
    # panda_link2 reaches joint 3 along its -y: the upper arm, not joint 2's axis (z).
    assert np.allclose(_axis_of(robot, "upper"), [0, -1, 0])
    assert np.allclose(robot.shell("upper").point, [0, -0.158, 0])
    # panda_link3 is a roll link: the upper arm runs back along its joint axis, not the
    # 8.25 cm elbow offset.
    assert np.allclose(_axis_of(robot, "upper_roll"), [0, 0, 1])
    assert np.allclose(robot.shell("upper_roll").point, [0, 0, -0.158])
    # Both upper-arm shells sit at the same world point, the middle of joint 2 -> joint 3.
    q = np.zeros(7)
    a = robot.frame_pose(q, "upper_shell").translation
    b = robot.frame_pose(q, "upper_roll_shell").translation
    assert np.allclose(a, b) and np.isclose(a[2], 0.333 + 0.158)
    # The forearm (elbow to wrist) is along the offset to joint 5.
    expected = np.array([-0.0825, 0.384, 0.0]) / np.hypot(0.0825, 0.384)
    assert np.allclose(_axis_of(robot, "fore"), expected)


def test_no_usable_direction_warns_and_uses_the_joint_axis(tmp_path: Path) -> None:
    shells = [{"name": "tcp", "link": "panda_hand_tcp"}]
    with pytest.warns(ShellAxisWarning, match=r"panda_hand_tcp.*axis"):
        robot = sg.load_robot(
            _robot(tmp_path, "panda.urdf", tip_link="panda_hand_tcp", shells=shells)
        )
    assert np.allclose(_axis_of(robot, "tcp"), [0, 0, 1])


def test_explicit_axis_is_kept_without_warning(tmp_path: Path) -> None:
    shells = [{"name": "tcp", "link": "panda_hand_tcp", "axis": [1, 0, 0]}]
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShellAxisWarning)
        robot = sg.load_robot(
            _robot(tmp_path, "panda.urdf", tip_link="panda_hand_tcp", shells=shells)
        )
    assert np.allclose(_axis_of(robot, "tcp"), [1, 0, 0])


def test_tip_link_is_for_urdf_robots_only(tmp_path: Path) -> None:
    path = tmp_path / "dh.yaml"
    path.write_text(yaml.safe_dump({"dh": [{"a": 1.0}], "tip_link": "link1"}))
    with pytest.raises(ConfigError, match="URDF robots only"):
        sg.load_robot(path)


def test_urdfdom_reason_is_in_the_one_line_message(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    urdf = tmp_path / "nolimits.urdf"
    urdf.write_text(
        '<robot name="r"><link name="a"/><link name="b"/><joint name="elbow" type="revolute">'
        '<parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>'
    )
    robot = tmp_path / "r.yaml"
    robot.write_text(yaml.safe_dump({"urdf": str(urdf), "default_acceleration_limit": 1.0}))
    with pytest.raises(ConfigError) as err:
        sg.load_robot(robot)
    msg = str(err.value)
    assert "Joint [elbow]" in msg and "does not specify limits" in msg and "\n" not in msg
    assert capfd.readouterr().err == ""  # urdfdom's stderr was captured, not leaked


@pytest.mark.parametrize(
    ("target", "match"), [("/dev/zero", "not a regular file"), (".", "is a directory")]
)
def test_urdf_that_is_not_a_file_is_not_called_missing(
    tmp_path: Path, target: str, match: str
) -> None:
    robot = tmp_path / "r.yaml"
    where = str(tmp_path) if target == "." else target
    robot.write_text(yaml.safe_dump({"urdf": where, "default_acceleration_limit": 1.0}))
    with pytest.raises(ConfigError, match=match) as err:
        sg.load_robot(robot)
    assert "not found" not in str(err.value)


XARM = "xarm7_mimic.urdf"  # an xArm7-like arm whose finger joint mimics the gripper's drive


def test_a_mimic_locked_alone_still_breaks_its_driver_and_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"left_finger_joint.*drive_joint"):
        sg.load_robot(_robot(tmp_path, XARM, locked_joints={"left_finger_joint": 0.0}))


@pytest.mark.parametrize(
    "fields",
    [
        {"locked_joints": {"left_finger_joint": 0.2, "drive_joint": 0.2}},
        {"tip_link": "link7"},
    ],
)
def test_the_arm_loads_once_the_mimic_and_its_driver_are_locked(
    tmp_path: Path, fields: dict[str, Any]
) -> None:
    robot = sg.load_robot(_robot(tmp_path, XARM, **fields))
    assert robot.joint_names == tuple(f"joint{i}" for i in range(1, 8))


def test_direct_rotation_joint_defaults_to_none_when_the_links_joint_is_perpendicular(
    tmp_path: Path,
) -> None:
    """UR5 forearm: the elbow turns it about a perpendicular axis, so no direct joint."""
    shells = [{"name": "forearm", "link": "forearm_link"}]
    robot = sg.load_robot(_robot(tmp_path, "ur5_robot.urdf", shells=shells))
    assert robot.shells["forearm"].direct_rotation_joint is None
    with pytest.warns(UserWarning, match="'forearm': no joint turns it about its axis"):
        ctrl = sg.Controller(robot, direct_rotations=True)
    q = np.array([0.0, -1.2, 1.5, -0.3, 0.4, 0.0])
    out = ctrl.step(q, {"forearm": [0.0, 0.0, 0.1]}, 0.001)
    elbow = robot.joint_names.index("elbow_joint")
    assert abs(out.qdot[elbow]) < 1.0  # was 3.0 rad/s: the elbow driven as if it were a roll


def test_direct_rotation_joint_defaults_to_an_aligned_roll_joint(tmp_path: Path) -> None:
    robot = sg.load_robot(DATA / "robot_iiwa7.yaml")
    assert robot.shells["upper_arm"].direct_rotation_joint == robot.joint_names.index("joint_a3")


def test_a_named_perpendicular_direct_rotation_joint_is_warned(tmp_path: Path) -> None:
    shells = [{"name": "forearm", "link": "forearm_link", "direct_rotation_joint": "elbow_joint"}]
    with pytest.warns(DirectRotationWarning, match="elbow_joint.*90 deg"):
        robot = sg.load_robot(_robot(tmp_path, "ur5_robot.urdf", shells=shells))
    assert robot.shells["forearm"].direct_rotation_joint == robot.joint_names.index("elbow_joint")


def test_the_ur5_and_xarm_numbers_of_docs_urdf(tmp_path: Path) -> None:
    shells = [
        {"name": "upper_arm", "link": "upper_arm_link"},
        {"name": "forearm", "link": "forearm_link"},
    ]
    ur5 = sg.load_robot(_robot(tmp_path, "ur5_robot.urdf", shells=shells))
    assert np.allclose(ur5.shell("upper_arm").axis, [0, -0.271, 0.963], atol=1e-3)
    assert np.allclose(ur5.shell("forearm").point, [0, 0, 0.196], atol=1e-3)
    q = np.array([0.0, -np.pi / 2, np.pi / 2, 0.0, 0.0, 0.0])
    assert np.allclose(ur5.frame_pose(q, "forearm_shell").rotation[:, 0], [0, 0, -1], atol=1e-9)
    arm = [
        {"name": "elbow", "link": "link4"},
        {"name": "forearm", "link": "link5"},
    ]
    xarm = sg.load_robot(_robot(tmp_path, XARM, tip_link="link7", shells=arm))
    assert np.allclose(xarm.shell("elbow").axis, [0.221, -0.975, 0], atol=1e-3)
    assert np.allclose(xarm.shell("forearm").axis, [0, 0, 1])
    assert np.linalg.norm(xarm.shell("forearm").point) == pytest.approx(0.175, abs=0.01)
    assert xarm.shell("forearm").direct_rotation_joint == xarm.joint_names.index("joint5")
    assert xarm.shell("elbow").direct_rotation_joint is None
    panda = sg.load_robot(
        _robot(
            tmp_path,
            "panda.urdf",
            tip_link="panda_hand",
            shells=[{"name": "f", "link": "panda_link5"}],
        )
    )
    assert panda.shell("f").direct_rotation_joint == panda.joint_names.index("panda_joint5")
