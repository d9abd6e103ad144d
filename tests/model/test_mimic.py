"""Mimic joints (issue 22 item 1): the mimic follows its driver in the kinematics (Jacobians
hold its motion) and in the commands (``Robot.with_mimics``); what cannot be kept is refused
in one line naming the joint and the fix."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import yaml
from tests.helpers import DATA

import shellguide as sg
from shellguide.core.errors import ConfigError
from shellguide.model.kinematics import Configuration, integrate

XARM = DATA / "urdf" / "xarm7_mimic.urdf"  # left_finger_joint mimics drive_joint
FINGER = {"name": "finger", "link": "left_finger", "point": [0.0, 0.01, 0.04], "axis": [0, 0, 1]}


def _robot_file(tmp_path: Path, urdf: Path = XARM, **fields: Any) -> Path:
    data: dict[str, Any] = {
        "name": "xarm",
        "urdf": str(urdf),
        "default_acceleration_limit": 10.0,
        "shells": [FINGER, {"name": "forearm", "link": "link5"}],
        **fields,
    }
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _urdf_with_mimic(tmp_path: Path, multiplier: float, offset: float) -> Path:
    text = XARM.read_text().replace(
        'multiplier="1" offset="0"', f'multiplier="{multiplier}" offset="{offset}"'
    )
    out = tmp_path / "xarm7_scaled.urdf"
    out.write_text(text)
    return out


def test_the_mimic_has_no_velocity_of_its_own_and_the_names_say_so(tmp_path: Path) -> None:
    robot = sg.load_robot(_robot_file(tmp_path))
    assert robot.nv == 8 and "left_finger_joint" not in robot.joint_names
    assert [(m.name, m.driver, m.driver_index) for m in robot.mimics] == [
        ("left_finger_joint", "drive_joint", 7)
    ]
    assert robot.all_joint_names == (*robot.joint_names, "left_finger_joint")


@pytest.mark.parametrize(("multiplier", "offset"), [(1.0, 0.0), (-0.5, 0.1)])
def test_the_shell_jacobian_matches_finite_differences_with_the_mimic_moving(
    tmp_path: Path, multiplier: float, offset: float
) -> None:
    urdf = _urdf_with_mimic(tmp_path, multiplier, offset)
    robot = sg.load_robot(_robot_file(tmp_path, urdf))
    rng = np.random.default_rng(3)
    q = rng.uniform(0.05, 0.2, robot.nq)
    qdot = rng.uniform(-1.0, 1.0, robot.nv)
    state = Configuration(robot, q)
    J = state.shell_jacobian("finger", "world").copy()
    p0 = state.pose(robot.shells["finger"]).translation.copy()
    h = 1e-6
    state.update(integrate(robot.model, q, qdot, h))
    p1 = state.pose(robot.shells["finger"]).translation.copy()
    np.testing.assert_allclose(J[:3] @ qdot, (p1 - p0) / h, atol=1e-5)
    # The same point on the 9-joint model where the mimic moves on its own, at the mimic's
    # configuration and velocity: the driver's column holds the mimic's contribution.
    free = pin.buildModelFromUrdf(str(urdf))
    shell = robot.model.frames[robot.shells["finger"].frame_id]
    fid = free.addFrame(pin.Frame("s", free.njoints - 1, shell.placement, pin.FrameType.OP_FRAME))
    data = free.createData()
    pin.computeJointJacobians(free, data, robot.with_mimics(q, positions=True))
    J_free = pin.getFrameJacobian(free, data, fid, pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(J_free @ robot.with_mimics(qdot), J @ qdot, atol=1e-12)
    assert np.linalg.norm(J_free[:, :8] @ qdot - J @ qdot) > 1e-3  # the mimic does move it


def test_the_command_keeps_the_mimic_constraint(tmp_path: Path) -> None:
    robot = sg.load_robot(_robot_file(tmp_path, _urdf_with_mimic(tmp_path, -0.5, 0.1)))
    ctrl = sg.Controller(robot)
    q = np.full(robot.nq, 0.1)
    out = None
    for _ in range(50):
        out = ctrl.step(q, {"finger": [0.01, 0.0, 0.0]}, 0.001)
    assert out is not None and out.qdot.shape == (8,)
    driver = robot.joint_names.index("drive_joint")
    full = robot.with_mimics(out.qdot)
    assert full[-1] == -0.5 * out.qdot[driver]
    assert abs(out.qdot[driver]) > 1e-4  # the finger's push moves the gripper drive


def test_the_driver_keeps_the_mimic_inside_its_limits(tmp_path: Path) -> None:
    robot = sg.load_robot(_robot_file(tmp_path, _urdf_with_mimic(tmp_path, -4.0, 0.8)))
    k = robot.joint_names.index("drive_joint")
    assert robot.velocity_limit[k] == pytest.approx(2.0 / 4.0)  # the mimic's 2 rad/s over |m|
    assert robot.position_lower is not None and robot.position_upper is not None
    # mimic range [0, 0.85] through (q - 0.8) / -4 is [-0.0125, 0.2], driver's own [0, 0.85]
    assert (robot.position_lower[k], robot.position_upper[k]) == pytest.approx((0.0, 0.2))


@pytest.mark.parametrize(
    ("fields", "expected"),
    [
        (
            {"locked_joints": {"drive_joint": 0.3}},
            "locked_joints.drive_joint: joint 'left_finger_joint' mimics joint 'drive_joint', "
            "which is locked, so the mimic cannot follow it; lock the mimic too with "
            "locked_joints {left_finger_joint: 0.3}",
        ),
        (
            {"locked_joints": {"left_finger_joint": 0.0}},
            "locked_joints.left_finger_joint: joint 'left_finger_joint' mimics joint "
            "'drive_joint', which stays movable",
        ),
        (
            {"locked_joints": {"left_finger_joint": 0.1, "drive_joint": 0.2}},
            "locked_joints.left_finger_joint: 0.1 breaks the mimic constraint",
        ),
        (
            {"joints": [{"name": "left_finger_joint", "velocity_limit": 1.0}]},
            "joints[0].name: joint 'left_finger_joint' mimics joint 'drive_joint' and has no "
            "command of its own: give the limits to 'drive_joint'",
        ),
    ],
)
def test_what_breaks_a_mimic_is_refused_in_one_line_with_the_fix(
    tmp_path: Path, fields: dict[str, Any], expected: str
) -> None:
    with pytest.raises(ConfigError) as err:
        sg.load_robot(_robot_file(tmp_path, shells=[], **fields))
    assert len(str(err.value).splitlines()) == 1
    assert expected in str(err.value)


def test_a_mimic_of_a_mimic_is_refused_naming_both(tmp_path: Path) -> None:
    text = XARM.read_text().replace(
        "</robot>",
        '<link name="tip"/><joint name="tip_joint" type="revolute"><parent link="left_finger"/>'
        '<child link="tip"/><origin xyz="0 0 0.02"/><axis xyz="1 0 0"/>'
        '<limit lower="0" upper="0.85" effort="1" velocity="2"/>'
        '<mimic joint="left_finger_joint"/></joint></robot>',
    )
    urdf = tmp_path / "chained.urdf"
    urdf.write_text(text)
    with pytest.raises(ConfigError, match="'tip_joint' mimics joint 'left_finger_joint', itself"):
        sg.load_robot(_robot_file(tmp_path, urdf, shells=[]))


@pytest.mark.parametrize(
    ("fields", "n_joints", "n_mimics"),
    [
        ({"locked_joints": {"drive_joint": 0.2, "left_finger_joint": 0.2}}, 7, 0),
        ({"tip_link": "link7"}, 7, 0),
        ({"tip_link": "gripper_base"}, 8, 0),  # the mimic is off the chain: locked, harmless
    ],
)
def test_locking_that_keeps_the_constraint_loads(
    tmp_path: Path, fields: dict[str, Any], n_joints: int, n_mimics: int
) -> None:
    robot = sg.load_robot(_robot_file(tmp_path, shells=[], **fields))
    assert (robot.nv, len(robot.mimics)) == (n_joints, n_mimics)


def test_the_physics_export_refuses_mimic_joints_in_one_line(tmp_path: Path) -> None:
    from shellguide.model.export import robot_to_mjcf

    robot = sg.load_robot(_robot_file(tmp_path, shells=[]))
    with pytest.raises(ConfigError) as err:
        robot_to_mjcf(robot)
    assert len(str(err.value).splitlines()) == 1
    assert "'left_finger_joint' mimics joint 'drive_joint': the physics" in str(err.value)


def test_a_mimic_of_a_joint_off_the_chain_is_refused_naming_it_and_the_fix(
    tmp_path: Path,
) -> None:
    """The finger mimics a joint on another branch, which tip_link leaves off the chain."""
    text = (
        XARM.read_text()
        .replace(
            '<mimic joint="drive_joint" multiplier="1" offset="0"/>',
            '<mimic joint="side_joint" multiplier="2" offset="0"/>',
        )
        .replace(
            "</robot>",
            '<link name="side"/><joint name="side_joint" type="revolute"><parent link="link7"/>'
            '<child link="side"/><origin xyz="0 0.05 0"/><axis xyz="1 0 0"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="2"/></joint></robot>',
        )
    )
    urdf = tmp_path / "branch.urdf"
    urdf.write_text(text)
    with pytest.raises(ConfigError) as err:
        sg.load_robot(_robot_file(tmp_path, urdf, shells=[], tip_link="left_finger"))
    assert str(err.value).splitlines() == [
        f"{tmp_path / 'robot.yaml'}: tip_link: joint 'left_finger_joint' mimics joint "
        "'side_joint', which is off the chain to 'left_finger', so the mimic cannot follow it; "
        "lock the mimic too with locked_joints {left_finger_joint: 0}"
    ]
    fixed = {"tip_link": "left_finger", "locked_joints": {"left_finger_joint": 0.0}}
    robot = sg.load_robot(_robot_file(tmp_path, urdf, shells=[], **fixed))
    assert robot.nv == 8 and not robot.mimics
